"""
Quarter car: semi-active control laws on a class C road
=======================================================

The SAI across a car's suspension (:mod:`inerter.ride`: sprung mass 250 kg,
unsprung 35 kg, spring 16 kN/m, tyre 160 kN/m; an SAI of 10 kg inertance, 20 N
friction and up to 1.5 kN of MR force beside a 300 N·s/m damper) on an ISO 8608
class C road at 20 m/s.  This example compares the conventional suspension (a
1000 N·s/m damper, no SAI), the SAI at 0 A ("passive"), and the SAI under skyhook,
groundhook, hybrid and clipped-optimal (LQR) control, by the ride's three usual
measures: comfort (ISO 2631-1 Wk-weighted body acceleration), suspension travel and
dynamic tyre load (road holding).
"""

# %%
# Run the rides
# -------------
# :func:`~inerter.ride.run_ride` builds the car, the road (seed 1: the same road for
# every law) and the controller; each law sets the MR element's bound every 1 ms.
# 15 s per ride; the metrics leave out the first 2 s (``transient``).
import matplotlib.pyplot as plt
import numpy as np

from inerter.plotting import ride_figure
from inerter.ride import run_ride

laws = ["none", "passive", "skyhook", "groundhook", "hybrid", "clipped-optimal"]
rides = {law: run_ride(controller=law, road_class="C", speed=20.0, duration=15.0, seed=1)
         for law in laws}
metrics = {law: r.metrics() for law, r in rides.items()}
for law, m in metrics.items():
    print(f"{law:16s} a_w {m['weighted_body_acceleration_rms_m_s2']:.3f} m/s², travel "
          f"{m['suspension_travel_rms_m'] * 1e3:5.1f} mm, tyre load "
          f"{m['dynamic_tyre_load_rms_N']:6.0f} N, MR power {m['mean_mr_power_W']:5.1f} W")

# %%
# The three measures side by side
# -------------------------------
# RMS values over the kept 13 s (``r.metrics()``): lower is better for all three.
# Skyhook trades road holding for comfort, groundhook the reverse; hybrid blends the
# two (``alpha=0.7`` towards skyhook by default).
items = [("weighted_body_acceleration_rms_m_s2", 1.0, "weighted body acc. RMS [m/s²]"),
         ("suspension_travel_rms_m", 1e3, "suspension travel RMS [mm]"),
         ("dynamic_tyre_load_rms_N", 1.0, "dynamic tyre load RMS [N]")]
labels = ["conventional" if law == "none" else law for law in laws]
fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
for ax, (key, scale, title) in zip(axes, items):
    vals = np.array([metrics[law][key] * scale for law in laws])
    ax.bar(labels, vals, color=[f"C{k}" for k in range(len(laws))])
    ax.set_ylabel(title)
    ax.tick_params(axis="x", labelrotation=45, labelsize=8)
    ax.grid(alpha=0.3, axis="y")
fig.suptitle("quarter car, ISO 8608 class C road at 20 m/s", fontsize=10)
fig.tight_layout()

# %%
# Time traces
# -----------
# :func:`inerter.plotting.ride_figure` draws the last seconds of one ride; passing
# the same axes overlays several (here the passive SAI and two controlled rides).
fig, axes = ride_figure(rides["passive"], seconds=3.0)
for law in ("skyhook", "groundhook"):
    ride_figure(rides[law], seconds=3.0, axes=axes)
axes[0].legend(["passive (0 A)", "skyhook", "groundhook"], fontsize=8, loc="upper right")
axes[0].set_title("quarter car: passive, skyhook and groundhook", fontsize=10)

plt.show()
