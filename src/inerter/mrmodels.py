"""Phenomenological MR-damper models driven by a measured motion, and their fits.

The force of a real MR device (a damper, or the SAI's MR element) shows what eq. 7's
rigid Coulomb element cannot: hysteresis at the velocity reversals, a pre-yield
(visco-elastic) region and a lag of the force behind its command.  The models the field
uses for it, each driven here by a record's displacement ``x`` [m], velocity ``ẋ``
[m/s] and command voltage ``v`` [V] (Spencer, Dyke, Sain & Carlson 1997, *J. Eng.
Mech.* 123:230), with the command filtered ``u̇ = −η (u − v)`` and every voltage-
dependent parameter affine in ``u`` (``c0 = c0a + c0b u`` ...):

``"bingham"``
    ``F = (fca + fcb u)·sgn(ẋ) + (c0a + c0b u) ẋ + f0``: Coulomb friction and a dashpot.
``"bouc-wen"``
    ``F = (c0a + c0b u) ẋ + k0 (x − x0) + (αa + αb u) z``,
    ``ż = −γ |ẋ| z |z|^(n−1) − β ẋ |z|^n + A ẋ``: hysteresis through the evolutionary
    variable ``z`` [m].
``"spencer"``
    the modified Bouc–Wen model: the Bouc–Wen element acts on ``x − y``, an internal
    coordinate ``y`` behind a dashpot ``c1 = c1a + c1b u`` (the roll-off at low
    velocity): ``ẏ = (α z + c0 ẋ + k0 (x − y)) / (c0 + c1)``,
    ``ż = −γ |ẋ − ẏ| z |z|^(n−1) − β (ẋ − ẏ) |z|^n + A (ẋ − ẏ)``,
    ``F = c1 ẏ + k1 (x − x0)``.

``"dahl"``
    the viscous Dahl model: ``F = k0 (x − x0) + (c0a + c0b u) ẋ + (fda + fdb u) z``,
    ``ż = σ (ẋ − |ẋ| z)``: friction with a pre-sliding compliance (``z`` in [−1, 1]).
``"lugre"``
    LuGre friction with a Stribeck curve: ``F = k0 (x − x0) + (c0a + c0b u) ẋ + σ0 z +
    σ1 ż``, ``ż = ẋ − σ0 |ẋ| z / g(ẋ)``, ``g = fc + (fs − fc) exp(−(ẋ/vs)²)`` with
    ``fc = fca + fcb u`` and ``fs = fsa + fsb u``.

The laws are those of the engine's hysteretic network elements (one definition,
:mod:`inerter.engine._hysteresis`), so a model fitted here can be placed in a network
with :meth:`inerter.network.Network.add_hysteretic`.

``n`` is 2 (as Spencer et al. fix it).  The drive is interpolated linearly between
samples (the record's own resolution) and the states are integrated by compiled loops,
so a fit of the 74 000-sample record costs seconds, not a Python loop per sample.
Bingham's filter and the Bouc–Wen and Dahl models are integrated in closed form: along
the path ``ξ = ∫ẋ dt`` Bouc–Wen's ``z`` obeys the Riccati equation ``dz/dξ = A − κ z²``
with ``κ = γ sgn(ẋ) sgn(z) + β`` constant between the sign changes, which the loop
locates, and Dahl's the linear ``dz/dξ = σ (1 − sgn(ẋ) z)`` (:func:`_along_path`).  The
other models' states go by fourth-order Runge–Kutta with
``substeps`` steps per sample, by default as many as the parameters and the record ask
(:func:`auto_substeps`): Spencer's Bouc–Wen variable is stiff at high velocity (its rate
reaches ``2 (|β| + |γ|) |ẋ − ẏ| z_max``, 5e4 1/s with Spencer's values at 0.6 m/s), and
an explicit step beyond its stability limit gives a finite but wrong force.

Units are SI throughout (Spencer et al. give N, cm, s: ``N·s/cm`` is 100 N·s/m,
``cm⁻²`` is 1e4 m⁻²).
"""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from contextlib import contextmanager

import numpy as np

from ._errors import InerterValueError
from .engine import _hysteresis as _hy
from .engine._jit import njit

__all__ = ["MODELS", "ModelFit", "ModelComparison", "compare_models", "fit_model", "load_fits",
           "model_force", "nrmse", "auto_substeps"]


@dataclass(frozen=True)
class _Model:
    """A model's parameters: names (with units), bounds and the starting values (SI)."""

    name: str
    params: tuple  # names, in the kernel's order
    units: tuple
    start: tuple  # Spencer et al. (1997), in SI
    lower: tuple
    upper: tuple
    needs_voltage: bool = True


_INF = np.inf
MODELS = {
    "bingham": _Model(
        "bingham", ("fca", "fcb", "c0a", "c0b", "f0", "eta"),
        ("N", "N/V", "N s/m", "N s/m/V", "N", "1/s"),
        (300.0, 600.0, 2.0e3, 4.0e3, 0.0, 190.0),
        (0.0, 0.0, 0.0, 0.0, -_INF, 1.0), (_INF,) * 4 + (_INF, 1e4)),
    "bouc-wen": _Model(
        "bouc-wen", _hy.PARAMS["bouc-wen"], _hy.UNITS["bouc-wen"],
        (2.1e3, 3.5e2, 4.69e3, 0.0, 1.4e4, 6.95e4, 3.63e6, 3.63e6, 301.0, 190.0),
        (0.0, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, -_INF, 0.0, 1.0),
        (_INF, _INF, _INF, 0.1, _INF, _INF, _INF, _INF, _INF, 1e4)),
    "spencer": _Model(
        "spencer", _hy.PARAMS["spencer"], _hy.UNITS["spencer"],
        (2.1e3, 3.5e2, 4.69e3, 2.83e4, 2.95e2, 5.0e2, 0.0, 1.4e4, 6.95e4, 3.63e6, 3.63e6,
         301.0, 190.0),
        (0.0, 0.0, 0.0, 1.0, 0.0, 0.0, -0.1, 0.0, 0.0, 0.0, -_INF, 0.0, 1.0),
        (_INF, _INF, _INF, _INF, _INF, _INF, 0.1, _INF, _INF, _INF, _INF, _INF, 1e4)),
    "dahl": _Model(
        "dahl", _hy.PARAMS["dahl"], _hy.UNITS["dahl"],
        (4.69e3, 0.0, 2.0e3, 4.0e3, 300.0, 600.0, 1.0e3, 190.0),
        (0.0, -0.1, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0),
        (_INF, 0.1, _INF, _INF, _INF, _INF, 1e7, 1e4)),
    # the Coulomb and static levels kept >= 10 N (a free LuGre fit drove g to zero and
    # the bristle equation, of rate sigma0 |v| / g(v), stiff: 580 s for one fit); the
    # start is Dahl's (fs = fc, sigma0 = sigma fd, no bristle damping), where LuGre is
    # the Dahl model
    "lugre": _Model(
        "lugre", _hy.PARAMS["lugre"], _hy.UNITS["lugre"],
        (4.69e3, 0.0, 2.0e3, 4.0e3, 300.0, 600.0, 300.0, 600.0, 0.02, 3.0e5, 0.0, 190.0),
        (0.0, -0.1, 0.0, 0.0, 10.0, 0.0, 10.0, 0.0, 1e-3, 1e2, 0.0, 1.0),
        (_INF, 0.1, _INF, _INF, _INF, _INF, _INF, _INF, 1.0, 1e8, 1e4, 1e4)),
}


