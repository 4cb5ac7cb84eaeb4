"""Independent SciPy reference solver for the semi-active inerter test rig.

This module integrates the nonsmooth nonlinear rig model (equation 7 of
Zhong et al., 2019) with nothing but :func:`scipy.integrate.solve_ivp` and
its event machinery.  It deliberately imports nothing from the ``inerter``
package so that it can serve as

* an **oracle** in tests (exact mode switching, tight tolerances), and
* the **baseline** a SciPy user would pick in benchmarks, both the careful
  event-driven variant (:func:`solve_rig_scipy`) and the naive regularised
  variant (:func:`solve_rig_smoothed`).

Model
-----
The driven end has the prescribed motion ``x1(t) = A sin(w t)``, ``w = 2 pi f``.
A massless internal node ``x2`` is tied to ``x1`` by an inerter ``b`` in
parallel with a Coulomb element of bound ``Fc``, and to ground by a spring
``k_s`` in parallel with a damper ``c_s``.  The node balance is::

    b (a1 - a2) + phi = k_s x2 + c_s v2

* slip, ``s = sign(v1 - v2) = +-1``:  ``phi = s Fc``, hence
  ``b a2 = b a1 + s Fc - k_s x2 - c_s v2``;
* stick: ``v2 = v1``, ``a2 = a1`` (the inerter carries no force) and the
  friction force required to hold the stick is ``phi_req = k_s x2 + c_s v1``;
  sticking persists while ``|phi_req| < Fc``.

The measured (output) force is ``F = k_s x2 + c_s v2``.

Implementation notes
--------------------
* Slip segments integrate the smooth ODE of the current sign with
  ``solve_ivp(method=method, events=...)``; the terminal event is
  ``v1 - v2 = 0`` with the crossing direction fixed by the sign, so the
  event that started a segment can never re-fire at its first point.
* In stick the state is ``x2 = x1 - offset``, ``v2 = v1`` with a constant
  offset.  The stick "ODE" is ``d(offset)/dt = 0`` (integrated exactly by any
  method) with the two terminal events ``phi_req = +Fc`` (rising) and
  ``phi_req = -Fc`` (falling).  ``phi_req(t)`` is a sinusoid plus a
  constant, so the stick segment is integrated piecewise between the known
  extrema of ``phi_req``; on each piece ``phi_req`` is monotone, so no bound
  crossing can hide inside a step.  Event times are then exact to the root
  finder's tolerance (about 4 ulp).
* Decisions use ``np.sign`` only on decided quantities (``phi_req`` at an
  event, the index of the event that fired); no right-hand side contains a
  sign function.  Exact ties ``|phi_req| == Fc`` are broken with the rate
  ``d phi_req / dt`` of the stick motion.
* Zero-length segments (an event at the first point of a segment) are
  counted.  If several occur in a row, the decided mode is integrated
  without events over a tiny interval (``nudge``) that starts at a few ulp
  and doubles on every repeat; nudges are counted too.  With the default
  rig neither ever happens.
* Known limitation (shared with every ``solve_ivp`` event user): a slip
  segment whose relative velocity grazes zero and returns within one step
  is not detected.  The step sizes at ``rtol <= 1e-8`` are far below the
  15 Hz ringing period of the default rig.
"""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

__all__ = [
    "solve_rig_scipy",
    "solve_rig_smoothed",
    "linear_rig_closed_form",
    "events_per_cycle",
]

_IMPLICIT = ("Radau", "BDF", "LSODA")
_EPS = float(np.finfo(float).eps)


def _default_t_eval(t_end: float, frequency: float) -> np.ndarray:
    """Uniform output grid with 1000 points per forcing period."""
    n = max(2, int(math.ceil(t_end * frequency * 1000.0)) + 1)
    return np.linspace(0.0, t_end, n)


def _check_t_eval(t_eval, t_end: float, frequency: float) -> np.ndarray:
    if t_eval is None:
        return _default_t_eval(t_end, frequency)
    t_eval = np.asarray(t_eval, dtype=float).ravel()
    if t_eval.size and (np.any(np.diff(t_eval) < 0.0) or t_eval[0] < 0.0
                        or t_eval[-1] > t_end * (1.0 + 4.0 * _EPS)):
        raise ValueError("t_eval must be sorted and lie inside [0, t_end]")
    return t_eval


