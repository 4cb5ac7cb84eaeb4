"""Analysis of runs: equivalent inertance, reachability, per-cycle energy accounting."""
from __future__ import annotations

import math

import numpy as np

from ._errors import InerterValueError

__all__ = [
    "MASK_FRACTION",
    "equivalent_inertance",
    "cycle_slices",
    "cycle_inertance",
    "energy_split",
    "analytic_reachable_fraction",
]

#: b' = F/Δa is masked where |Δa| is below this fraction of its peak over the run.
MASK_FRACTION = 0.05


def equivalent_inertance(force, rel_acc, *, mask_fraction: float = MASK_FRACTION):
    """Instantaneous equivalent inertance ``b' = F/Δa`` [kg] (paper eq. 6).

    The ratio is undefined where the relative acceleration crosses zero; samples with
    ``|Δa| < mask_fraction · max|Δa|`` are NaN.

    Examples
    --------
    >>> import numpy as np
    >>> b = equivalent_inertance(np.array([300.0, 1.0, -600.0]), np.array([0.1, 1e-5, -0.2]))
    >>> [None if np.isnan(v) else round(float(v)) for v in b]
    [3000, None, 3000]
    """
    force = np.asarray(force, dtype=float)
    rel_acc = np.asarray(rel_acc, dtype=float)
    peak = np.max(np.abs(rel_acc)) if rel_acc.size else 0.0
    out = np.full(force.shape, np.nan)
    ok = np.abs(rel_acc) >= mask_fraction * peak
    ok &= rel_acc != 0
    out[ok] = force[ok] / rel_acc[ok]
    return out


def cycle_slices(time, frequency: float):
    """Index slices of the whole excitation cycles ``[k/f, (k+1)/f)`` within ``time``."""
    if not frequency > 0:
        raise InerterValueError(f"`frequency` must be positive, got {frequency!r}.")
    time = np.asarray(time)
    period = 1.0 / frequency
    n = int(math.floor((time[-1] - time[0]) / period + 1e-9))
    out = []
    for k in range(n):
        lo = time[0] + k * period
        i0 = int(np.searchsorted(time, lo - 1e-9))
        i1 = int(np.searchsorted(time, lo + period - 1e-9))
        out.append(slice(i0, i1))
    return out


def cycle_inertance(time, force, rel_acc, frequency: float) -> np.ndarray:
    """Least-squares inertance of each cycle, ``argmin_b Σ (F − b·Δa)²`` [kg].

    Over a whole cycle of a sine the Coulomb and viscous parts are orthogonal to Δa, so
    this is the inerter part of the force.
    """
    force = np.asarray(force, dtype=float)
    rel_acc = np.asarray(rel_acc, dtype=float)
    out = []
    for s in cycle_slices(time, frequency):
        a = rel_acc[s]
        den = float(a @ a)
        out.append(float(force[s] @ a) / den if den > 0 else float("nan"))
    return np.array(out)


def energy_split(time, force, rel_vel, frequency: float | None = None) -> dict:
    """Energy an element absorbs and supplies [J] (trapezoidal in time).

    ``force`` is its tension and ``rel_vel`` the relative velocity of its ends, so
    ``P = F·Δv`` is the power it absorbs (≥ 0 for a dissipative element).  Returns
    totals, or per-cycle arrays when ``frequency`` is given, plus the peak supplied
    power [W].
    """
    t = np.asarray(time, dtype=float)
    p = np.asarray(force, dtype=float) * np.asarray(rel_vel, dtype=float)

    def part(s):
        pp = p[s]
        tt = t[s]
        if pp.size < 2:
            return 0.0, 0.0, 0.0
        absorbed = float(np.trapezoid(np.clip(pp, 0, None), tt))
        supplied = float(np.trapezoid(np.clip(-pp, 0, None), tt))
        return absorbed, supplied, float(max(0.0, -pp.min()))

    if frequency is None:
        a, s_, pk = part(slice(None))
        return {"absorbed_J": a, "supplied_J": s_, "net_absorbed_J": a - s_, "peak_supplied_W": pk}
    rows = [part(s) for s in cycle_slices(t, frequency)]
    arr = np.array(rows).reshape(-1, 3)
    return {"absorbed_J": arr[:, 0], "supplied_J": arr[:, 1],
            "net_absorbed_J": arr[:, 0] - arr[:, 1], "peak_supplied_W": arr[:, 2]}


def analytic_reachable_fraction(target: float, inertance: float, friction: float,
                                amplitude: float, frequency: float, f_max: float) -> float:
    """Fraction of a sine cycle in which a dissipative MR force can add exactly what an
    inertance ``target`` needs beyond the device's own ``inertance`` and ``friction``.

    With ``x = A sin θ`` the extra force needed along the velocity is
    ``−(b* − b)·Aω²·sin θ·sgn(cos θ) − f``; it must lie in ``(0, F_max]``.  That happens
    in the two quarter-cycles where the sign is right, for
    ``f < |b* − b|·Aω²·|sin θ| ≤ f + F_max``, a fraction
    ``(arcsin min(1, (f+F_max)/D) − arcsin min(1, f/D)) / π`` with ``D = |b* − b|·Aω²``.

    Examples
    --------
    >>> round(analytic_reachable_fraction(3000, 600, 0, 0.02, 1.0, 1e9), 3)  # half a cycle
    0.5
    """
    D = abs(target - inertance) * amplitude * (2 * math.pi * frequency) ** 2
    if D == 0:
        return 0.0
    hi = math.asin(min(1.0, (friction + f_max) / D))
    lo = math.asin(min(1.0, friction / D))
    return (hi - lo) / math.pi