# ------------------------------------------------------------------ compiled loops
@njit(inline="always")
def _filtered(u, volt, k, h, eta):
    """The filtered command ``u̇ = −η (u − v)`` at sample ``k`` from ``u`` at ``k − 1``,
    ``h`` later: exact for a command linear over the sample."""
    e = math.exp(-eta * h)
    g = (1.0 - e) / (eta * h) if eta * h > 1e-12 else 1.0 - 0.5 * eta * h
    return volt[k] + (u - volt[k - 1]) * e - (volt[k] - volt[k - 1]) * g


@njit(nogil=True)  # (a fit's Jacobian columns run side by side in threads)
def _bingham(p, t, x, v, volt, n_sub, out, st):
    """The Bingham force into ``out``, the filtered command at each sample into
    ``st[:, 0]`` (the model has no other state)."""
    eta = p[5]
    u = volt[0]
    for k in range(t.size):
        if k > 0:
            u = _filtered(u, volt, k, t[k] - t[k - 1], eta)
        st[k, 0] = u
        st[k, 1] = x[k]
        st[k, 2] = 0.0
    _bingham_along(p, x, v, st, out)


@njit(nogil=True)
def _bingham_along(p, x, v, st, out):
    """The Bingham force at each sample from its filtered command ``st[:, 0]``."""
    fca, fcb, c0a, c0b, f0 = p[0], p[1], p[2], p[3], p[4]
    for k in range(v.size):
        u = st[k, 0]
        s = 1.0 if v[k] > 0.0 else (-1.0 if v[k] < 0.0 else 0.0)
        out[k] = (fca + fcb * u) * s + (c0a + c0b * u) * v[k] + f0


#: the engine's kind codes of the laws :func:`_along_path` integrates in closed form
_K_BOUC_WEN = _hy.KINDS["bouc-wen"]
_K_DAHL = _hy.KINDS["dahl"]


@njit(inline="always")
def _riccati(z0, A, kap, dxi):
    """``z`` after ``dxi`` of ``dz/dξ = A − κ z²`` from ``z0``, in closed form (Bouc–Wen's
    ``n = 2`` variable against the path ``ξ = ∫ẋ dt``, while the signs of ``ẋ`` and ``z``
    hold): ``r tanh`` or ``r coth`` toward the ceiling ``r = sqrt(A/κ)``, ``ρ tan`` where
    ``A/κ < 0``, a line or a hyperbola where ``κ`` or ``A`` is 0."""
    if dxi == 0.0:
        return z0
    if kap == 0.0:
        return z0 + A * dxi
    if A == 0.0:
        return z0 / (1.0 + kap * z0 * dxi)
    q = A / kap
    if q > 0.0:
        r = math.sqrt(q)
        a = abs(z0)
        if a < r:
            return r * math.tanh(kap * r * dxi + math.atanh(z0 / r))
        if a > r:
            return r / math.tanh(kap * r * dxi + math.atanh(r / z0))
        return z0
    rho = math.sqrt(-q)
    return rho * math.tan(A * dxi / rho + math.atan(z0 / rho))


@njit(inline="always")
def _to_zero(z0, A, kap):
    """The path ``ξ`` that :func:`_riccati` takes from ``z0`` to ``z = 0`` (its sign the
    direction; ``inf``: never, beyond a ceiling or at it)."""
    if kap == 0.0:
        return -z0 / A if A != 0.0 else math.inf
    if A == 0.0:
        return math.inf
    q = A / kap
    if q > 0.0:
        r = math.sqrt(q)
        if abs(z0) >= r:
            return math.inf
        return -math.atanh(z0 / r) / (kap * r)
    rho = math.sqrt(-q)
    return -math.atan(z0 / rho) * rho / A


@njit(linked=True)  # (called three times a substep: one body, linked into the loop)
def _bouc_wen_piece(z, A, gam, bet, dxi):
    """Bouc–Wen's ``z`` (``n = 2``) over a path ``dxi`` along which ``ẋ`` keeps its sign:
    ``ż = ẋ (A − (γ sgn(ẋ) sgn(z) + β) z²)``, exact, through ``z = 0`` where it crosses it
    (at most once: at 0 it moves with ``A dxi``)."""
    if dxi == 0.0:
        return z
    sw = 1.0 if dxi > 0.0 else -1.0
    if z == 0.0:
        sz = 1.0 if A * dxi > 0.0 else (-1.0 if A * dxi < 0.0 else 0.0)
    else:
        sz = 1.0 if z > 0.0 else -1.0
        kap = gam * sw * sz + bet
        xi0 = _to_zero(z, A, kap)
        if xi0 * sw > 0.0 and abs(xi0) < abs(dxi):  # (through 0: the other branch after)
            z = 0.0
            dxi = dxi - xi0
            sz = -sz
    return _riccati(z, A, gam * sw * sz + bet, dxi)


@njit(linked=True)
def _dahl_piece(z, sig, dxi):
    """Dahl's ``z`` over a path ``dxi`` along which ``ẋ`` keeps its sign ``s``: ``dz/dξ =
    σ (1 − s z)``, so ``z`` relaxes to ``s`` as ``exp(−σ |dxi|)``, exact (``expm1``: no
    cancellation over a short piece)."""
    if dxi == 0.0:
        return z
    s = 1.0 if dxi > 0.0 else -1.0
    return z + (z - s) * math.expm1(-sig * abs(dxi))


@njit(inline="always")
def _piece(kind, p, z, dxi):
    """The closed-form ``z`` of ``kind`` (Bouc–Wen or Dahl) over a path ``dxi`` of one
    sign of ``ẋ``."""
    if kind == _K_DAHL:
        return _dahl_piece(z, p[6], dxi)
    return _bouc_wen_piece(z, p[8], p[6], p[7], dxi)


