"""
A shear frame under El Centro: SAI against tuned inerter damper
===============================================================

A five-storey shear frame (floors of 100 t, storeys of 150 MN/m, 5 % Rayleigh
damping: first mode at 1.75 Hz) under the 1940 El Centro NS record shipped with the
package (:func:`inerter.structures.el_centro`), with a device in its first storey:
none (the bare frame), an SAI (an inerter in parallel with a Coulomb/MR element,
eq. 6) or a tuned inerter damper (TID: an inerter in series with a spring and a
dashpot).  Both devices have the same inertance, 100 t (a fifth of the frame's mass).
The example compares the peak inter-storey drift of each storey and the roof
displacement over time, as ``inerter structure --device none|sai|tid`` does.
"""

# %%
# The frame, the record and the devices
# -------------------------------------
# :class:`~inerter.structures.ShearFrame` takes floor masses [kg] and storey
# stiffnesses [N/m], bottom first, and the device at ``device_storey``.  The SAI is an
# :class:`~inerter.SAIModel` (``model="ideal"``: no screw compliance) with a Coulomb
# bound f + F_MR of 200 kN; the TID is ``(b, k, c)``, its spring tuned so that
# √(k/b) is the frame's first circular frequency ω₁ and its dashpot at 10 % of the
# branch's critical damping 2√(k·b).
import matplotlib.pyplot as plt
import numpy as np

from inerter import SAIModel
from inerter.structures import ShearFrame, el_centro, run_frame

motion = el_centro()
bare = ShearFrame(masses=(1.0e5,) * 5, stiffnesses=(1.5e8,) * 5, damping_ratio=0.05)
M, _, K, _ = bare.matrices()
w1 = np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(M, K)).real))
b = 1.0e5
k_tid = b * w1**2
c_tid = 0.1 * 2 * np.sqrt(k_tid * b)
frames = {
    "bare frame": bare,
    "SAI (b = 100 t, bound 200 kN)": ShearFrame(
        masses=bare.masses, stiffnesses=bare.stiffnesses, device="sai",
        sai=SAIModel(inertance=b, friction=2.0e5, model="ideal")),
    "TID (b = 100 t, tuned to mode 1)": ShearFrame(
        masses=bare.masses, stiffnesses=bare.stiffnesses, device="tid",
        tid=(b, k_tid, c_tid)),
}
print(f"{motion.name}: PGA {motion.pga:.2f} m/s², {motion.duration:.1f} s; "
      f"f1 = {w1 / (2 * np.pi):.2f} Hz, TID k = {k_tid:.3g} N/m, c = {c_tid:.3g} N·s/m")

# %%
# Run the three frames
# --------------------
# :func:`~inerter.structures.run_frame` simulates a frame in coordinates relative to
# the ground, from rest, on a 1-ms output grid, for the record's length
# (:func:`~inerter.structures.run_frames` batches frames of one structure: the same
# storeys and device).  :meth:`~inerter.structures.FrameResult.summary` gives peak
# and RMS drifts [m] and floor accelerations [m/s²] per storey.
results = {name: run_frame(frame, motion) for name, frame in frames.items()}
for name, r in results.items():
    s = r.summary()
    print(f"{name:34s} peak drifts [mm]: "
          + " ".join(f"{d * 1e3:5.1f}" for d in s["peak_drift_m"])
          + f"; peak roof acc. {s['peak_floor_acceleration_m_s2'][-1]:.2f} m/s²")

# %%
# Peak drift per storey and the roof's displacement
# -------------------------------------------------
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [1, 2]})
storeys = np.arange(1, bare.n + 1)
for name, r in results.items():
    ax1.plot(np.array(r.summary()["peak_drift_m"]) * 1e3, storeys, "o-", label=name)
    ax2.plot(r.time, r.displacements()[:, -1] * 1e3, lw=0.8, label=name)
ax1.set_xlabel("peak inter-storey drift [mm]")
ax1.set_ylabel("storey")
ax1.set_yticks(storeys)
ax1.legend(fontsize=8)
ax2.set_xlabel("time [s]")
ax2.set_ylabel("roof displacement (rel. to ground) [mm]")
ax2.set_xlim(0.0, 20.0)
for ax in (ax1, ax2):
    ax.grid(alpha=0.3)
fig.tight_layout()

plt.show()