# ---------------------------------------------------------------------------
# Event-driven (exact mode switching) reference
# ---------------------------------------------------------------------------
def solve_rig_scipy(
    *,
    amplitude: float = 0.02,
    frequency: float = 1.0,
    bound: float = 1310.0,
    inertance: float = 600.0,
    stiffness: float = 5.5e6,
    damping: float = 7000.0,
    t_end: float = 10.0,
    t_eval=None,
    method: str = "DOP853",
    rtol: float = 1e-10,
    atol: float | np.ndarray = 1e-12,
    max_step: float = np.inf,
    x2_0: float = 0.0,
    v2_0: float = 0.0,
    max_segments: int = 200_000,
) -> dict[str, Any]:
    """Integrate the nonsmooth rig model with exact stick-slip switching.

    A mode-switching loop calls :func:`scipy.integrate.solve_ivp` once per
    slip segment (and once per monotone piece of a stick segment) with
    terminal events, decides the next mode at every event from the
    set-valued friction law, and stitches the dense outputs together.

    Parameters
    ----------
    amplitude : float, optional
        Displacement amplitude ``A`` of the driven end in m.
    frequency : float, optional
        Excitation frequency ``f`` in Hz.
    bound : float, optional
        Coulomb bound ``Fc = f + F_MR`` in N (``>= 0``).
    inertance : float, optional
        Inertance ``b`` in kg (``> 0``).
    stiffness : float, optional
        Ground spring ``k_s`` in N/m.
    damping : float, optional
        Ground damper ``c_s`` in N s/m.
    t_end : float, optional
        Final time in s; integration starts at ``t = 0``.
    t_eval : array_like, optional
        Sorted output times inside ``[0, t_end]``.  Default: 1000 uniform
        points per forcing period.
    method : str, optional
        Any :func:`~scipy.integrate.solve_ivp` method.  The (constant)
        Jacobian is passed to ``Radau``, ``BDF`` and ``LSODA``.
    rtol, atol : float or array_like, optional
        Tolerances passed to every ``solve_ivp`` call (state ``(x2, v2)``).
    max_step : float, optional
        Maximum step passed to every ``solve_ivp`` call.
    x2_0, v2_0 : float, optional
        Initial node displacement and velocity at ``t = 0``.
    max_segments : int, optional
        Safety limit on the number of segments (raises on a stall).

    Returns
    -------
    dict
        ``t`` : ndarray
            The output times.
        ``force`` : ndarray
            Measured force ``F = k_s x2 + c_s v2`` at ``t``.
        ``x2``, ``v2`` : ndarray
            Node displacement and velocity at ``t``.
        ``mode`` : ndarray of int
            ``+1`` slip with ``v1 - v2 > 0``, ``-1`` slip with
            ``v1 - v2 < 0``, ``0`` stick (a point exactly at a switch gets
            the mode that starts there).
        ``n_events`` : int
            Number of mode switches.
        ``nfev`` : int
            Total right-hand-side evaluations over all ``solve_ivp`` calls.
        ``wall_s`` : float
            Wall-clock time of the whole call.

        Extra diagnostic keys: ``t_events`` (switch times), ``modes_after``
        (mode entered at each switch), ``njev``, ``n_solve_ivp`` (number of
        ``solve_ivp`` calls), ``n_segments``, ``n_zero_length`` and
        ``n_nudges`` (see module notes), ``segments`` (list of
        ``(t_start, t_stop, mode)``).

    Raises
    ------
    RuntimeError
        If a ``solve_ivp`` call fails or ``max_segments`` is exceeded.
    """
    t_start_wall = time.perf_counter()
    if inertance <= 0.0:
        raise ValueError("inertance must be positive")
    if bound < 0.0:
        raise ValueError("bound must be non-negative")

    A = float(amplitude)
    w = 2.0 * math.pi * float(frequency)
    Fc = float(bound)
    b = float(inertance)
    k = float(stiffness)
    c = float(damping)
    t_end = float(t_end)
    t_eval = _check_t_eval(t_eval, t_end, frequency)

    sin, cos = math.sin, math.cos

    def x1(t):
        return A * sin(w * t)

    def v1(t):
        return A * w * cos(w * t)

    def a1(t):
        return -A * w * w * sin(w * t)

    use_jac = method in _IMPLICIT
    _J_slip = np.array([[0.0, 1.0], [-k / b, -c / b]])
    _J_stick = np.zeros((1, 1))

    # callables, not arrays: SciPy's LSODA wrapper evaluates ``jac or ...``
    def jac_slip(t, y):
        return _J_slip

    def jac_stick(t, y):
        return _J_stick

    common = dict(method=method, rtol=rtol, atol=atol, max_step=max_step)

    # ---- slip: smooth ODE for one decided sign s -------------------------
    def slip_rhs_factory(s: float):
        sFc_b = s * Fc / b
        k_b, c_b = k / b, c / b

        def rhs(t, y):
            x2, v2 = y
            return [v2, -A * w * w * sin(w * t) + sFc_b - k_b * x2 - c_b * v2]

        return rhs

    def slip_event_factory(s: float):
        def rel_vel(t, y):
            return A * w * cos(w * t) - y[1]

        rel_vel.terminal = True
        # s=+1: v1-v2 decreases through 0; s=-1: it increases through 0.
        rel_vel.direction = -1.0 if s > 0 else 1.0
        return rel_vel

    # ---- stick: d(offset)/dt = 0, events phi_req = +-Fc -------------------
    def stick_rhs(t, y):
        return [0.0]

    def ev_upper(t, y):
        return k * (x1(t) - y[0]) + c * v1(t) - Fc

    ev_upper.terminal = True
    ev_upper.direction = 1.0

    def ev_lower(t, y):
        return k * (x1(t) - y[0]) + c * v1(t) + Fc

    ev_lower.terminal = True
    ev_lower.direction = -1.0

    # phi_req(t) = R sin(w t + theta) - k offset: extrema at w t + theta = pi/2 + n pi
    theta = math.atan2(c * w, k)

    def next_extremum(t):
        if w == 0.0 or A == 0.0:
            return math.inf
        n = math.floor((w * t + theta - 0.5 * math.pi) / math.pi) + 1
        te = (0.5 * math.pi + n * math.pi - theta) / w
        if te <= t * (1.0 + 16.0 * _EPS) + 16.0 * _EPS:
            te = (0.5 * math.pi + (n + 1) * math.pi - theta) / w
        return te

    def decide(t, x2, s_prev):
        """Mode entered at time t with v2 = v1(t) (slip-end or start)."""
        phi = k * x2 + c * v1(t)
        tie = 1e-13 * max(Fc, abs(phi), 1.0)
        if abs(phi) < Fc - tie:
            return 0
        if abs(abs(phi) - Fc) <= tie and Fc > 0.0:
            # exact tie: stick if the stick motion drives phi inwards
            dphi = k * v1(t) + c * a1(t)
            if dphi * np.sign(phi) < 0.0:
                return 0
        s = float(np.sign(phi))
        if s == 0.0:  # only possible for Fc == 0 and phi == 0
            s = float(np.sign(k * v1(t) + c * a1(t))) or -float(s_prev or 1.0)
        return int(s)

    # ---- bookkeeping ------------------------------------------------------
    segments: list[tuple[float, float, int, Any]] = []  # (t0, t1, mode, data)
    t_events: list[float] = []
    modes_after: list[int] = []
    nfev = njev = n_calls = 0
    n_zero = n_nudges = consecutive_zero = 0
    zero_tol_rel = 64.0 * _EPS

    t = 0.0
    x2, v2 = float(x2_0), float(v2_0)
    rel = v1(0.0) - v2
    if rel > 0.0:
        mode = 1
    elif rel < 0.0:
        mode = -1
    else:
        mode = decide(0.0, x2, 0)
    offset = x1(0.0) - x2

    def run(fun, span, y0, events, jac, **kw):
        nonlocal nfev, njev, n_calls
        opts = dict(common)
        opts.update(kw)
        if use_jac:
            opts["jac"] = jac
        sol = solve_ivp(fun, span, y0, events=events, dense_output=True, **opts)
        n_calls += 1
        nfev += int(sol.nfev)
        njev += int(sol.njev)
        if sol.status < 0:
            raise RuntimeError(f"solve_ivp failed at t={span[0]!r}: {sol.message}")
        return sol

    nudge = 0.0
    while t < t_end:
        if len(segments) >= max_segments:
            raise RuntimeError(
                f"stalled: more than {max_segments} segments before t={t!r}"
            )
        zero_tol = zero_tol_rel * max(1.0, abs(t))
        events_on = nudge == 0.0
        t_stop_target = min(t_end, t + nudge) if nudge else t_end
        seg_t0 = t

        if mode != 0:
            s = float(mode)
            sol = run(
                slip_rhs_factory(s), (t, t_stop_target), [x2, v2],
                [slip_event_factory(s)] if events_on else None, jac_slip,
            )
            if sol.status == 1:
                t_new = float(sol.t_events[0][0])
                x2 = float(sol.y_events[0][0][0])
                # v2 = v1 at the event by construction (cleans a ~1-ulp residue)
                v2 = v1(t_new)
                hit = True
            else:
                t_new = float(sol.t[-1])
                x2, v2 = (float(u) for u in sol.y[:, -1])
                hit = False
            segments.append((seg_t0, t_new, mode, sol.sol))
            t = t_new
            if hit:
                new_mode = decide(t, x2, mode)
        else:
            offset = x1(t) - x2
            hit = False
            fired = -1
            ta = t
            while ta < t_stop_target:
                tb = min(next_extremum(ta), t_stop_target)
                sol = run(
                    stick_rhs, (ta, tb), [offset],
                    [ev_upper, ev_lower] if events_on else None, jac_stick,
                    first_step=min(tb - ta, max_step),
                )
                if sol.status == 1:
                    # earliest of the two bound events (both at once is impossible)
                    ta, fired = min(
                        (float(sol.t_events[idx][0]), idx)
                        for idx in (0, 1) if sol.t_events[idx].size
                    )
                    hit = True
                    break
                ta = tb
            t_new = ta
            segments.append((seg_t0, t_new, 0, offset))
            t = t_new
            x2, v2 = x1(t) - offset, v1(t)
            if hit:
                new_mode = 1 if fired == 0 else -1

        if nudge:
            # the nudged segment carried the already decided mode; re-enable events
            nudge = 0.0
            continue

        if not hit:
            break

        if t_new - seg_t0 <= zero_tol:
            n_zero += 1
            consecutive_zero += 1
        else:
            consecutive_zero = 0

        if new_mode != mode:
            t_events.append(t)
            modes_after.append(new_mode)
        mode = new_mode
        if consecutive_zero >= 3:
            # chattering at one instant: advance the decided mode without events
            n_nudges += 1
            nudge = 8.0 * zero_tol * 2.0 ** min(consecutive_zero - 3, 60)

    # ---- evaluate the stitched solution on t_eval -------------------------
    n_out = t_eval.size
    x2_out = np.empty(n_out)
    v2_out = np.empty(n_out)
    mode_out = np.empty(n_out, dtype=int)
    if n_out:
        starts = np.array([sg[0] for sg in segments])
        seg_idx = np.searchsorted(starts, t_eval, side="right") - 1
        seg_idx = np.clip(seg_idx, 0, len(segments) - 1)
        # zero-length segments are never selected: a later segment shares the start
        for j in np.unique(seg_idx):
            sel = seg_idx == j
            tt = t_eval[sel]
            t0, t1, m, data = segments[j]
            mode_out[sel] = m
            if m == 0:
                x2_out[sel] = A * np.sin(w * tt) - data
                v2_out[sel] = A * w * np.cos(w * tt)
            else:
                y = data(tt)
                x2_out[sel] = y[0]
                v2_out[sel] = y[1]

    force = k * x2_out + c * v2_out
    return {
        "t": t_eval,
        "force": force,
        "x2": x2_out,
        "v2": v2_out,
        "mode": mode_out,
        "n_events": len(t_events),
        "nfev": nfev,
        "wall_s": time.perf_counter() - t_start_wall,
        # diagnostics
        "t_events": np.array(t_events),
        "modes_after": np.array(modes_after, dtype=int),
        "njev": njev,
        "n_solve_ivp": n_calls,
        "n_segments": len(segments),
        "n_zero_length": n_zero,
        "n_nudges": n_nudges,
        "segments": [(sg[0], sg[1], sg[2]) for sg in segments],
    }