@njit(nogil=True)
def _along_path(kind, p, t, x, v, volt, n_sub, out, st):
    """Bouc–Wen (``n = 2``) or Dahl exactly for the drive linear between samples: the
    filter in closed form (:func:`_filtered`, as Bingham's), ``y = ∫ẋ``, and ``z`` along
    the path ``∫ẋ dt`` by :func:`_piece`, each of the ``n_sub`` substeps split where
    ``ẋ`` changes sign.  No step limit: the equation's stiffness at high velocity costs
    nothing (RK4 needed 114 substeps per sample on the real record's Bouc–Wen optimum),
    and any ``n_sub`` gives the same states to round-off."""
    eta = _hy.eta_of(kind, p, 0)
    u = volt[0]
    y = x[0]
    z = 0.0
    for k in range(t.size):
        if k > 0:
            hk = t[k] - t[k - 1]
            u = _filtered(u, volt, k, hk, eta)
            h = hk / n_sub
            for j in range(n_sub):
                wa = v[k - 1] + (v[k] - v[k - 1]) * (j / n_sub)
                wb = v[k - 1] + (v[k] - v[k - 1]) * ((j + 1.0) / n_sub)
                if wa * wb < 0.0:  # ẋ through 0 at θ of the substep
                    th = wa / (wa - wb)
                    d1 = 0.5 * wa * th * h
                    d2 = 0.5 * wb * (1.0 - th) * h
                    z = _piece(kind, p, z, d1)
                    z = _piece(kind, p, z, d2)
                    y += d1 + d2
                else:
                    d = 0.5 * (wa + wb) * h
                    z = _piece(kind, p, z, d)
                    y += d
        st[k, 0] = u
        st[k, 1] = y
        st[k, 2] = z
    _force_along(kind, p, x, v, st, out)


# the state models' kinds (the order of their parameters: MODELS); their laws are the
# engine's hysteretic elements' (one definition, :mod:`inerter.engine._hysteresis`)
_KIND = {m: _hy.KINDS[m] for m in ("bouc-wen", "spencer", "dahl", "lugre")}


@njit(nogil=True)
def _hysteretic(kind, p, t, x, v, volt, n_sub, out, st):
    """RK4 on (u, y, z) of the state model ``kind``, ``n_sub`` steps per sample, the drive
    linear in between: the force into ``out``, the states at each sample into ``st``."""
    eta = _hy.eta_of(kind, p, 0)
    u = volt[0]
    y = x[0]
    z = 0.0
    for k in range(t.size):
        if k > 0:
            h = (t[k] - t[k - 1]) / n_sub
            for j in range(n_sub):
                s0 = j / n_sub
                sm = (j + 0.5) / n_sub
                s1 = (j + 1.0) / n_sub
                xa = x[k - 1] + (x[k] - x[k - 1]) * s0
                xm = x[k - 1] + (x[k] - x[k - 1]) * sm
                xb = x[k - 1] + (x[k] - x[k - 1]) * s1
                va = v[k - 1] + (v[k] - v[k - 1]) * s0
                vm = v[k - 1] + (v[k] - v[k - 1]) * sm
                vb = v[k - 1] + (v[k] - v[k - 1]) * s1
                ca = volt[k - 1] + (volt[k] - volt[k - 1]) * s0
                cm = volt[k - 1] + (volt[k] - volt[k - 1]) * sm
                cb = volt[k - 1] + (volt[k] - volt[k - 1]) * s1
                u1 = -eta * (u - ca)
                y1, z1 = _hy.rates(kind, p, 0, xa, va, u, y, z)
                uu = u + 0.5 * h * u1
                u2 = -eta * (uu - cm)
                y2, z2 = _hy.rates(kind, p, 0, xm, vm, uu, y + 0.5 * h * y1, z + 0.5 * h * z1)
                uu = u + 0.5 * h * u2
                u3 = -eta * (uu - cm)
                y3, z3 = _hy.rates(kind, p, 0, xm, vm, uu, y + 0.5 * h * y2, z + 0.5 * h * z2)
                uu = u + h * u3
                u4 = -eta * (uu - cb)
                y4, z4 = _hy.rates(kind, p, 0, xb, vb, uu, y + h * y3, z + h * z3)
                u += h / 6.0 * (u1 + 2.0 * u2 + 2.0 * u3 + u4)
                y += h / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4)
                z += h / 6.0 * (z1 + 2.0 * z2 + 2.0 * z3 + z4)
        st[k, 0] = u
        st[k, 1] = y
        st[k, 2] = z
    _force_along(kind, p, x, v, st, out)


@njit(nogil=True)
def _force_along(kind, p, x, v, st, out):
    """The force of the state model ``kind`` at each sample from its states ``st``."""
    for k in range(v.size):
        out[k] = _hy.force(kind, p, 0, x[k], v[k], st[k, 0], st[k, 1], st[k, 2])


def model_force(model: str, params, time, displacement, velocity, voltage=None, *,
                substeps: int | None = None) -> np.ndarray:
    """The force [N] of ``model`` (:data:`MODELS`) with ``params`` (a mapping by name or
    a sequence in the model's order, SI) driven by the measured ``displacement`` [m],
    ``velocity`` [m/s] and command ``voltage`` [V] at ``time`` [s] (zero voltage when
    None); ``substeps`` Runge–Kutta steps per sample (default :func:`auto_substeps`)."""
    spec = _spec(model)
    p = _param_vector(spec, params)
    t = np.ascontiguousarray(time, dtype=float)
    x = np.ascontiguousarray(displacement, dtype=float)
    v = np.ascontiguousarray(velocity, dtype=float)
    c = np.zeros_like(t) if voltage is None else np.ascontiguousarray(voltage, dtype=float)
    if not (t.shape == x.shape == v.shape == c.shape) or t.ndim != 1 or t.size < 2:
        raise InerterValueError("time, displacement, velocity and voltage must be 1-D arrays "
                                "of one length (>= 2).")
    if substeps is None:
        substeps = auto_substeps(spec.name, p, t, v, c)
    if not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise InerterValueError(f"`substeps` must be an integer >= 1, got {substeps!r}.")
    return _evaluate(spec, p, t, x, v, c, int(substeps))


