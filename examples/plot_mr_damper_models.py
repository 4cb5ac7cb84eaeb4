"""
Phenomenological MR-damper models fitted to a record
====================================================

The SAI's MR element is a Coulomb element in eq. 7; a real MR device shows hysteresis
at the velocity reversals and a lag of its force behind the command.  This example
fits three of the models of :mod:`inerter.mrmodels` -- Bingham (Coulomb friction and
a dashpot), the viscous Dahl model (friction with a pre-sliding compliance) and
Spencer et al.'s (1997) modified Bouc–Wen model -- to the first
60 % of an MR-damper record and judges them on the remaining 40 %, which the fits did
not see, by their normalised RMS error (NRMSE).  The record,
``mr_damper_spencer.csv`` from :mod:`inerter.samples`, is made by the Spencer model
with 1 % force noise in the column layout and units of Dyke's measured record
(NEES-2012-1158), so the same column map reads both.
"""

# %%
# Read a slice of the record
# --------------------------
# :data:`inerter.report.DYKE_COLUMNS` maps Dyke's columns onto the package's names
# and SI units: displacement ``D`` and velocity ``V`` in cm and cm/s (× 0.01), command
# ``Y`` in V, force ``F`` in N.  The first 4 s (4000 samples at 1 kHz) keep the fits
# to a few seconds.
import matplotlib.pyplot as plt

from inerter.io import Record, read_record
from inerter.mrmodels import MODELS, compare_models
from inerter.plotting import model_comparison_figure
from inerter.report import DYKE_COLUMNS
from inerter.samples import sample_path

full = read_record(sample_path("mr_damper_spencer.csv"), columns=DYKE_COLUMNS)
k = int(4.0 * full.sample_rate)
rec = Record(full.name, full.time[:k], full.x1[:k], full.force[:k],
             velocity=full.velocity[:k], voltage=full.voltage[:k])
print(f"{rec.name}: {rec.time.size} samples, {rec.duration:.2f} s, peak force "
      f"{abs(rec.force).max():.0f} N, command 0-{rec.voltage.max():g} V")

# %%
# Fit and compare
# ---------------
# :func:`~inerter.mrmodels.compare_models` fits each model by least squares from
# Spencer et al.'s published values (``starts=1``: no random restarts, to keep it
# quick) and runs the fitted model on through the held-out part, so its internal
# states there are those the record gives them.  (``"bouc-wen"`` and ``"lugre"`` fit
# the same way but take far longer on this record.)
comp = compare_models(["bingham", "dahl", "spencer"], rec, train_fraction=0.6, starts=1)
print(comp.to_markdown())
for name, f in comp.fits.items():
    print(f"{name:9s} NRMSE train {f.nrmse_train:.3f}, held out {f.nrmse_validation:.3f}")
# The record's 1 % noise alone gives an NRMSE of about 0.01·max|F| / std(F):
print(f"noise floor about {0.01 * abs(full.force).max() / rec.force.std():.3f}")

# %%
# A fitted model's values
# -----------------------
# ``ModelFit.values`` are in SI (their units in ``ModelFit.units``), with standard
# errors from the Jacobian at the optimum.  The record was made by the Spencer model
# at Spencer et al.'s published values (``MODELS["spencer"].start``), so its fit can
# be checked against them; ``A`` is held (it is redundant with the scale of z).
sp = comp.fits["spencer"]
truth = dict(zip(MODELS["spencer"].params, MODELS["spencer"].start))
for p, v in sp.values.items():
    se = sp.stderr.get(p)
    print(f"  {p:8s} {v:11.4g} {'(held)   ' if se is None else f'± {se:7.2g}'} "
          f"truth {truth[p]:10.4g} {sp.units[p]}")

# %%
# Force-time and force-velocity loops on held-out data
# ----------------------------------------------------
# Each model's force along the whole slice (:meth:`~inerter.mrmodels.ModelFit.force`),
# drawn by :func:`inerter.plotting.model_comparison_figure` over the first half second
# held out.
# Bingham's force is a single-valued function of the velocity at a given command, so
# it jumps at every reversal; the hysteretic models follow the loops.
preds = {name: f.force(rec.time, rec.x1, rec.velocity, rec.voltage)
         for name, f in comp.fits.items()}
i0 = comp.validation[0]
fig, axes = model_comparison_figure(rec, preds, window=(rec.time[i0], rec.time[i0] + 0.5))

plt.show()