# ---------------------------------------------------------------------------
# Naive regularised baseline
# ---------------------------------------------------------------------------
def solve_rig_smoothed(
    *,
    amplitude: float = 0.02,
    frequency: float = 1.0,
    bound: float = 1310.0,
    inertance: float = 600.0,
    stiffness: float = 5.5e6,
    damping: float = 7000.0,
    t_end: float = 10.0,
    t_eval=None,
    eps: float = 1e-3,
    method: str = "LSODA",
    rtol: float = 1e-10,
    atol: float | np.ndarray = 1e-12,
    max_step: float = np.inf,
    analytic_jac: bool = False,
    mode_threshold: float | None = None,
    x2_0: float = 0.0,
    v2_0: float = 0.0,
) -> dict[str, Any]:
    """Integrate the rig with tanh-regularised friction in one ``solve_ivp`` call.

    The Coulomb law is replaced by ``Fc tanh((v1 - v2) / eps)``, which is
    what a user without an event-driven solver typically does.  The result
    carries a model error of order ``eps`` and the ODE becomes stiff as
    ``eps -> 0`` (time constant ``b eps / Fc``).

    Parameters
    ----------
    amplitude, frequency, bound, inertance, stiffness, damping, t_end, t_eval
        As in :func:`solve_rig_scipy`.
    eps : float, optional
        Regularisation velocity in m/s.
    method : str, optional
        Any :func:`~scipy.integrate.solve_ivp` method (e.g. ``"LSODA"``,
        ``"RK45"``, ``"Radau"``).
    rtol, atol, max_step : optional
        Passed to :func:`~scipy.integrate.solve_ivp`.
    analytic_jac : bool, optional
        Pass the analytic Jacobian to implicit methods.  Default ``False``
        (the naive user lets SciPy difference it).
    mode_threshold : float, optional
        ``mode = sign(v1 - v2)`` where ``|v1 - v2| > mode_threshold``, else
        ``0`` (stick).  Default: ``eps``.
    x2_0, v2_0 : float, optional
        Initial node displacement and velocity.

    Returns
    -------
    dict
        Same keys as :func:`solve_rig_scipy` (``t``, ``force``, ``x2``,
        ``v2``, ``mode``, ``n_events``, ``nfev``, ``wall_s``) plus ``njev``
        and ``t_events``; ``n_events`` counts changes of the thresholded
        mode on the ``t_eval`` grid.
    """
    t_start_wall = time.perf_counter()
    A = float(amplitude)
    w = 2.0 * math.pi * float(frequency)
    Fc = float(bound)
    b = float(inertance)
    k = float(stiffness)
    c = float(damping)
    eps = float(eps)
    t_end = float(t_end)
    t_eval = _check_t_eval(t_eval, t_end, frequency)
    if mode_threshold is None:
        mode_threshold = eps
    sin, cos, tanh = math.sin, math.cos, math.tanh

    def rhs(t, y):
        x2, v2 = y
        rel = A * w * cos(w * t) - v2
        return [v2, -A * w * w * sin(w * t) + (Fc * tanh(rel / eps) - k * x2 - c * v2) / b]

    def jac(t, y):
        rel = A * w * cos(w * t) - y[1]
        sech2 = 1.0 - tanh(rel / eps) ** 2
        return [[0.0, 1.0], [-k / b, (-Fc * sech2 / eps - c) / b]]

    opts = dict(method=method, rtol=rtol, atol=atol, max_step=max_step, t_eval=t_eval)
    if analytic_jac and method in _IMPLICIT:
        opts["jac"] = jac
    sol = solve_ivp(rhs, (0.0, t_end), [float(x2_0), float(v2_0)], **opts)
    if sol.status < 0:
        raise RuntimeError(f"solve_ivp failed: {sol.message}")
    x2_out, v2_out = sol.y
    rel = A * w * np.cos(w * t_eval) - v2_out
    mode = np.where(np.abs(rel) > mode_threshold, np.sign(rel), 0.0).astype(int)
    change = np.flatnonzero(np.diff(mode) != 0) + 1
    return {
        "t": t_eval,
        "force": k * x2_out + c * v2_out,
        "x2": x2_out,
        "v2": v2_out,
        "mode": mode,
        "n_events": int(change.size),
        "nfev": int(sol.nfev),
        "wall_s": time.perf_counter() - t_start_wall,
        "njev": int(sol.njev),
        "t_events": t_eval[change],
    }