def _evaluate(spec: _Model, p, t, x, v, c, n_sub: int, states=None) -> np.ndarray:
    """The compiled loop of :func:`model_force` on checked, contiguous arrays (every
    evaluation of a model goes through here); the states at each sample, ``(u, y, z)``,
    into ``states`` (an ``(n, 3)`` array) when given."""
    out = np.empty_like(t)
    st = np.empty((t.size, 3)) if states is None else states
    if spec.name == "bingham":
        _bingham(p, t, x, v, c, n_sub, out, st)
    elif spec.name in _EXACT:  # (Bouc-Wen, Dahl)
        _along_path(_KIND[spec.name], p, t, x, v, c, n_sub, out, st)
    else:
        _hysteretic(_KIND[spec.name], p, t, x, v, c, n_sub, out, st)
    if not np.all(np.isfinite(out)):
        raise InerterValueError(f"model {spec.name!r}: the force overflowed with these "
                                "parameters (try more `substeps`).")
    return out


def _global_stage(resid, p0, scale, lo, hi, iterations, seed, workers=None):
    """Differential evolution over a box around ``p0`` (in the scaled coordinates).

    Each generation's trial points are evaluated together (``updating="deferred"``),
    through ``workers`` (a ``map`` over a thread pool: the compiled models release the
    interpreter's lock) where given: the same points in the same order either way, so
    the same result on one core or several."""
    from scipy.optimize import differential_evolution

    box_lo = np.where(p0 > 0, p0 / 10.0, np.where(np.isfinite(lo), lo, -10.0 * scale))
    box_hi = np.where(p0 > 0, p0 * 10.0, np.where(np.isfinite(hi), hi, 10.0 * scale))
    box_lo, box_hi = np.maximum(box_lo, lo), np.minimum(box_hi, hi)
    res = differential_evolution(lambda q: float(np.sum(resid(q) ** 2)),
                                 list(zip(box_lo / scale, box_hi / scale)), maxiter=iterations,
                                 popsize=8, tol=1e-6, seed=seed, polish=False,
                                 updating="deferred", workers=workers or map)
    return res.x


def auto_substeps(model: str, params, time, velocity, voltage=None, *,
                  courant: float = 2.0) -> int:
    """Runge–Kutta steps per sample so that the step times the model's fastest rate is at
    most ``courant`` (RK4 is stable to 2.78; on the real damper record with Spencer's
    values, 4 substeps, past the limit, give a force 21 % off, the 11 that ``courant=2``
    asks for 4e-5 of the peak, 48 give 3e-6):
    the rate bounded by ``2 (|β| + |γ|) max|ẋ| z_max`` (``z_max = sqrt(A / (β + γ))``,
    the Bouc–Wen variable's ceiling), the Spencer coupling ``A α_max / (c0 + c1)`` and
    ``k0 / (c0 + c1)``, and the filter's ``η``.  Bingham, Bouc–Wen and Dahl need 1 (their
    states are integrated in closed form: :func:`_bingham`, :func:`_along_path`)."""
    spec = _spec(model)
    if spec.name in _EXACT:
        return 1
    n = _substeps(spec, _param_vector(spec, params), *_drive_extent(time, velocity, voltage),
                  courant)
    if n > 10_000:
        raise InerterValueError(f"model {model!r}: these parameters need {n} steps per sample "
                                "(the model is too stiff for the record's sampling).")
    return n


def _drive_extent(time, velocity, voltage) -> tuple:
    """(longest sampling interval [s], max |velocity| [m/s], max |voltage| [V])."""
    t = np.asarray(time, dtype=float)
    h = float(np.max(np.diff(t))) if t.size > 1 else 0.0
    vmax = float(np.max(np.abs(velocity))) if np.size(velocity) else 0.0
    umax = float(np.max(np.abs(voltage))) if voltage is not None and np.size(voltage) else 0.0
    return h, vmax, umax


#: the models whose states the loops integrate in closed form: one step per sample
_EXACT = ("bingham", "bouc-wen", "dahl")


def _substeps(spec: _Model, p: np.ndarray, h: float, vmax: float, umax: float,
              courant: float = 2.0) -> int:
    if spec.name in _EXACT:
        return 1
    rate = _hy.rate_bound(spec.name, dict(zip(spec.params, p)), vmax, 0.0, umax)
    return max(1, int(math.ceil(rate * h / courant)) if math.isfinite(rate) else 1_000_000)


def _spec(model) -> _Model:
    try:
        return MODELS[model]
    except (KeyError, TypeError):
        raise InerterValueError(f"unknown model {model!r} (use {', '.join(MODELS)}).") from None


def _param_vector(spec: _Model, params) -> np.ndarray:
    if isinstance(params, dict):
        unknown = set(params) - set(spec.params)
        if unknown:
            raise InerterValueError(f"model {spec.name!r} has no parameter(s) "
                                    f"{', '.join(sorted(unknown))} ({', '.join(spec.params)}).")
        p = np.array([float(params.get(n, s)) for n, s in zip(spec.params, spec.start)])
    else:
        p = np.asarray(params, dtype=float).ravel()
        if p.size != len(spec.params):
            raise InerterValueError(f"model {spec.name!r} takes {len(spec.params)} parameters "
                                    f"({', '.join(spec.params)}), got {p.size}.")
    if not np.all(np.isfinite(p)):
        raise InerterValueError(f"model {spec.name!r}: parameters must be finite.")
    return p


def nrmse(measured, predicted) -> float:
    """RMS of the error over the RMS of the measured force around its mean (0: perfect,
    1: no better than the mean)."""
    m = np.asarray(measured, dtype=float)
    return float(np.sqrt(np.mean((np.asarray(predicted) - m) ** 2)) / np.std(m))


