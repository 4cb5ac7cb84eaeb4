"""
Identifying eq. 7 from rig records (CSV)
========================================

The paper identifies its nonlinear model (eq. 7) in two stages (eq. 8): the inherent
friction f from a slow test at 0 A, then the ball screw's stiffness k_s and damping
c_s and the MR force F_MR at each current from faster tests, jointly.  This example
runs that workflow on the rig records shipped in :mod:`inerter.samples`, read with
:func:`inerter.io.read_record`, and compares the fitted values with the prototype's.
The records are synthetic (the paper publishes no data): eq. 7 at the prototype's
values with a logger's effects added (1 % force noise, 2 µm displacement noise, an
8 N load-cell offset, sampling jitter and a 2 % third harmonic in the servo motion).
"""

# %%
# Read the records
# ----------------
# Each file has the columns ``time_s, x1_m, force_N, current_A`` (SI);
# :func:`~inerter.samples.sample_path` gives a sample's place in the installed package.
import matplotlib.pyplot as plt

from inerter import PROTOTYPE
from inerter.identify import fit_rig, identify_friction
from inerter.io import read_record
from inerter.plotting import fit_overlay
from inerter.samples import sample_path

slow = read_record(sample_path("rig_friction_0.1Hz_0A.csv"))
records = [read_record(sample_path(name)) for name in
           ("rig_0.5Hz_0.5A.csv", "rig_1Hz_0.5A.csv", "rig_1Hz_1A.csv")]
for rec in (slow, *records):
    print(f"{rec.name:26s} {rec.current:.1f} A, {rec.duration:5.1f} s at "
          f"{rec.sample_rate:5.0f} Hz")

# %%
# Stage 1: friction from the slow 0 A record
# ------------------------------------------
# At 0.1 Hz the inertial force is small and there is no MR force:
# :func:`~inerter.identify.identify_friction` fits f·sgn(ẋ1) + c·ẋ1 + F0 to the force
# minus b·ẍ1 away from the reversals (b held at the prototype's 600 kg).
fe = identify_friction(slow, inertance=PROTOTYPE.inertance)
print(f"f = {fe.friction:.1f} ± {fe.friction_stderr:.1f} N  (prototype: "
      f"{PROTOTYPE.friction:g} N); offset F0 = {fe.offset:.1f} ± {fe.offset_stderr:.1f} N")

# %%
# Stage 2: the joint fit of eq. 7
# -------------------------------
# :func:`~inerter.identify.fit_rig` simulates eq. 7 along each record's measured motion
# and fits k_s [N/m], c_s [N·s/m], the force offset [N] and F_MR [N] per current
# level by least squares, with f held at the stage-1 value.  The start is away from
# the truth on purpose (k_s = 3e6 N/m, c_s = 4000 N·s/m).
fit = fit_rig(records, friction=fe.friction, inertance=PROTOTYPE.inertance,
              initial={"screw_stiffness": 3.0e6, "screw_damping": 4000.0})
truth = {
    "screw_stiffness_N_per_m": PROTOTYPE.screw_stiffness,
    "screw_damping_Ns_per_m": PROTOTYPE.screw_damping,
    "friction_N": PROTOTYPE.friction,
    "force_offset_N": 8.0,
    "inertance_kg": PROTOTYPE.inertance,
    "mr_force_N[0.5]": float(PROTOTYPE.field_force(0.5)),
    "mr_force_N[1.0]": float(PROTOTYPE.field_force(1.0)),
}
print(fit.to_markdown(truth))

# %%
# Values ± standard errors
# ------------------------
# ``fit.values`` and ``fit.stderr`` are keyed by parameter name; the last column of
# the table above is (fitted − truth) / standard error.
for name in fit.fitted:
    print(f"{name:26s} {fit.values[name]:12.6g} ± {fit.stderr[name]:.3g}")

# %%
# Measured against fitted force
# -----------------------------
# :func:`inerter.plotting.fit_overlay` draws each record's force over time and over
# the displacement x1, measured (grey dots) and fitted eq. 7 (line).  The model starts
# from rest while each record starts mid-motion: its first period (the ``transient``
# of ``fit_rig``, at least 1 s) is a start-up transient, left out of the fit.
fig, axes = fit_overlay(records, fit)

plt.show()