# ---------------------------------------------------------------------------
# Closed forms and helpers used by the self-checks
# ---------------------------------------------------------------------------
def linear_rig_closed_form(
    t,
    *,
    amplitude: float = 0.02,
    frequency: float = 1.0,
    inertance: float = 600.0,
    stiffness: float = 5.5e6,
    damping: float = 7000.0,
    const_force: float = 0.0,
    x2_0: float = 0.0,
    v2_0: float = 0.0,
):
    """Exact solution of ``b x'' + c x' + k x = b a1(t) + F0``.

    This is the slip ODE with a constant friction force ``F0`` (``F0 = 0``
    gives the frictionless rig, ``F0 = +-Fc`` one slip segment).  The
    solution is the harmonic particular solution plus ``F0 / k`` plus the
    homogeneous part fitted to ``x(0) = x2_0``, ``x'(0) = v2_0``.

    Parameters
    ----------
    t : array_like
        Times in s.
    amplitude, frequency, inertance, stiffness, damping : float, optional
        Rig parameters as in :func:`solve_rig_scipy`.
    const_force : float, optional
        Constant forcing ``F0`` in N.
    x2_0, v2_0 : float, optional
        Initial conditions at ``t = 0``.

    Returns
    -------
    x2, v2, force : ndarray
        Displacement, velocity and ``F = k x2 + c v2`` at ``t``.
    """
    t = np.asarray(t, dtype=float)
    A, w = float(amplitude), 2.0 * math.pi * float(frequency)
    b, k, c = float(inertance), float(stiffness), float(damping)
    # particular: forcing b a1 = Im(-b A w^2 e^{iwt})
    X = -b * A * w * w / (k - b * w * w + 1j * c * w)
    xp0 = X.imag + const_force / k
    vp0 = w * X.real
    r1, r2 = np.roots([b, c, k]).astype(complex)
    if abs(r1 - r2) <= 1e-12 * abs(r1):
        raise ValueError("repeated characteristic roots are not supported")
    # C1 + C2 = x0 - xp0 ; r1 C1 + r2 C2 = v0 - vp0
    d0, d1 = x2_0 - xp0, v2_0 - vp0
    C1 = (d1 - r2 * d0) / (r1 - r2)
    C2 = d0 - C1
    eiwt = np.exp(1j * w * t)
    e1, e2 = np.exp(r1 * t), np.exp(r2 * t)
    x = (X * eiwt).imag + const_force / k + (C1 * e1 + C2 * e2).real
    v = (1j * w * X * eiwt).imag + (C1 * r1 * e1 + C2 * r2 * e2).real
    return x, v, k * x + c * v


