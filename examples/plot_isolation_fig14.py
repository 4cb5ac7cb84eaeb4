"""
Vibration isolation at resonance (Fig. 14)
==========================================

The paper's single-degree-of-freedom isolator (eq. 10, Fig. 13): a 557 kg payload on a
22 kN/m spring and a 1500 N·s/m damper (natural frequency 1.0 Hz) over a base moving
50 mm at 1.0 Hz, its resonance.  This example compares, as in Fig. 14, the payload
acceleration of the conventional isolator with that of the same isolator with the SAI
(b = 600 kg, ideal model) at an inherent friction of 310, 110 and 10 N, and with the
compensator, which tracks b* = 600 kg and so cancels the friction.
"""

# %%
# Run the five cases
# ------------------
# :class:`~inerter.systems.IsolatorSetup` defaults to the paper's m, k, c and base
# motion.  ``device="none"`` is the conventional isolator.  The SAI is given as eq. 10
# has it, ``SAIModel(friction=f, model="ideal")``: inertance and Coulomb friction only
# (the device chain's own SAI, the default, also carries its off-state viscous term).
# With a :class:`~inerter.controllers.Target` and ``compensator=True`` the inertance
# tracking controller runs, its MR force bounded to the paper's 4 kN.  Each run is 20 s.
import matplotlib.pyplot as plt

from inerter import PROTOTYPE, SAIModel
from inerter.controllers import Target
from inerter.plotting import isolator_figure
from inerter.report import PAPER_FORCE_BOUND
from inerter.systems import IsolatorSetup, run_isolator

b = PROTOTYPE.inertance  # 600 kg
runs = {"conventional": run_isolator(IsolatorSetup(device="none"))}
for f in (310.0, 110.0, 10.0):
    runs[f"SAI, f = {f:g} N"] = run_isolator(
        IsolatorSetup(sai=SAIModel(inertance=b, friction=f, model="ideal")))
runs["SAI + compensator"] = run_isolator(IsolatorSetup(
    sai=SAIModel(inertance=b, friction=310.0, model="ideal"), target=Target(b),
    compensator=True, f_max=PAPER_FORCE_BOUND))

# %%
# Acceleration amplitudes
# -----------------------
# :meth:`~inerter.systems.IsolatorResult.steady_amplitude` measures the payload
# acceleration [m/s²] over the last two cycles: its peak, or its RMS·√2 (the amplitude
# of a sine of that RMS).  Friction makes the acceleration jump at every reversal of
# the relative velocity, so the two measures differ: the paper's "over 4 times
# smaller" at 310 N holds by the peak, not by the RMS.
conv = runs["conventional"]
ref = {m: conv.steady_amplitude(metric=m) for m in ("peak", "rms")}
print("case                peak [m/s²]  RMS·√2 [m/s²]  conventional / case: peak  RMS")
for name, r in runs.items():
    peak, rms = r.steady_amplitude(metric="peak"), r.steady_amplitude(metric="rms")
    print(f"{name:18s}  {peak:11.3f}  {rms:13.3f}  {ref['peak'] / peak:25.2f}  "
          f"{ref['rms'] / rms:4.2f}")

# %%
# Payload acceleration and device force
# -------------------------------------
# :func:`inerter.plotting.isolator_figure` draws the last three cycles: the payload
# acceleration (each label with its peak) and the force of the device [kN] on the base.
# The inerter's 600 kg lowers the natural frequency to 0.7 Hz, away from the drive;
# the less friction, the smoother the acceleration, and 10 N is close to the
# compensated case.
fig, axes = isolator_figure(runs)
fig.set_size_inches(10, 6)
for ax in axes:  # (the legends beside the axes, clear of the curves)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
fig.suptitle("Fig. 14: payload acceleration, base 50 mm at 1.0 Hz (resonance)", fontsize=10)
fig.tight_layout()

plt.show()
