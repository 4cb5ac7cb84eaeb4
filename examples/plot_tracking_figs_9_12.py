"""
Equivalent-inertance tracking (Figs. 9 and 12)
==============================================

The SAI can emulate an inerter of a chosen inertance b* by setting its MR force in real
time so that the device force approaches b*·Δa.  This example ramps b* from 0 to
6000 kg over 10 s on the rig (20 mm at 1 Hz, nonlinear model eq. 7), as in the paper's
Fig. 9 (no compensator, inherent friction 0 N and 50 N) and Fig. 12 (with the
compensator of eq. 9, a parallel force element).  The MR force only opposes the
relative velocity, so without the compensator b* is reached only in part of each cycle.
"""

# %%
# Run the three cases
# -------------------
# :class:`~inerter.systems.TrackSetup` holds the rig, the target
# (:class:`~inerter.controllers.Target`: a ramp 0 → 6000 kg over [0, 10] s) and the
# bounds: the MR force within 0 to 4 kN (the paper's
# :data:`~inerter.report.PAPER_FORCE_BOUND`; the default would be the device chain's
# F_MR(1 A) = 3603 N).  The controller samples at 1 kHz.  The SAI is the prototype's
# b = 600 kg, k_s and c_s with the friction f [N] of each case and no fixed MR force.
import matplotlib.pyplot as plt

from inerter import PROTOTYPE, SAIModel
from inerter.controllers import Target
from inerter.plotting import tracking_figure
from inerter.report import PAPER_FORCE_BOUND
from inerter.systems import TrackSetup, run_track

duration = 10.0  # s
cases = {"Fig. 9, f = 0 N": (0.0, False), "Fig. 9, f = 50 N": (50.0, False),
         "Fig. 12, f = 50 N, with compensator": (50.0, True)}
runs = {}
for name, (friction, compensator) in cases.items():
    sai = SAIModel(inertance=PROTOTYPE.inertance, friction=friction, mr_force=0.0,
                   screw_stiffness=PROTOTYPE.screw_stiffness,
                   screw_damping=PROTOTYPE.screw_damping)
    setup = TrackSetup(target=Target(0.0, 6000.0, 0.0, duration), sai=sai,
                       compensator=compensator, f_max=PAPER_FORCE_BOUND)
    runs[name] = run_track(setup, duration=duration)

# %%
# The equivalent inertance per cycle
# ----------------------------------
# :meth:`~inerter.systems.TrackResult.summary` fits one inertance b' [kg] per cycle by
# least squares (force against relative acceleration) and gives the energy each
# element absorbs or supplies [J].  Without the compensator b' falls further behind b*
# as b* grows; with it b' follows b*, and the compensator must *supply* energy each
# cycle (what the MR element and friction dissipate): it cannot be a passive damper.
tables = {name: r.summary() for name, r in runs.items()}
comp = tables["Fig. 12, f = 50 N, with compensator"]
print("cycle  b* [kg]  b' f=0 N  b' f=50 N  b' comp.  comp. net supply [J]")
for k in range(len(comp)):
    b = [tables[name]["fitted_inertance_kg"][k] for name in cases]
    print(f"{k + 1:5d}  {comp['target_inertance_kg'][k]:7.0f}  {b[0]:8.0f}  {b[1]:9.0f}  "
          f"{b[2]:8.0f}  {comp['compensator_net_supplied_J'][k]:19.1f}")

# %%
# Figures
# -------
# :func:`inerter.plotting.tracking_figure`: the instantaneous b' = F/Δa (masked where
# Δa is under 5 % of its peak in magnitude), the per-cycle b' and the target; the
# device, MR and compensator forces; and the power each one absorbs or supplies.
for name, r in runs.items():
    fig, _ = tracking_figure(r)
    fig.suptitle(f"{name}: b* 0 → 6000 kg, 20 mm at 1 Hz", fontsize=10)
    fig.tight_layout()

plt.show()