def events_per_cycle(t_events, frequency: float, t_end: float, n_cycles: int = 3):
    """Number of switch times in each of the last ``n_cycles`` forcing periods.

    Parameters
    ----------
    t_events : array_like
        Switch times.
    frequency : float
        Forcing frequency in Hz.
    t_end : float
        Final time; the cycles are ``[t_end - j T, t_end - (j - 1) T)``.
    n_cycles : int, optional
        Number of trailing cycles.

    Returns
    -------
    list of int
        Counts, oldest cycle first.
    """
    T = 1.0 / frequency
    te = np.asarray(t_events, dtype=float)
    out = []
    for j in range(n_cycles, 0, -1):
        lo, hi = t_end - j * T, t_end - (j - 1) * T
        out.append(int(np.count_nonzero((te >= lo) & (te < hi))))
    return out


# ---------------------------------------------------------------------------
# Self-check and timing table
# ---------------------------------------------------------------------------
def _self_check(verbose: bool = True) -> None:
    rig = dict(amplitude=0.02, frequency=1.0, inertance=600.0,
               stiffness=5.5e6, damping=7000.0)
    T = 1.0 / rig["frequency"]

    # (1) Fc = 0: linear rig against the closed form
    t = np.linspace(0.0, 3.0, 3001)
    r = solve_rig_scipy(**rig, bound=0.0, t_end=3.0, t_eval=t, rtol=1e-12, atol=1e-15)
    _, _, F_ex = linear_rig_closed_form(t, **rig)
    err1 = np.max(np.abs(r["force"] - F_ex)) / np.max(np.abs(F_ex))
    assert err1 < 1e-8, err1

    # (2) huge bound: one slip segment, then stick forever
    Fbig = 1e7
    r = solve_rig_scipy(**rig, bound=Fbig, t_end=3.0, t_eval=t)
    te = r["t_events"]
    assert r["n_events"] == 1 and r["modes_after"][0] == 0, (r["n_events"], r["modes_after"])
    # event time from the closed-form slip solution: v1(t) = v2(t)
    from scipy.optimize import brentq

    A, w, k, c = rig["amplitude"], 2 * math.pi * rig["frequency"], rig["stiffness"], rig["damping"]
    def gap(tt):
        _, v, _ = linear_rig_closed_form(tt, **rig, const_force=Fbig)
        return A * w * math.cos(w * tt) - float(v)
    t_star = brentq(gap, 1e-9, 1e-3, xtol=1e-18, rtol=4 * _EPS)
    x_star = float(linear_rig_closed_form(t_star, **rig, const_force=Fbig)[0])
    assert abs(te[0] - t_star) < 1e-8 * t_star, (te[0], t_star)
    after = t > te[0]
    F_rigid = k * (A * np.sin(w * t) - (A * math.sin(w * t_star) - x_star)) + c * A * w * np.cos(w * t)
    err2 = np.max(np.abs(r["force"][after] - F_rigid[after])) / np.max(np.abs(F_rigid))
    assert np.all(r["mode"][after] == 0) and err2 < 1e-8, err2

    # (3) methods agree over the last cycle; (4) constant events per cycle
    t_last = np.linspace(10.0 - T, 10.0, 4001)
    res = {m: solve_rig_scipy(**rig, t_end=10.0, t_eval=t_last, method=m)
           for m in ("DOP853", "LSODA", "Radau")}
    peak = np.max(np.abs(res["DOP853"]["force"]))
    err3 = {m: np.max(np.abs(res[m]["force"] - res["DOP853"]["force"])) / peak
            for m in ("LSODA", "Radau")}
    assert all(e < 1e-6 for e in err3.values()), err3
    counts = {m: events_per_cycle(res[m]["t_events"], 1.0, 10.0) for m in res}
    assert all(len(set(cnt)) == 1 for cnt in counts.values()), counts
    if verbose:
        print("self-check passed:")
        print(f"  (1) Fc=0 vs closed form, rel. force error       {err1:.2e}")
        print(f"  (2) Fc=1e7: switch at t={te[0]:.6e} s (closed form {t_star:.6e}),"
              f" rigid-force error {err2:.2e}")
        print("  (3) last-cycle force deviation from DOP853       "
              + ", ".join(f"{m} {e:.2e}" for m, e in err3.items()))
        print(f"  (4) events in last 3 cycles                      {counts}")


