"""
Parameter sweeps: the rig over frequency and MR force, skyhook over its gain
============================================================================

:func:`inerter.sweep.run_sweep` runs a design of experiments (:class:`~inerter.sweep.
SweepSpec`) and writes its table, one row per run, to a CSV or netCDF file.  This
example runs two small ones into a temporary folder: 400 runs of the paper's test rig
(eq. 7, 20 mm stroke) over the drive frequency and the MR force, from a Latin
hypercube, with the peak force and the equivalent inertance over each run's last
cycle; and the quarter car under skyhook control over six values of the skyhook gain
``c_sky``, each on four random class C roads (one per seed).
"""

# %%
# A rig sweep
# -----------
# ``ranges`` maps a parameter to ``"lo:hi"``: ``frequency`` [Hz] and ``mr_force``
# [N]; the rest are the prototype's (b = 600 kg, f = 310 N, k_s, c_s).  The runs go
# side by side through the batched exact kernel, 10 s each, keeping only the last
# full cycle's results.
import os
import tempfile

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import TwoSlopeNorm
from matplotlib.tri import Triangulation

from inerter.sweep import SweepSpec, run_sweep

tmp = tempfile.TemporaryDirectory(prefix="inerter_sweep_")  # removed at exit
folder = tmp.name
rig = run_sweep(SweepSpec(ranges={"frequency": "0.5:2", "mr_force": "0:3000"},
                          samples=400, design="lhs", duration=10.0, seed=1),
                os.path.join(folder, "rig.csv"))
print(rig[["frequency_Hz", "mr_force_N", "peak_force_N", "equivalent_inertance_kg"]]
      .describe().round(1))

# %%
# Peak force and equivalent inertance over the design
# ---------------------------------------------------
# Contours through the scattered samples: a Delaunay triangulation made on the
# axes scaled to [0, 1] (the frequency and force axes differ by 10³).  The peak force
# grows with f + F_MR and with b·A·ω².  The equivalent inertance b' (least squares
# F ≈ b'·ẍ1 over a cycle) is near the device's 600 kg with little MR force, and
# turns negative at low frequency and high MR force: each reversal then sticks while
# the screw's compliance takes up 2·(f + F_MR)/k_s of stroke, so the Coulomb force
# lags the velocity.
f, F = rig["frequency_Hz"].to_numpy(), rig["mr_force_N"].to_numpy()
tri = Triangulation(f, F, Triangulation(f / np.ptp(f), F / np.ptp(F)).triangles)
fig, axes = plt.subplots(1, 2, figsize=(12, 4.4))
panels = [("peak_force_N", "peak force [N]", {"levels": 14}),
          ("equivalent_inertance_kg", "equivalent inertance b' [kg]",
           {"levels": [-4000, -2000, -1000, -500, 0, 100, 200, 300, 400, 500, 600, 700],
            "cmap": "RdBu_r", "norm": TwoSlopeNorm(0.0)})]
for ax, (col, label, style) in zip(axes, panels):
    cs = ax.tricontourf(tri, rig[col], **style)
    ax.plot(f, F, "k.", ms=1.5)
    fig.colorbar(cs, ax=ax, label=label)
    ax.set_xlabel("drive frequency [Hz]")
    ax.set_ylabel("MR force F_MR [N]")
fig.tight_layout()

# %%
# A ride sweep with seeds
# -----------------------
# ``system="ride"`` sweeps the quarter car; ``fixed`` holds its choices, ``seeds``
# runs every sample once per random road.  ``design="grid"`` spaces ``c_sky``
# [N·s/m] evenly.  10-s rides keep this example quick; comfort measures want a
# minute or more.
rides = run_sweep(SweepSpec(system="ride", fixed={"controller": "skyhook", "road_class": "C"},
                            ranges={"c_sky": "500:5000"}, samples=6, design="grid",
                            seeds="1:4", duration=10.0),
                  os.path.join(folder, "rides.csv"))
print(sorted(os.listdir(folder)))

fig, ax = plt.subplots(figsize=(8.5, 4))
for seed, runs in rides.groupby("seed"):
    ax.plot(runs["c_sky_Ns_per_m"], runs["weighted_body_acceleration_rms_m_s2"], "o-",
            lw=0.8, ms=3, alpha=0.6, label=f"road seed {seed}")
mean = rides.groupby("c_sky_Ns_per_m")["weighted_body_acceleration_rms_m_s2"].mean()
ax.plot(mean.index, mean.values, "k-", lw=2, label="mean over roads")
ax.set_xlabel("skyhook gain c_sky [N·s/m]")
ax.set_ylabel("weighted body acc. RMS [m/s²]")
ax.grid(alpha=0.3)
ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.0, 0.5))
fig.tight_layout()
print(f"best mean comfort at c_sky = {mean.idxmin():.0f} N·s/m "
      f"({mean.min():.3f} m/s²; {np.ptp(mean.values):.3f} m/s² across the gains)")

plt.show()
