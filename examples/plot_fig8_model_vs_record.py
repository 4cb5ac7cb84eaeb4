"""
The nonlinear model against a rig record (Fig. 8)
=================================================

Fig. 8 of the paper checks the nonlinear model (eq. 7) against the force measured at
0.5 A, 20 mm and 1 Hz.  The paper publishes no data, so the record read here, the
shipped sample ``rig_1Hz_0.5A.csv``, is **synthetic**: eq. 7 at the prototype's values
plus what a data logger adds (1 % force noise, 2 µm displacement noise, an 8 N
load-cell offset, 20 % sampling jitter, a 2 % third harmonic in the servo's motion; see
:mod:`inerter.samples`).  Read a real record of yours the same way.  The example runs
the model with the record's own drive and compares the forces.
"""

# %%
# Read the record
# ---------------
# :func:`inerter.io.read_record` reads a CSV with the columns ``time_s``, ``x1_m``,
# ``force_N`` (and ``current_A``).  The record starts mid-motion, at 1.3 s.
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np

from inerter import PROTOTYPE, RigSetup, SAIModel, run_rig
from inerter.identify import fit_kinematics
from inerter.io import read_record
from inerter.samples import sample_path

rec = read_record(sample_path("rig_1Hz_0.5A.csv"))
print(f"{rec.name}: {rec.time.size} samples, {rec.time[0]:.2f}-{rec.time[-1]:.2f} s, "
      f"{rec.sample_rate:.0f} Hz, {rec.current:g} A")

# %%
# The drive
# ---------
# A servo's motion is not a perfect sine.  :func:`inerter.identify.fit_kinematics`
# fits the measured displacement x1 [m] with a Fourier series of the test frequency;
# its ``signal`` is a :class:`~inerter.MultiSine` the engine can drive the rig with.
kin = fit_kinematics(rec)
for amp, freq, _ in kin.signal.components:
    if amp > 1e-5:
        print(f"  drive harmonic {freq:.3f} Hz: {amp * 1e3:.3f} mm")

# %%
# The model at the same drive
# ---------------------------
# Eq. 7 as the paper writes it: b, f, k_s, c_s of the prototype and F_MR(0.5 A) from its
# device chain, without the off-state viscous term c_vis (which
# :meth:`~inerter.SAIModel.from_device` adds, and the record was made without).  The rig
# runs from rest at t = 0 under the fitted drive (the setup's own sine is then unused);
# its force is read at the record's (jittered) sample times.
sai = replace(SAIModel.from_device(PROTOTYPE, current=rec.current), viscous=0.0)
setup = RigSetup(amplitude=0.02, frequency=kin.frequency, sai=sai)
dt = 1e-3
run = run_rig(setup, drive=kin.signal, duration=np.ceil(rec.time[-1] / dt) * dt, dt=dt)
model = np.interp(rec.time, run.time, run.force)
resid = rec.force - model
print(f"mean residual {resid.mean():.1f} N (the 8 N offset, within the noise), RMS about it "
      f"{resid.std():.1f} N = {resid.std() / np.abs(model).max():.1%} of the peak force "
      f"{np.abs(model).max():.0f} N")

# %%
# Record and model
# ----------------
# Left: the force [kN] against time and the residual [N]; right: the
# force-displacement loop.  The model follows the record through the ringing after each
# reversal; what is left is the logger's noise and offset.  Since this record is eq. 7
# itself, the match checks the workflow, not eq. 7 against a real device.
fig, ax = plt.subplot_mosaic([["t", "x"], ["r", "x"]], figsize=(11, 5.5),
                             height_ratios=[2, 1])
ax["t"].plot(rec.time, rec.force / 1e3, ".", ms=1.5, color="0.6",
             label="record (synthetic: eq. 7 + logger noise)")
ax["t"].plot(rec.time, model / 1e3, "C0-", lw=1.0, label="nonlinear model (eq. 7)")
ax["t"].set_ylabel("force [kN]")
ax["t"].legend(fontsize=8, markerscale=5, loc="upper left")
ax["r"].plot(rec.time, resid, ".", ms=1.0, color="C3")
ax["r"].set_xlabel("time [s]")
ax["r"].set_ylabel("record − model [N]")
ax["x"].plot(rec.x1 * 1e3, rec.force / 1e3, ".", ms=1.5, color="0.6")
ax["x"].plot(rec.x1 * 1e3, model / 1e3, "C0-", lw=0.8)
ax["x"].set_xlabel("displacement x1 [mm]")
ax["x"].set_ylabel("force [kN]")
for a in ax.values():
    a.grid(alpha=0.3)
fig.suptitle("Fig. 8: 0.5 A, 1 Hz, 20 mm", fontsize=11)
fig.tight_layout()

plt.show()