def _timed(fn, **kw):
    """Run ``fn(**kw)``; repeat fast runs and keep the best wall time."""
    r = fn(**kw)
    if r["wall_s"] < 2.0:
        for _ in range(2):
            r2 = fn(**kw)
            if r2["wall_s"] < r["wall_s"]:
                r = r2
    return r


def _timing_table() -> None:
    rig = dict(amplitude=0.02, frequency=1.0, bound=1310.0, inertance=600.0,
               stiffness=5.5e6, damping=7000.0, t_end=10.0)
    t_dense = np.linspace(9.0, 10.0, 20001)
    ref_dense = solve_rig_scipy(**rig, t_eval=t_dense, method="DOP853", rtol=1e-13, atol=1e-16)
    F_dense = ref_dense["force"]
    print(f"\nreference DOP853 rtol=1e-13 atol=1e-16, last cycle [9, 10] s: "
          f"peak |F| = {np.max(np.abs(F_dense)):.6f} N (max {F_dense.max():.6f}, "
          f"min {F_dense.min():.6f}) at t = {t_dense[np.argmax(np.abs(F_dense))]:.5f} s")
    last = ref_dense["t_events"] >= 9.0
    print(f"events per cycle (last 3): {events_per_cycle(ref_dense['t_events'], 1.0, 10.0)}; "
          f"last cycle switches at t = {np.round(ref_dense['t_events'][last], 6).tolist()} "
          f"into modes {ref_dense['modes_after'][last].tolist()}")

    # timings: default 10 s case, default t_eval (1000 points per cycle)
    ref = solve_rig_scipy(**rig, method="DOP853", rtol=1e-13, atol=1e-16)
    sel = ref["t"] >= 9.0
    peak = np.max(np.abs(ref["force"][sel]))
    solve_rig_scipy(**dict(rig, t_end=1.0))  # import / first-call warm-up
    print("\ntimings (best of 3 for runs < 2 s); err = max |F - F_ref| / peak over the last cycle")
    hdr = (f"{'solver':<26}{'rtol':>7}{'wall_s':>9}{'nfev':>9}{'events':>8}"
           f"{'ev/cycle':>12}{'peak|F| [N]':>14}{'err':>10}")
    print(hdr)
    print("-" * len(hdr))

    def row(name, rtol, r):
        err = np.max(np.abs(r["force"][sel] - ref["force"][sel])) / peak
        cyc = str(events_per_cycle(r["t_events"], 1.0, 10.0))
        print(f"{name:<26}{rtol:>7.0e}{r['wall_s']:>9.3f}{r['nfev']:>9d}{r['n_events']:>8d}"
              f"{cyc:>12}{np.max(np.abs(r['force'][sel])):>14.6f}{err:>10.1e}")

    for rtol, atol in ((1e-10, 1e-12), (1e-8, 1e-10)):
        for m in ("DOP853", "RK45", "LSODA", "Radau", "BDF"):
            row("events " + m, rtol, _timed(solve_rig_scipy, **rig, method=m, rtol=rtol, atol=atol))
    for eps, methods in ((1e-3, ("LSODA", "RK45", "Radau")), (1e-4, ("LSODA", "RK45", "Radau")),
                         (1e-5, ("LSODA",))):
        for m in methods:
            for rtol, atol in ((1e-8, 1e-10),) if m != "LSODA" else ((1e-10, 1e-12), (1e-8, 1e-10)):
                r = _timed(solve_rig_smoothed, **rig, eps=eps, method=m, rtol=rtol, atol=atol)
                row(f"tanh eps={eps:.0e} {m}", rtol, r)


