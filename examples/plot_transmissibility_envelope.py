"""
Transmissibility of the isolator: linear inerter and the semi-active envelope
=============================================================================

The paper's single-degree-of-freedom isolator (eq. 10, Fig. 13): a 557-kg payload on a
22 kN/m spring and a 1500 N·s/m damper over a moving base, with the SAI between base
and payload.  This example computes the linear transmissibility (the SAI's friction
removed) from the network with :func:`inerter.analysis.frequency_response` and
:func:`inerter.analysis.transfer_function`, then the semi-active envelope
(:func:`inerter.analysis.semi_active_envelope`): the SAI held at each of several
coil currents, simulated to steady state with its stick–slip, and the best current at
each frequency, beside the conventional isolator without the SAI -- what
``inerter transmissibility --envelope`` computes.
"""

# %%
# The linear part
# ---------------
# :func:`~inerter.systems.isolator_network` builds the base (driven), the payload and
# the SAI: the prototype at 0 A through its chain (:meth:`~inerter.SAIModel.from_device`,
# ``model="ideal"``: b = 600 kg, the off-state viscous c_vis and a Coulomb element
# f = 310 N in parallel).  The linear analysis removes the Coulomb element: with
# c' = c + c_vis the transmissibility is ``|(b s² + c' s + k) / ((m + b) s² + c' s + k)|``,
# which tends to b / (m + b) above resonance instead of falling off.
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from inerter import PROTOTYPE, SAIModel
from inerter.analysis import (
    frequency_response,
    helps_bands,
    semi_active_envelope,
    transfer_function,
)
from inerter.plotting import transmissibility_figure
from inerter.systems import IsolatorSetup, isolator_network

sai = SAIModel.from_device(PROTOTYPE, current=0.0, model="ideal")
print(f"SAI: b = {sai.inertance:g} kg, f = {sai.friction:g} N, c_vis = {sai.viscous:.0f} N·s/m")
net = isolator_network(IsolatorSetup(mass=557.0, stiffness=22e3, damping=1500.0, sai=sai))
freq = np.geomspace(0.3, 10.0, 300)
H = frequency_response(net, freq, output="payload")
tf = transfer_function(net, output="payload")
wn = np.abs(tf.poles()[0])
print(f"linear: natural frequency {wn / (2 * np.pi):.3f} Hz (conventional: "
      f"{np.sqrt(22e3 / 557.0) / (2 * np.pi):.3f} Hz), high-frequency limit "
      f"{abs(tf(1e6j)):.3f} = b/(m+b) = {sai.inertance / (557.0 + sai.inertance):.3f}")

# %%
# The semi-active envelope
# ------------------------
# The SAI of the prototype (:data:`inerter.PROTOTYPE`: b = 600 kg, bound f + F_MR(I),
# off-state viscous c_vis) at 11 currents from 0 to 1 A, on 40 frequencies: 440 runs
# of the batched exact kernel, each driven by a 50-mm base sine and measured after
# 15 s over two periods as the RMS of the payload's acceleration over the base's.
rows = np.unique(np.round(np.linspace(0, freq.size - 1, 40)).astype(int))
env = semi_active_envelope(freq[rows], np.linspace(0.0, 1.0, 11), mass=557.0,
                           stiffness=22e3, damping=1500.0, amplitude=0.05)
bands = helps_bands(env["frequency_Hz"], env["helps"])
print("the envelope is below the conventional isolator at "
      + ", ".join(f"{lo:.2f}-{hi:.2f} Hz" for lo, hi in bands))

# %%
# Plot them together
# ------------------
# :func:`inerter.plotting.transmissibility_figure` takes the table that ``inerter
# transmissibility`` writes: the linear curve on every row, the envelope's columns on
# the rows that were simulated (NaN elsewhere).
df = pd.DataFrame({"frequency_Hz": freq, "transmissibility": np.abs(H),
                   "phase_deg": np.degrees(np.angle(H))})
for name, values in [("conventional_transmissibility", env["conventional"]),
                     ("envelope_transmissibility", env["envelope"]),
                     *((f"rms_transmissibility_{c:g}A", env["rms"][:, j])
                       for j, c in enumerate(env["current_A"]))]:
    df[name] = np.nan
    df.loc[rows, name] = values
fig, axes = transmissibility_figure(df)
axes[0].lines[0].set_label("linear part, 0 A (friction removed)")
axes[0].legend(fontsize=8)

# %%
# Every current at every frequency
# --------------------------------
# ``env["rms"]`` holds the transmissibility of each (frequency, current) run.  Below
# about 0.5 Hz every current locks the device (transmissibility 1 to round-off), so
# the "best" current there is a tie (``env["envelope_current_A"]`` then picks one by
# round-off); the line marks the least current within 1e-6 of the best.  For this
# isolator and stroke it is 0 A at every frequency: a larger constant MR force only
# locks the payload to the base over a wider band, and above resonance nothing beats
# the inerter's own b/(m+b).  A gain over the 0 A device needs a current that changes
# within the cycle (a control law), not a better constant one.
rms = env["rms"]
least = env["current_A"][np.argmax(rms <= env["envelope"][:, None] * (1 + 1e-6), axis=1)]
print(f"least best current: {least.min():g} to {least.max():g} A")
fig, ax = plt.subplots(figsize=(8, 3.6))
mesh = ax.pcolormesh(env["frequency_Hz"], env["current_A"], rms.T, shading="nearest",
                     cmap="viridis")
fig.colorbar(mesh, ax=ax, label="RMS transmissibility")
ax.plot(env["frequency_Hz"], least, "w.-", label="least current of the envelope")
ax.set_xscale("log")
ax.set_xlabel("frequency [Hz]")
ax.set_ylabel("coil current [A]")
ax.legend(fontsize=8, loc="upper right")
fig.tight_layout()

plt.show()