@dataclass
class ModelFit:
    """A fitted model: ``values`` (SI, by name), the train/validation NRMSE, the
    information criteria of the training fit and how long it took."""

    model: str
    values: dict
    units: dict
    nrmse_train: float
    nrmse_validation: float | None
    aic: float
    bic: float
    n_train: int
    fit_time_s: float
    message: str = ""
    stderr: dict = field(default_factory=dict)
    held: tuple = ()
    at_bound: tuple = ()

    def to_dict(self) -> dict:
        """JSON-ready: ``parameters`` (value, stderr, unit; ``held`` ones and those that
        ended on a bound of theirs, ``at_bound``, have no stderr: the linearisation that
        gives one does not hold at an active bound), the errors and criteria."""
        return {
            "model": self.model,
            "parameters": {k: {"value": v, "stderr": self.stderr.get(k), "unit": self.units[k],
                               "held": k in self.held, "at_bound": k in self.at_bound}
                           for k, v in self.values.items()},
            "nrmse_train": self.nrmse_train,
            "nrmse_validation": self.nrmse_validation,
            "aic": self.aic,
            "bic": self.bic,
            "n_train": self.n_train,
            "fit_time_s": self.fit_time_s,
            "message": self.message,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "ModelFit":
        spec = _spec(d.get("model"))
        try:
            values = {k: float(d["parameters"][k]["value"]) for k in spec.params}
        except (KeyError, TypeError, ValueError):
            raise InerterValueError(f"fit of {spec.name!r}: parameters missing or not numbers "
                                    f"(needs {', '.join(spec.params)}).") from None
        return cls(spec.name, values, dict(zip(spec.params, spec.units)),
                   d.get("nrmse_train", math.nan), d.get("nrmse_validation"),
                   d.get("aic", math.nan), d.get("bic", math.nan), int(d.get("n_train", 0)),
                   float(d.get("fit_time_s", 0.0)), d.get("message", ""),
                   {k: d["parameters"][k].get("stderr") for k in spec.params},
                   tuple(k for k in spec.params if d["parameters"][k].get("held")),
                   tuple(k for k in spec.params if d["parameters"][k].get("at_bound")))

    def force(self, time, displacement, velocity, voltage=None, substeps: int | None = None):
        """This model's force [N] along a motion (see :func:`model_force`)."""
        return model_force(self.model, self.values, time, displacement, velocity, voltage,
                           substeps=substeps)


#: Parameters held at their start by default: Bouc-Wen's ``A`` is redundant with the
#: scale of ``z`` (``α``, ``β``, ``γ`` absorb it), so fitting it too leaves the fit
#: without a unique answer.
DEFAULT_FIXED = {"bingham": (), "bouc-wen": ("A",), "spencer": ("A",), "dahl": (), "lugre": ()}


@contextmanager
def _jacobian_workers():
    """``least_squares``' keywords that evaluate the finite-difference Jacobian's columns
    on a thread per core, one pool for the whole fit (scipy >= 1.16; the compiled models
    release the interpreter's lock): the same evaluations, so the same fit, in a
    fraction of the time (a LuGre fit on 3 s of the real record: 0.67 of it, 2 cores)."""
    import inspect

    from scipy.optimize import least_squares

    from ._threads import _cores

    if "workers" not in inspect.signature(least_squares).parameters or _cores() < 2:
        yield {}  # (an older scipy, or one core: one column after another)
        return
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=_cores(), thread_name_prefix="inerter-fit") as ex:
        yield {"workers": ex.map}


