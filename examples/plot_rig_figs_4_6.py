"""
The test rig: ideal against nonlinear model (Figs. 4A-6B)
==========================================================

The paper's test rig drives one end of the semi-active inerter (SAI) with a sine and
reads the force at the fixed end.  This example runs the six cases of Figs. 4A, 4B, 5A,
5B, 6A and 6B (:data:`inerter.report.RIG_CASES`) with the default prototype
(:data:`inerter.PROTOTYPE`) under the ideal model (eq. 6) and the nonlinear model (eq. 7,
the ball screw's stiffness k_s and damping c_s in series), and draws their force-time,
force-displacement and force-velocity loops over the last two cycles.
"""

# %%
# Run the six cases
# -----------------
# Each case is a coil current [A], a frequency [Hz] and an amplitude [m].
# :meth:`~inerter.SAIModel.from_device` takes the device chain to the lumped model:
# b = 600 kg, f = 310 N, F_MR(I) from the coil and the fluid, c_vis = 760 N·s/m.
# Four cycles from rest; the last one is the steady state.
import matplotlib.pyplot as plt

from inerter import PROTOTYPE, RigSetup, SAIModel, run_rig
from inerter.plotting import rig_loops
from inerter.report import RIG_CASES, rig_case_metrics


def run_case(case, model):
    sai = SAIModel.from_device(PROTOTYPE, current=case.current, model=model)
    setup = RigSetup(amplitude=case.amplitude, frequency=case.frequency, sai=sai)
    return run_rig(setup, duration=4.0 / case.frequency, dt=1e-3)


runs = {case.figure: (run_case(case, "nonlinear"), run_case(case, "ideal"))
        for case in RIG_CASES}

# %%
# Peak forces
# -----------
# :func:`~inerter.report.rig_case_metrics` measures the last cycle: the peak force of
# each model [N] and the RMS [N] of the nonlinear force's content above 8 Hz, the
# ringing of the screw's stiffness with the inertance after each force reversal
# (near sqrt(k_s/b)/2π = 15.2 Hz).
print("fig.  I [A]  f [Hz]  A [mm]  F_MR [N]  peak ideal [N]  peak nonlinear [N]  "
      "ringing RMS [N]")
for case in RIG_CASES:
    nl, ideal = runs[case.figure]
    q = rig_case_metrics(nl, ideal)
    print(f"{case.figure:>4}  {case.current:5.2f}  {case.frequency:6.2f}  "
          f"{case.amplitude * 1e3:6.0f}  {nl.setup.sai.mr_force:8.0f}  "
          f"{q['peak_ideal_N']:14.0f}  {q['peak_nonlinear_N']:18.0f}  "
          f"{q['fluctuation_rms_N']:15.0f}")

# %%
# Force loops
# -----------
# One row per case (:func:`inerter.plotting.rig_loops`): the nonlinear model solid, the
# ideal one dashed.  The ideal force is the Coulomb plateau f + F_MR with the viscous
# c_vis·ẋ1 and the inertial b·ẍ1 on top; the nonlinear one overshoots it at every
# reversal and rings, more so at higher frequency and current.
fig, axes = plt.subplots(len(RIG_CASES), 3, figsize=(13, 2.7 * len(RIG_CASES)))
for row, case in zip(axes, RIG_CASES):
    nl, ideal = runs[case.figure]
    rig_loops(nl, ideal=ideal, cycles=2, axes=row, title=f"Fig. {case.figure}: "
              f"{case.current:g} A, {case.frequency:g} Hz, {case.amplitude * 1e3:g} mm")
    row[2].locator_params(axis="x", nbins=5)
fig.tight_layout()

plt.show()