if __name__ == "__main__":
    _self_check()
    _timing_table()


# ---------------------------------------------------------------------------------------------
# SDOF isolator with an ideal SAI (paper eq. 10 with friction), event-driven
def solve_sdof_scipy(*, mass=557.0, stiffness=22000.0, damping=1500.0, inertance=600.0,
                     friction=310.0, amplitude=0.05, frequency=1.0, t_end=20.0, t_eval=None,
                     method="DOP853", rtol=1e-10, atol=1e-12):
    """(m+b) x'' + c(x'−xb') + k(x−xb) + f·sgn(x'−xb') = b·xb'' with xb = A sin ωt.

    Slip: one smooth ODE per sign, terminal event on x' = xb'.  Stick: the payload moves
    with the base; event when the friction force needed, ``b·ab − k(x−xb) − (m+b)·ab``,
    reaches ±f.  Returns dict(t, x, n_events, nfev, wall_s).
    """
    import time as _t

    w = 2 * np.pi * frequency
    A = amplitude
    M = mass + inertance
    xb = lambda t: A * np.sin(w * t)  # noqa: E731
    vb = lambda t: A * w * np.cos(w * t)  # noqa: E731
    ab = lambda t: -A * w * w * np.sin(w * t)  # noqa: E731
    if t_eval is None:
        t_eval = np.linspace(0, t_end, int(round(t_end * 1000)) + 1)
    t_eval = np.asarray(t_eval, dtype=float)

    def rhs(t, y, s):
        x, v = y
        return [v, (inertance * ab(t) - damping * (v - vb(t)) - stiffness * (x - xb(t)) - s * friction) / M]

    def phi_stick(t, x):
        return inertance * ab(t) - stiffness * (x - xb(t)) - M * ab(t) - damping * 0.0

    start = _t.perf_counter()
    t, y = 0.0, np.array([0.0, 0.0])
    s = 1 if -vb(0.0) > 0 else -1
    out_t, out_x = [], []
    n_ev = nfev = 0
    remaining = t_eval
    while t < t_end - 1e-12:
        if s != 0:
            def ev(tt, yy, s=s):
                return yy[1] - vb(tt)
            ev.terminal, ev.direction = True, -s
            sol = solve_ivp(rhs, (t, t_end), y, args=(s,), events=ev, rtol=rtol, atol=atol,
                            dense_output=True, method=method)
        else:
            off = y[0] - xb(t)

            def ev(tt, yy):
                return friction - abs(phi_stick(tt, xb(tt) + off))
            ev.terminal, ev.direction = True, -1
            sol = solve_ivp(lambda tt, yy: [vb(tt), ab(tt)], (t, t_end), y, events=ev,
                            rtol=rtol, atol=atol, dense_output=True, method=method)
        nfev += sol.nfev
        seg = (remaining >= t - 1e-12) & (remaining <= sol.t[-1] + 1e-12)
        out_t.append(remaining[seg])
        out_x.append(sol.sol(remaining[seg])[0])
        remaining = remaining[~seg]
        t, y = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:
            n_ev += 1
            if s != 0:
                y[1] = vb(t)
                s = 0 if abs(phi_stick(t, y[0])) < friction else -s
            else:
                # break-away: slip in the direction of the friction force that could not hold
                s = 1 if phi_stick(t, y[0]) > 0 else -1
    return {"t": np.concatenate(out_t), "x": np.concatenate(out_x), "n_events": n_ev,
            "nfev": nfev, "wall_s": _t.perf_counter() - start}