@contextmanager
def _one_blas_thread():
    """BLAS (numpy's and scipy's OpenBLAS) on one thread for a fit's duration.  The
    fit's linear algebra is small (a few columns), and an idle BLAS thread spins on a
    core for a while after each call: on 2 cores it took the second core from the
    Jacobian's and the global stage's threads (a Spencer fit's differential evolution on
    8 s of the real record: 10.6 s against 6.8 s with BLAS on one thread, the same
    points).  It also makes a fit's numbers independent of how many threads BLAS would
    take."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api="blas"):
        yield


def fit_model(model: str, record, *, train: slice | None = None,
              validate: slice | None = None, start: dict | None = None, substeps: int | None = None,
              starts: int = 3, seed: int = 0, fixed: tuple | None = None,
              global_stage: bool = False, global_iterations: int = 30,
              max_substeps: int | None = None) -> ModelFit:
    """Fit ``model`` to a record's force (``record``: an :class:`~inerter.io.Record` with
    a velocity, and a voltage for the voltage-dependent models) by
    :func:`scipy.optimize.least_squares` within the model's bounds, from ``start`` (by
    default Spencer et al.'s values) and ``starts - 1`` random perturbations of it (each
    to a loose tolerance, the best then on to convergence), the parameters in ``fixed``
    (default :data:`DEFAULT_FIXED`) held;
    judged on ``validate`` (samples the fit did not see: the model runs on
    through the record, so its states at the validation samples are those the record
    gives them).

    With ``global_stage`` a differential evolution (:func:`scipy.optimize.
    differential_evolution`, ``global_iterations`` generations) first searches a box
    around the start, a decade either way for each positive parameter (``x0``, ``f0``
    and ``beta`` within their bounds or ±10 x the start's scale), on the training
    data; its best point is then one more start of the least squares.

    The parameters a model's force is linear in, given its states (the damping and
    yield coefficients, the spring ``k0 (x − x0)``: :data:`_LINEAR`), are not searched:
    at each value of the others one integration gives the states and a bounded linear
    least-squares problem gives them exactly (variable projection, Golub & Pereyra
    1973).  The search, its random starts and its global stage then run over the
    nonlinear parameters only (Bouc–Wen: three of nine, Dahl two of eight, Spencer ten
    of twelve), and one ``least_squares`` over all the free parameters from that
    optimum (to the same tolerance, :data:`_POLISH_TOL`) gives the Jacobian for the
    standard errors.  On the first 8 s of the real record (60 % train) this reaches the
    same optima as the search over every parameter, to four digits of NRMSE, 1.4–9
    times sooner (Dahl 6.1 → 0.7 s, Bouc–Wen 25 → 7.4 s, LuGre 63 → 17 s, Spencer 21 →
    15 s; Bouc–Wen then 0.8 s with its ``z`` in closed form, :func:`_along_path`).

    Each evaluation is held to ``max_substeps`` Runge–Kutta steps per sample (default
    eight times what the start needs, at least 256; with ``substeps`` given, that many):
    parameters whose rates would need more — a hysteretic variable that settles well
    within one sample, which the record cannot resolve — get a residual that grows with
    the steps they would need, so the search turns back instead of spending minutes on
    ever stiffer equations (on the shipped ``mr_damper_spencer.csv`` a LuGre fit took
    464 s without the bound, 36 s with it, to the same NRMSE; on the real record no fit
    reaches the bound)."""
    spec = _spec(model)
    if record.velocity is None:
        raise InerterValueError(f"{record.name}: model {model!r} needs a velocity column.")
    volt = record.voltage
    if volt is None:
        volt = np.zeros_like(record.time)
    n = record.time.size
    train = train if train is not None else slice(0, n)
    tr = np.arange(n)[train]
    if tr.size <= 3 * len(spec.params):
        raise InerterValueError(f"{record.name}: {tr.size} training samples are too few for "
                                f"{len(spec.params)} parameters of {model!r}.")
    # (as the compiled loops take them, once: every evaluation runs on slices of these)
    t, x, v, F, volt = (np.ascontiguousarray(a, dtype=float) for a in
                        (record.time, record.x1, record.velocity, record.force, volt))
    p0 = _param_vector(spec, dict(start or {}))
    lo = np.array(spec.lower, dtype=float)
    hi = np.array(spec.upper, dtype=float)
    p0 = np.clip(p0, lo, hi)
    held = set(DEFAULT_FIXED[spec.name] if fixed is None else fixed)
    if held - set(spec.params):
        raise InerterValueError(f"model {model!r} has no parameter(s) "
                                f"{', '.join(sorted(held - set(spec.params)))} to hold.")
    free = np.array([n not in held for n in spec.params])
    scale = np.where(np.abs(p0) > 0, np.abs(p0), 1.0)[free]
    sl = slice(int(tr[0]), int(tr[-1]) + 1)

    def full(q):
        p = p0.copy()
        p[free] = q * scale
        return p

    extent = _drive_extent(t[sl], v[sl], volt[sl])
    cap = max(256, 8 * _substeps(spec, p0, *extent)) if max_substeps is None else max_substeps
    if not isinstance(cap, (int, np.integer)) or cap < 1:
        raise InerterValueError(f"`max_substeps` must be an integer >= 1, got {max_substeps!r}.")
    if substeps is not None and (not isinstance(substeps, (int, np.integer)) or substeps < 1):
        raise InerterValueError(f"`substeps` must be an integer >= 1, got {substeps!r}.")

    m = sl.stop - sl.start
    fs = np.std(F[sl])

    def integrate(p, states=None):
        """The force along the training part with ``p`` (its states into ``states``),
        or None and the penalty residual where it cannot be had."""
        n_sub = substeps
        if n_sub is None:
            n_sub = _substeps(spec, p, *extent)
            if n_sub > cap:  # (too stiff for the record: a penalty that grows with it)
                return None, np.full(m, 10.0 * math.log(n_sub / cap) + 10.0)
        try:
            return _evaluate(spec, p, t[sl], x[sl], v[sl], volt[sl], int(n_sub), states), None
        except InerterValueError:
            return None, np.full(m, 1e6)

    def resid(q):
        f, penalty = integrate(full(q))
        return penalty if f is None else (f - F[sl]) / fs

    rng = np.random.default_rng(seed)
    clock = _time.perf_counter()
    qlo, qhi = lo[free] / scale, hi[free] / scale
    sep = _Separable(spec, free, lo, hi)
    with _one_blas_thread(), _jacobian_workers() as workers:
        if not sep.nonlinear.size < free.sum():  # (nothing enters the force linearly)
            best = _multistart(resid, p0[free] / scale, p0[free] == 0, qlo, qhi, starts,
                               global_stage, global_iterations, seed, rng, workers,
                               200 * len(spec.params))
        else:  # the linear parameters solved for at each point of the others
            nl = sep.nonlinear
            snl = np.where(np.abs(p0[nl]) > 0, np.abs(p0[nl]), 1.0)

            def reduced(qn):
                """The scaled residual with the linear parameters at their best for the
                nonlinear ones ``qn`` (the same penalties as ``resid``), and the full
                parameter vector (None where penalised)."""
                p = p0.copy()
                p[nl] = qn * snl
                st = np.empty((m, 3))  # (its own: the Jacobian's columns run on threads)
                f, penalty = integrate(p, st)
                if f is None:
                    return penalty, None
                if not np.all(np.isfinite(st)):  # (a state the held values hid)
                    return np.full(m, 1e6), None
                r, p = sep.solve(p, x[sl], v[sl], st, F[sl], p0)
                return r / fs, p

            if nl.size:
                red = _multistart(lambda qn: reduced(qn)[0], p0[nl] / snl,
                                  p0[nl] == 0, lo[nl] / snl, hi[nl] / snl, starts,
                                  global_stage, global_iterations, seed, rng, workers,
                                  200 * len(spec.params), tol=_REDUCED_TOL)
                qn = red.x
            else:
                qn = np.zeros(0)
            p_sep = reduced(qn)[1]
            q0 = p0[free] / scale if p_sep is None else p_sep[free] / scale
            # the whole problem from there: the optimum, and its Jacobian for the errors
            best = _solve(resid, np.clip(q0, qlo, qhi), qlo, qhi, _POLISH_TOL,
                          200 * len(spec.params), workers)
    wall = _time.perf_counter() - clock
    p = full(best.x)
    # standard errors from the Jacobian at the optimum: cov = s^2 (J'J)^-1 (in the
    # residual's units, scaled back to the parameters')
    dof = max(1, (sl.stop - sl.start) - int(free.sum()))
    s2 = 2.0 * best.cost / dof
    stderr = dict.fromkeys(spec.params)
    cov = np.linalg.pinv(best.jac.T @ best.jac) * s2
    at_bound = tuple(str(n_) for n_, a in zip(np.array(spec.params)[free], best.active_mask) if a)
    for n_, se in zip(np.array(spec.params)[free], np.sqrt(np.abs(np.diag(cov))) * scale):
        stderr[str(n_)] = None if str(n_) in at_bound else float(se)
    values = dict(zip(spec.params, map(float, p)))
    f_tr = model_force(model, p, t[sl], x[sl], v[sl], volt[sl], substeps=substeps)
    m = sl.stop - sl.start
    rss = float(np.sum((f_tr - F[sl]) ** 2))
    kpar = int(free.sum())
    aic = m * math.log(rss / m) + 2 * kpar
    bic = m * math.log(rss / m) + kpar * math.log(m)
    e_tr = nrmse(F[sl], f_tr)
    if e_tr >= 1.0:
        raise InerterValueError(f"{record.name}: model {model!r} explains nothing of the force "
                                f"(NRMSE {e_tr:.2f} on the training data).")
    e_va = None
    if validate is not None:  # one continuous run through both (the states carry over)
        va = np.arange(n)[validate]
        whole = slice(min(sl.start, int(va[0])), max(sl.stop, int(va[-1]) + 1))
        f_all = model_force(model, p, t[whole], x[whole], v[whole], volt[whole],
                            substeps=substeps)
        e_va = nrmse(F[va], f_all[va - whole.start])
    return ModelFit(model, values, dict(zip(spec.params, spec.units)), e_tr, e_va, aic, bic, m,
                    wall, best.message, stderr=stderr, held=tuple(sorted(held)),
                    at_bound=at_bound)


#: ``least_squares``' ftol and xtol in the search over the nonlinear parameters: the
#: polish over all of them that follows ends it to scipy's default, 1e-8 (on the real
#: record: the same optima to five digits, a fifth to a third fewer integrations)
_REDUCED_TOL = 1e-6

#: the ftol and xtol of the polish over every free parameter from the separable optimum
#: (which is already the optimum: the polish's work is the Jacobian for the standard
#: errors, and a step or two)
_POLISH_TOL = 1e-6

#: the ftol and xtol of each start of a multistart but the best, which then goes on to
#: the search's own tolerance (on the first 8 s of the real record, Spencer's three
#: starts end within 0.03 % of one another's cost at this tolerance, LuGre's third in a
#: basin 8 % higher: the ranking holds, at about a tenth fewer integrations)
_ROUGH_TOL = 1e-3

#: the parameters each model's force is linear in, its states given (they do not enter
#: the state equations), and the spring ``k (x − x0)`` it is bilinear in: a fit solves
#: for them at every point of the others (:class:`_Separable`)
_LINEAR = {"bingham": (("fca", "fcb", "c0a", "c0b", "f0"), None),
           "bouc-wen": (("c0a", "c0b", "alpha_a", "alpha_b"), ("k0", "x0")),
           "spencer": ((), ("k1", "x0")),
           "dahl": (("c0a", "c0b", "fda", "fdb"), ("k0", "x0")),
           "lugre": (("c0a", "c0b", "sigma1"), ("k0", "x0"))}


class _Separable:
    """A model's free parameters split into those its force is linear in (given the
    states, which they do not drive) and the rest (variable projection, Golub & Pereyra
    1973): at each value of the rest, one integration gives the states, and the linear
    ones follow from a bounded linear least-squares problem, exactly.  A fit then
    searches the few nonlinear parameters only.

    The spring ``k (x − x0)`` with ``k ≥ 0`` and ``x0`` in ``[lo, hi]`` is written
    ``a (x − hi) + b (x − lo)`` with ``a, b ≥ 0`` (``k = a + b``, ``x0 = (a hi + b lo)/k``):
    linear, and within the same bounds.  A parameter held (not free) is a constant; a
    spring whose ``k`` or ``x0`` is held is linear in the other."""

    def __init__(self, spec: _Model, free, lo, hi):
        names = list(spec.params)
        simple, pair = _LINEAR[spec.name]
        self.spec = spec
        self.lin = [names.index(n) for n in simple if free[names.index(n)]]
        self.pair = None
        if pair is not None:
            ik, ix = names.index(pair[0]), names.index(pair[1])
            if free[ik] and free[ix]:
                if lo[ik] == 0.0 and hi[ik] == np.inf and np.isfinite(lo[ix]) and \
                        np.isfinite(hi[ix]):
                    self.pair = (ik, ix, float(lo[ix]), float(hi[ix]))
            elif free[ik] or free[ix]:
                self.lin.append(ik if free[ik] else ix)
        linear = set(self.lin) | (set(self.pair[:2]) if self.pair else set())
        self.nonlinear = np.array([i for i in range(len(names)) if free[i] and i not in linear],
                                  dtype=int)
        self.lb = np.array([lo[i] for i in self.lin] + ([0.0, 0.0] if self.pair else []))
        self.ub = np.array([hi[i] for i in self.lin] + ([np.inf, np.inf] if self.pair else []))

    def _force(self, p, x, v, st):
        out = np.empty_like(v)
        if self.spec.name == "bingham":
            _bingham_along(p, x, v, st, out)
        else:
            _force_along(_KIND[self.spec.name], p, x, v, st, out)
        return out

    def solve(self, p, x, v, st, F, p0):
        """The residual ``force − F`` with the linear parameters at their best for the
        states ``st`` (an integration with ``p``), and the parameter vector with them."""
        from scipy.optimize import lsq_linear

        base = p.copy()
        base[self.lin] = 0.0
        if self.pair:
            base[self.pair[0]] = 0.0
        f0 = self._force(base, x, v, st)
        cols = []
        for i in self.lin:
            q = base.copy()
            q[i] = 1.0
            cols.append(self._force(q, x, v, st) - f0)
        if self.pair:
            ik, ix, xlo, xhi = self.pair
            for x0 in (xhi, xlo):
                q = base.copy()
                q[ik], q[ix] = 1.0, x0
                cols.append(self._force(q, x, v, st) - f0)
        A = np.column_stack(cols)
        norm = np.sqrt(np.sum(A * A, axis=0))
        live = norm > 0.0  # (a column of zeros: that parameter does nothing here)
        theta = np.zeros(A.shape[1])
        if live.any():
            An = A[:, live] / norm[live]
            sol = lsq_linear(An, F - f0, bounds=(self.lb[live] * norm[live],
                                                 self.ub[live] * norm[live]), method="bvls")
            theta[live] = sol.x / norm[live]
        out = p.copy()
        for j, i in enumerate(self.lin):
            out[i] = theta[j] if live[j] else p0[i]
        if self.pair:
            ik, ix, xlo, xhi = self.pair
            a, b = theta[-2], theta[-1]
            out[ik] = a + b
            out[ix] = (a * xhi + b * xlo) / (a + b) if a + b > 0.0 else p0[ix]
        return f0 + A @ theta - F, out


def _solve(resid, q0, qlo, qhi, tol, max_nfev, workers):
    """Every least-squares search of a fit: :func:`scipy.optimize.least_squares` of
    ``resid`` from ``q0`` within ``[qlo, qhi]`` (scaled coordinates), finite differences
    of step 1e-4, ftol and xtol ``tol``, the Jacobian's columns through ``workers``
    (:func:`_jacobian_workers`)."""
    from scipy.optimize import least_squares

    return least_squares(resid, q0, bounds=(qlo, qhi), x_scale=1.0, diff_step=1e-4,
                         max_nfev=max_nfev, ftol=tol, xtol=tol, **workers)


def _multistart(resid, q_start, zero, qlo, qhi, starts, global_stage, global_iterations,
                seed, rng, workers, max_nfev, tol=1e-8):
    """``least_squares`` of ``resid`` from ``q_start`` and ``starts - 1`` random
    perturbations of it (``zero``: the coordinates whose start is 0, perturbed around
    it), plus the best point of a differential evolution with ``global_stage``: the
    best solution.  With more than one start, each runs to :data:`_ROUGH_TOL` only (to
    the floor of its basin, within a tenth of a per cent), and the best of them goes on
    from there to ``tol``."""
    def solve(q0, t):
        return _solve(resid, q0, qlo, qhi, t, max_nfev, workers)

    seeds = [q_start]
    if global_stage:
        seeds.append(_global_stage(resid, q_start, np.ones_like(q_start), qlo, qhi,
                                   global_iterations, seed, workers.get("workers")))
    n = max(1, starts) + (1 if global_stage else 0)
    rough = max(tol, _ROUGH_TOL) if n > 1 else tol
    best = None
    for k in range(n):
        q0 = seeds[1] if global_stage and k == 1 else seeds[0]
        if k and not (global_stage and k == 1):
            q0 = q0 * np.exp(rng.normal(0.0, 0.5, q0.size))
            q0 = np.where(zero, rng.normal(0.0, 1e-3, q0.size), q0)
        sol = solve(np.clip(q0, qlo, qhi), rough)
        if best is None or sol.cost < best.cost:
            best = sol
    if rough > tol:
        sol = solve(best.x, tol)
        best = sol if sol.cost <= best.cost else best
    return best


@dataclass
class ModelComparison:
    """Several models fitted to one record (:func:`compare_models`): ``fits`` by model,
    the training and validation samples, and the best model (least validation NRMSE,
    else least BIC)."""

    record: str
    fits: dict
    train: tuple
    validation: tuple | None
    validation_record: str | None = None

    @property
    def best(self) -> str:
        if all(f.nrmse_validation is not None for f in self.fits.values()):
            return min(self.fits, key=lambda m: self.fits[m].nrmse_validation)
        return min(self.fits, key=lambda m: self.fits[m].bic)

    def to_dict(self) -> dict:
        return {"record": self.record, "train_samples": list(self.train),
                "validation_samples": list(self.validation) if self.validation else None,
                "validation_record": self.validation_record, "best_model": self.best,
                "fits": {m: f.to_dict() for m, f in self.fits.items()}}

    def to_json(self) -> str:
        from .io import dumps_json

        return dumps_json(self.to_dict(), "the model comparison")

    def to_markdown(self) -> str:
        rows = ["| model | parameters fitted | NRMSE train | NRMSE validation | AIC | BIC | "
                "fit time [s] |", "|---|---|---|---|---|---|---|"]
        for m, f in self.fits.items():
            va = "-" if f.nrmse_validation is None else f"{f.nrmse_validation:.3f}"
            rows.append(f"| {m} | {len(f.values) - len(f.held)} | {f.nrmse_train:.3f} | {va} | "
                        f"{f.aic:.0f} | {f.bic:.0f} | {f.fit_time_s:.1f} |")
        bound = [f"{m}: {', '.join(f.at_bound)}" for m, f in self.fits.items() if f.at_bound]
        if bound:
            rows.append("")
            rows.append("Parameters that ended on a bound (no standard error; the data "
                        "pushed them to the edge of the physical range): "
                        + "; ".join(bound) + ".")
        where = (f"the last {self.validation[1] - self.validation[0]} samples"
                 if self.validation and not self.validation_record
                 else (self.validation_record or "none"))
        return (f"# Model identification: {self.record}\n\nTrained on samples "
                f"{self.train[0]}-{self.train[1]}; validated on {where}. Best: "
                f"**{self.best}**.\n\n" + "\n".join(rows) + "\n")


def compare_models(models, record, *, train_fraction: float | None = None, validate=None,
                   starts: int = 3, substeps: int | None = None,
                   global_stage: bool = False, progress=None) -> ModelComparison:
    """Fit each of ``models`` to ``record`` and judge them on data the fits did not see:
    the record's last ``1 - train_fraction`` (default 0.4 of it) or, with ``validate``
    (another record), that whole record.  A degenerate record is refused before fitting,
    and a model that leaves more than half the force unexplained on its own training
    part (NRMSE > :data:`inerter.identify.POOR_FIT`) raises instead of being compared.

    ``progress(done, total, model)``, when given, is called before each fit (``model``:
    the one starting) and once at the end (``done == total``, ``model`` None)."""
    models = [models] if isinstance(models, str) else list(models)
    if not models:
        raise InerterValueError("give at least one model.")
    specs = [_spec(m) for m in models]
    if record.velocity is None:
        raise InerterValueError(f"{record.name}: model {models[0]!r} needs a velocity_m_s "
                                "column (map it with --columns).")
    for m, spec in zip(models, specs):
        if spec.needs_voltage and record.voltage is None:
            raise InerterValueError(f"{record.name}: model {m!r} needs a voltage_V column "
                                    "(map it with --columns).")
    if validate is not None and (validate.velocity is None or validate.voltage is None):
        raise InerterValueError(f"{validate.name}: the validation record needs "
                                "velocity_m_s and voltage_V columns.")
    from .identify import POOR_FIT, check_record

    for rec in (record, validate):
        if rec is not None:
            check_record(rec)
    n = record.time.size
    if validate is None:
        frac = 0.6 if train_fraction is None else float(train_fraction)
        if not 0.1 <= frac < 1.0:
            raise InerterValueError(f"`train_fraction` must be in [0.1, 1), got {frac!r}.")
        k = int(frac * n)
        tr, va = slice(0, k), slice(k, n)
    else:
        frac = 1.0 if train_fraction is None else float(train_fraction)
        if not 0.1 <= frac <= 1.0:
            raise InerterValueError(f"`train_fraction` must be in [0.1, 1], got {frac!r}.")
        tr, va = slice(0, int(frac * n)), None
    fits = {}
    for k, m in enumerate(models):
        if progress is not None:
            progress(k, len(models), m)
        f = fit_model(m, record, train=tr, validate=va, starts=starts, substeps=substeps,
                      global_stage=global_stage)
        if validate is not None:
            f.nrmse_validation = nrmse(validate.force, f.force(
                validate.time, validate.x1, validate.velocity, validate.voltage, substeps))
        if not f.nrmse_train <= POOR_FIT:  # (NaN too: a fit that explains nothing)
            raise InerterValueError(
                f"no fit reported: {m} leaves {f.nrmse_train:.0%} of {record.name}'s force "
                "unexplained on its own training part (more than half): check the columns' "
                "units and scales (--columns NAME=COLUMN*SCALE) and that force_N is the force.")
        fits[m] = f
    if progress is not None:
        progress(len(models), len(models), None)
    return ModelComparison(record.name, fits, (tr.start, tr.stop),
                           None if va is None else (va.start, va.stop),
                           None if validate is None else validate.name)


def load_fits(path) -> dict:
    """The fits of an ``inerter identify --model ...`` file: model -> :class:`ModelFit`,
    plus ``"best"`` -> the best one's name."""
    import json
    from pathlib import Path

    p = Path(path)
    try:
        d = json.loads(p.read_text())
        fits = {m: ModelFit.from_dict(f) for m, f in d["fits"].items()}
        best = d.get("best_model", next(iter(fits)))
    except FileNotFoundError:
        raise InerterValueError(f"{p}: no such file.") from None
    except (OSError, ValueError, KeyError, TypeError, AttributeError, StopIteration) as exc:
        raise InerterValueError(f"{p}: not a model fit file of `inerter identify --model` "
                                f"({exc}).") from None
    return {"fits": fits, "best": best}
