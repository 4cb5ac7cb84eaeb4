"""The engine's entry points: :func:`simulate`, :func:`simulate_batch` and the result."""
from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field
from collections.abc import Mapping as _MappingABC
from typing import Mapping, Protocol, Sequence

import numpy as np

from .._errors import InerterTypeError, InerterValueError, SimulationError
from ..network import GROUND, Damper, ForceElement, Friction, Inerter, Network, Spring
from . import _layout as _k
from ._layout import Trace
from ._sources import EXACT_KINDS, N_SRC_PAR, SRC_SINE
from .compile import CompiledSystem, compile_network

__all__ = [
    "METHODS",
    "STATUS_MESSAGES",
    "Controller",
    "Measurement",
    "SimulationResult",
    "simulate",
    "simulate_batch",
    "steady_cycle",
]


def _tableau_dop853():
    from scipy.integrate._ivp import dop853_coefficients as _dop  # (0.4 s to import: on use)

    ns = _dop.N_STAGES
    return (
        np.ascontiguousarray(_dop.A[:ns, :ns]),
        np.ascontiguousarray(_dop.B),
        np.ascontiguousarray(_dop.C[:ns]),
    )


def _tableau_rk4():
    A = np.zeros((4, 4))
    A[1, 0] = 0.5
    A[2, 1] = 0.5
    A[3, 2] = 1.0
    return A, np.array([1 / 6, 1 / 3, 1 / 3, 1 / 6]), np.array([0.0, 0.5, 0.5, 1.0])


class _Tableaus(_MappingABC):
    """name -> (A, b, c, order), each tableau built on first use (scipy's DOP853
    coefficients cost a 0.4-s import of scipy.integrate, which the exact engine and
    the CLI's start-up do without)."""

    _make = {"dop853": lambda: (*_tableau_dop853(), 8), "rk4": lambda: (*_tableau_rk4(), 4)}

    def __init__(self):
        self._built = {}

    def __getitem__(self, name):
        if name not in self._built:
            self._built[name] = self._make[name]()
        return self._built[name]

    def __iter__(self):
        return iter(self._make)

    def __len__(self):
        return len(self._make)


#: Fixed-step explicit Runge-Kutta tableaus between events: name -> (A, b, c, order).
METHODS = _Tableaus()

STATUS_MESSAGES = {
    _k.STATUS_OK: "ok",
    _k.STATUS_ZENO: f"more than {_k.MAX_EVENTS_PER_STEP} events in one step (Zeno behaviour?)",
    _k.STATUS_LCP: "no exactly consistent stick/slip assignment at an event (redundant friction "
    "elements?); the least violating one was used",
    _k.STATUS_NONFINITE: "the state became NaN or infinite (unstable network or step too large)",
}


class Controller(Protocol):
    """What the engine needs of a controller.

    ``sample_period`` [s] is a multiple of the engine's internal step; at ``t0`` and then
    every period the engine calls ``controller(measurement)`` and holds what it returns
    (zero-order hold) until the next sample: a mapping from element names to values, a
    friction element's ``bound`` [N] or a force element's ``force`` [N].
    """

    sample_period: float

    def __call__(self, m: "Measurement") -> Mapping[str, float]: ...


@dataclass(frozen=True)
class Measurement:
    """The state of the network at a controller sample (what sensors could report)."""

    t: float
    _index: dict = field(repr=False)
    _x: np.ndarray = field(repr=False)
    _v: np.ndarray = field(repr=False)
    _a: np.ndarray = field(repr=False)
    _friction: tuple = field(repr=False, default=())  # (system, kernel phi, kernel modes, bounds)
    actuator_force: dict = field(default_factory=dict)
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def friction_force(self) -> dict:
        """Force of each friction element [N] (tension, see :mod:`inerter.network`)."""
        if "friction" not in self._memo:
            if self._friction:
                sys, phi, modes, bounds = self._friction
                vals = sys.split(phi, modes, bounds)[0]
                self._memo["friction"] = dict(zip(sys.friction, map(float, vals)))
            else:
                self._memo["friction"] = {}
        return self._memo["friction"]

    def _get(self, arr, node):
        if node == GROUND:
            return 0.0
        try:
            return float(arr[self._index[node]])
        except KeyError:
            raise InerterValueError(f"unknown node {node!r}.") from None

    def x(self, node: str) -> float:
        """Displacement of ``node`` [m]."""
        return self._get(self._x, node)

    def v(self, node: str) -> float:
        """Velocity of ``node`` [m/s]."""
        return self._get(self._v, node)

    def a(self, node: str) -> float:
        """Acceleration of ``node`` [m/s²]."""
        return self._get(self._a, node)

    def relative(self, i: str, j: str) -> tuple[float, float, float]:
        """Relative displacement, velocity and acceleration ``(i − j)``."""
        key = (i, j)
        out = self._memo.get(key)
        if out is None:
            out = (self.x(i) - self.x(j), self.v(i) - self.v(j), self.a(i) - self.a(j))
            self._memo[key] = out
        return out


@dataclass(eq=False)
class SimulationResult:
    """Time series of one run (python-control's ``TimeResponseData`` in spirit).

    Attributes
    ----------
    time : ndarray (n,)
        Output times [s].
    coords : tuple of str
        Node names, the columns of ``x``, ``v``, ``a``.
    x, v, a : ndarray (n, ncoords)
        Node displacements [m], velocities [m/s], accelerations [m/s²].
    forces : dict of ndarray
        Every element's tension [N] (force on its ``j`` node; see :mod:`inerter.network`).
    modes : ndarray (n, nfriction) of int8
        Friction elements' modes: +1 / −1 slipping with that sign, 0 sticking.
    bounds : ndarray (n, nfriction)
        Friction bounds in force at each output time [N].
    energy : dict of ndarray
        Cumulative ``damping_J``, ``friction_J``, ``actuators_J`` (absorbed), ``input_J``
        (work of the sources), ``stored_J`` (kinetic + inertance + spring energy, minus its
        initial value) and ``balance_J`` (input − stored − dissipated: zero up to
        integration error).
    n_events, n_steps : int
        Mode switches located; steps taken (whole steps plus the pieces of steps
        split by events).
    status : int
        0 when the run succeeded; see ``STATUS_MESSAGES``.
    """

    time: np.ndarray
    coords: tuple
    x: np.ndarray
    v: np.ndarray
    a: np.ndarray
    forces: dict
    friction: tuple
    modes: np.ndarray
    bounds: np.ndarray
    energy: dict
    n_events: int
    n_steps: int
    status: int
    wall_time: float
    system: CompiledSystem = field(repr=False)

    @property
    def message(self) -> str:
        return STATUS_MESSAGES.get(self.status, "unknown status")

    @property
    def success(self) -> bool:
        return self.status == _k.STATUS_OK

    def _col(self, node):
        if node == GROUND:
            return None
        try:
            return self.coords.index(node)
        except ValueError:
            raise InerterValueError(f"unknown node {node!r}.") from None

    def node(self, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Displacement, velocity, acceleration of one node."""
        k = self._col(name)
        if k is None:
            z = np.zeros_like(self.time)
            return z, z, z
        return self.x[:, k], self.v[:, k], self.a[:, k]

    def relative(self, i: str, j: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Relative displacement, velocity and acceleration ``i − j``."""
        xi, vi, ai = self.node(i)
        xj, vj, aj = self.node(j)
        return xi - xj, vi - vj, ai - aj

    def transmitted_force(self, node: str = GROUND) -> np.ndarray:
        """Force the elements exert on ``node`` [N] (at the ground: the load cell)."""
        total = np.zeros_like(self.time)
        for el in self.system.network.elements.values():
            if el.j == node:
                total = total + self.forces[el.name]
            if el.i == node:
                total = total - self.forces[el.name]
        return total

    def mode(self, element: str) -> np.ndarray:
        """Mode history of one friction element."""
        try:
            return self.modes[:, self.friction.index(element)]
        except ValueError:
            raise InerterValueError(f"{element!r} is not a friction element.") from None

    def to_pandas(self):
        """A :class:`pandas.DataFrame` indexed by ``time_s`` with units in the column names."""
        import pandas as pd

        cols = {}
        for k, n in enumerate(self.coords):
            cols[f"{n}_m"] = self.x[:, k]
            cols[f"{n}_velocity_m_s"] = self.v[:, k]
            cols[f"{n}_acceleration_m_s2"] = self.a[:, k]
        for name, f in self.forces.items():
            cols[f"{name}_force_N"] = f
        for k, n in enumerate(self.friction):
            cols[f"{n}_mode"] = self.modes[:, k]
        for name, e in self.energy.items():
            cols[f"energy_{name}"] = e
        return pd.DataFrame(cols, index=pd.Index(self.time, name="time_s"))


# ---------------------------------------------------------------------------------
def _as_system(system) -> CompiledSystem:
    if isinstance(system, CompiledSystem):
        return system
    if isinstance(system, Network):
        return compile_network(system)
    raise InerterTypeError(f"expected a Network or CompiledSystem, got {type(system).__name__}.")


def _grid(duration, dt, substeps, t0):
    for name, val in (("duration", duration), ("dt", dt), ("t0", t0)):
        if not isinstance(val, (int, float, np.floating)) or not math.isfinite(float(val)):
            raise InerterValueError(f"`{name}` must be a finite number, got {val!r}.")
    if duration <= 0:
        raise InerterValueError(f"`duration` must be positive, got {duration!r}.")
    if dt <= 0:
        raise InerterValueError(f"`dt` must be positive, got {dt!r}.")
    if not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise InerterValueError(f"`substeps` must be an integer >= 1, got {substeps!r}.")
    n_out = duration / dt
    if abs(n_out - round(n_out)) > 1e-6 * max(1.0, n_out):
        raise InerterValueError(
            f"`duration` ({duration}) must be a whole number of output steps `dt` ({dt})."
        )
    n_out = int(round(n_out))
    return n_out, float(dt) / substeps


def _initial_state(sys: CompiledSystem, x0, v0):
    nf = sys.n_free
    y = np.zeros(2 * nf + _k.N_ENERGY)
    for vec, off, what in ((x0, 0, "x0"), (v0, nf, "v0")):
        if vec is None:
            continue
        if not isinstance(vec, Mapping):
            raise InerterTypeError(f"`{what}` must be a mapping of free node -> value.")
        for node, val in vec.items():
            if node not in sys.free:
                raise InerterValueError(f"`{what}`: {node!r} is not a free node.")
            y[off + sys.free.index(node)] = float(val)
    return y


def _exact_unsupported(sys: CompiledSystem) -> str | None:
    """Why the exact propagator cannot take ``sys`` (None when it can)."""
    kinds = set(sys.src_kind.tolist()) | set(sys.fsrc_kind.tolist())
    if not kinds <= set(EXACT_KINDS):
        return ("method 'exact' needs every source to be a Constant, Sine or MultiSine; "
                "use 'dop853' for ramps, recorded signals and roads.")
    if np.any(sys.kinematic):
        return ("method 'exact' does not take friction elements between prescribed nodes only; "
                "use 'dop853'.")
    return None


def _check_exact(sys: CompiledSystem) -> None:
    """The one-line error when ``sys`` is outside the exact propagator."""
    why = _exact_unsupported(sys)
    if why is not None:
        raise InerterValueError(why)


def _exact_workspace(sys: CompiledSystem, h: float):
    """One-lane work arrays of the exact propagator (checked first)."""
    from ._exact.layout import workspace

    _check_exact(sys)
    MC2 = np.zeros((1, 2, 3 * len(sys.coords) + sys.n_groups + len(sys.actuators)))
    return workspace(sys.kdata[None, :].copy(), sys.kindex[None, :].copy(), sys.n_groups,
                         float(h), MC2)


def _exact_ok(sys: CompiledSystem) -> bool:
    return _exact_unsupported(sys) is None


def _resolve_method(method, sys: CompiledSystem) -> str:
    """``"auto"``: the exact propagator where the network allows it, else DOP853."""
    if method == "auto":
        return "exact" if _exact_ok(sys) else "dop853"
    return method


def _method(method):
    if method == "exact":
        return None
    try:
        A, B, C, _ = METHODS[method]
    except KeyError:
        raise InerterValueError(
            f"`method` must be one of {['auto', 'exact'] + sorted(METHODS)}, got {method!r}."
        ) from None
    return A, B, C


def _driven_kinematics(sys: CompiledSystem, t):
    net = sys.network
    out = [net.prescribed[d].evaluate(t) for d in sys.driven]
    if not out:
        z = np.zeros((t.size, 0))
        return z, z, z
    return tuple(np.column_stack([o[i] for o in out]) for i in range(3))


def _quadratic(z, Q):
    """``einsum("ti,ij,tj->t", z, Q, z)``, term by term in einsum's order (so bitwise the
    same), skipping zero entries of ``Q``: several times faster for small networks."""
    acc = np.zeros(z.shape[0])
    for i, j in zip(*np.nonzero(Q)):
        acc = acc + z[:, i] * Q[i, j] * z[:, j]
    return acc


def _finish(sys, t, X, V, Acc, PHI, MODES, EN, BOUNDS, UHIST, counters, wall) -> SimulationResult:
    PHI, MODES = sys.split(PHI, MODES, BOUNDS)
    xd, vd, ad = _driven_kinematics(sys, t)
    x = np.hstack([X, xd])
    v = np.hstack([V, vd])
    a = np.hstack([Acc, ad])
    index = {n: k for k, n in enumerate(sys.coords)}

    def rel(arr, el):
        r = np.zeros(t.size)
        if el.i != GROUND:
            r = r + arr[:, index[el.i]]
        if el.j != GROUND:
            r = r - arr[:, index[el.j]]
        return r

    forces = {}
    for el in sys.network.elements.values():
        if isinstance(el, Spring):
            forces[el.name] = el.k * rel(x, el)
        elif isinstance(el, Damper):
            forces[el.name] = el.c * rel(v, el)
        elif isinstance(el, Inerter):
            forces[el.name] = el.b * rel(a, el)
        elif isinstance(el, Friction):
            forces[el.name] = PHI[:, sys.friction.index(el.name)].copy()
        elif isinstance(el, ForceElement):
            forces[el.name] = UHIST[:, sys.actuators.index(el.name)].copy()
    stored = 0.5 * _quadratic(v, sys.M) + 0.5 * _quadratic(x, sys.K)
    stored = stored - stored[0]
    energy = {
        "damping_J": EN[:, 0].copy(),
        "friction_J": EN[:, 1].copy(),
        "actuators_J": EN[:, 2].copy(),
        "input_J": EN[:, 3].copy(),
        "stored_J": stored,
    }
    energy["balance_J"] = energy["input_J"] - stored - EN[:, 0] - EN[:, 1] - EN[:, 2]
    return SimulationResult(
        time=t,
        coords=sys.coords,
        x=x,
        v=v,
        a=a,
        forces=forces,
        friction=sys.friction,
        modes=MODES.astype(np.int8),
        bounds=BOUNDS,
        energy=energy,
        n_events=int(counters[0]),
        n_steps=int(counters[1]),
        status=int(counters[2]),
        wall_time=wall,
        system=sys,
    )


def _apply_command(sys: CompiledSystem, command, bounds, uforce):
    if command is None:
        return
    if not isinstance(command, Mapping):
        raise InerterTypeError("a controller must return a mapping of element name -> value.")
    for name, val in command.items():
        val = float(val)
        if not math.isfinite(val):
            raise InerterValueError(f"controller set {name!r} to a non-finite value {val!r}.")
        if name in sys.friction:
            if val < 0:
                raise InerterValueError(f"controller set bound of {name!r} negative: {val!r}.")
            bounds[sys.friction.index(name)] = val
        elif name in sys.actuators:
            uforce[sys.actuators.index(name)] = val
        else:
            raise InerterValueError(
                f"controller set {name!r}, which is neither a friction nor a force element."
            )


def simulate(
    system,
    *,
    duration: float,
    dt: float = 1e-3,
    substeps: int = 1,
    method: str = "auto",
    t0: float = 0.0,
    x0: Mapping[str, float] | None = None,
    v0: Mapping[str, float] | None = None,
    controller: Controller | None = None,
    raise_on_failure: bool = True,
) -> SimulationResult:
    """Simulate a network with exact stick-slip.

    Parameters
    ----------
    system : Network or CompiledSystem
        What to simulate.
    duration : float
        Length of the run [s]; a whole number of output steps.
    dt : float
        Output step [s] (default 1 ms).  Outputs are on the grid ``t0 + k·dt``.
    substeps : int
        Internal Runge-Kutta steps per output step (default 1).
    method : {"auto", "exact", "dop853", "rk4"}
        How each mode is integrated between events: ``"exact"``, the matrix exponential
        of the mode (no truncation error; sources must be constants and sines; several
        times faster), or a fixed-step Runge-Kutta tableau (orders 8 and 4).  ``"auto"``
        (default): exact where the network allows it, else DOP853.
    t0 : float
        Start time [s].
    x0, v0 : mapping, optional
        Initial displacement [m] / velocity [m/s] of free nodes (default 0: at rest).
    controller : Controller, optional
        Called every ``controller.sample_period`` with a :class:`Measurement`; sets
        friction bounds and actuator forces (zero-order hold).
    raise_on_failure : bool
        Raise :class:`SimulationError` when the run fails (default) instead of
        returning a result with a nonzero ``status``.

    Returns
    -------
    SimulationResult

    Examples
    --------
    A mass on a spring released from 1 cm oscillates at √(k/m):

    >>> from inerter.network import Network
    >>> net = Network(); net.add_node("m", mass=1.0)
    >>> net.add_spring("k", "m", "ground", 4 * 3.141592653589793**2)
    >>> r = simulate(net, duration=1.0, x0={"m": 0.01})
    >>> round(float(r.node("m")[0][-1]), 9)
    0.01
    """
    sys = _as_system(system)
    n_out, h = _grid(duration, dt, substeps, t0)
    tab = _method(_resolve_method(method, sys))
    ws = _exact_workspace(sys, h) if tab is None else None
    y = _initial_state(sys, x0, v0)
    nf = sys.n_free
    nfr = len(sys.friction)
    ng = sys.n_groups
    nu = len(sys.actuators)
    X = np.zeros((n_out + 1, nf))
    V = np.zeros((n_out + 1, nf))
    Acc = np.zeros((n_out + 1, nf))
    PHI = np.zeros((n_out + 1, ng))
    MODES = np.zeros((n_out + 1, ng), dtype=np.int64)
    EN = np.zeros((n_out + 1, _k.N_ENERGY))
    BOUNDS = np.zeros((n_out + 1, nfr))
    UHIST = np.zeros((n_out + 1, nu))
    probe = (
        np.zeros((1, nf)),
        np.zeros((1, nf)),
        np.zeros((1, nf)),
        np.zeros((1, ng)),
        np.zeros((1, ng), dtype=np.int64),
        np.zeros((1, _k.N_ENERGY)),
    )
    # initial modes: slip in the direction of motion, 0 (to be resolved) at rest
    mode = np.zeros(ng, dtype=np.int64)
    bounds = sys.bounds.copy()
    kb = sys.kernel_bounds(bounds)
    uforce = sys.forces.copy()
    counters = np.zeros(4, dtype=np.int64)
    n_steps_total = n_out * substeps
    if controller is None:
        segments = [(0, n_steps_total)]
    else:
        period = getattr(controller, "sample_period", None)
        if not isinstance(period, (int, float)) or not period > 0:
            raise InerterValueError(f"controller `sample_period` must be positive, got {period!r}.")
        m = period / h
        if abs(m - round(m)) > 1e-6 * max(1.0, m):
            raise InerterValueError(
                f"controller `sample_period` ({period}) must be a multiple of the internal step "
                f"({h})."
            )
        m = int(round(m))
        segments = [(i, min(i + m, n_steps_total)) for i in range(0, n_steps_total, m)]
    index = {n: k for k, n in enumerate(sys.coords)}
    start = _time.perf_counter()
    _init_modes(sys, y, mode, t0)
    probe_ready = False
    driven_signals = [sys.network.prescribed[d] for d in sys.driven]
    xd, vd, ad = (np.zeros(len(driven_signals)) for _ in range(3))
    for i0, i1 in segments:
        if controller is not None:
            if not probe_ready:
                # state at t0 for the very first sample
                _segment(sys, tab, ws, kb, uforce, t0, h, 0, 0, substeps, y, mode,
                         (X, V, Acc, PHI, MODES, EN), counters, False, probe)
                probe_ready = True
            t_now = t0 + i0 * h
            for k, sig in enumerate(driven_signals):
                xd[k], vd[k], ad[k] = sig.evaluate(t_now)
            meas = Measurement(
                t=t_now,
                _index=index,
                _x=np.concatenate([probe[0][0], xd]),
                _v=np.concatenate([probe[1][0], vd]),
                _a=np.concatenate([probe[2][0], ad]),
                _friction=(sys, probe[3][0].copy(), probe[4][0].copy(), bounds.copy()),
                actuator_force={n: float(uforce[k]) for k, n in enumerate(sys.actuators)},
            )
            _apply_command(sys, controller(meas), bounds, uforce)
            kb = sys.kernel_bounds(bounds)
        k0 = (i0 + substeps - 1) // substeps
        last = i1 == n_steps_total
        k1 = i1 // substeps + 1 if last else (i1 + substeps - 1) // substeps
        BOUNDS[k0:k1] = bounds
        UHIST[k0:k1] = uforce
        _segment(sys, tab, ws, kb, uforce, t0, h, i0, i1, substeps, y, mode,
                 (X, V, Acc, PHI, MODES, EN), counters, last, probe)
        if counters[2] in (_k.STATUS_ZENO, _k.STATUS_NONFINITE):
            break
    wall = _time.perf_counter() - start
    t = t0 + dt * np.arange(n_out + 1)
    res = _finish(sys, t, X, V, Acc, PHI, MODES, EN, BOUNDS, UHIST, counters, wall)
    if raise_on_failure and res.status in (_k.STATUS_ZENO, _k.STATUS_NONFINITE):
        raise SimulationError(f"simulation failed at t <= {t[-1]:g} s: {res.message}.")
    return res


def _segment(sys, tab, ws, kb, uforce, t0, h, i0, i1, substeps, y, mode, outs, counters, last,
             probe):
    """Steps ``i0 .. i1-1`` on the Runge-Kutta kernel (``tab``) or the exact one (``ws``)."""
    if tab is None:
        from ._exact.run import run_segment

        run_segment(ws, kb, uforce, float(t0), i0, i1, substeps, y, mode, Trace(*outs), counters,
                    last, Trace(*probe))
    else:
        from ._rk.run import run_segment

        A, B, C = tab
        run_segment(sys.kdata, sys.kindex, kb, uforce, A, B, C, float(t0), h, i0, i1,
                    substeps, y, mode, Trace(*outs), counters, last, Trace(*probe))


def _init_modes(sys: CompiledSystem, y, mode, t0):
    """Slip in the direction of the initial relative velocity; 0 (resolved by the
    kernel's complementarity step) where an element starts at rest."""
    nf = sys.n_free
    Gf = sys.mats[_k.I_GF]
    Gp = sys.mats[_k.I_GP]
    vp = np.array([float(sys.network.prescribed[d].evaluate(t0)[1]) for d in sys.driven])
    for e in range(sys.n_groups):
        w = float(Gf[:, e] @ y[nf:2 * nf]) + (float(Gp[:, e] @ vp) if vp.size else 0.0)
        mode[e] = 1 if w > 0 else (-1 if w < 0 else 0)


def _same_structure(systems) -> list:
    """The compiled systems, checked to share one structure (only values differ)."""
    syss = [_as_system(s) for s in systems]
    if not syss:
        raise InerterValueError("`systems` must not be empty.")
    ref = syss[0]
    for k, s in enumerate(syss[1:], 1):
        same = (
            s.free == ref.free
            and s.driven == ref.driven
            and s.friction == ref.friction
            and s.actuators == ref.actuators
            and np.array_equal(s.src_kind, ref.src_kind)
            and np.array_equal(s.fsrc_kind, ref.fsrc_kind)
            and np.array_equal(s.kinematic, ref.kinematic)
            and np.array_equal(s.group_of, ref.group_of)
            and all(a.shape == b.shape for a, b in zip(s.mats, ref.mats))
        )
        if not same:
            raise InerterValueError(f"`systems[{k}]` has a different structure from `systems[0]`.")
    return syss


def _same_sines(syss) -> None:
    """The exact method's batches need the same number of sine components per run."""
    n0 = syss[0].kdata.size
    for k, s in enumerate(syss):
        if s.kdata.size != n0:
            raise InerterValueError(
                f"method 'exact': `systems[{k}]` has sources with a different number of sine "
                "components from `systems[0]`."
            )


def simulate_batch(
    systems: Sequence,
    *,
    duration: float,
    dt: float = 1e-3,
    substeps: int = 1,
    method: str = "auto",
    t0: float = 0.0,
) -> list[SimulationResult]:
    """Run many networks of one structure in one compiled, multi-threaded call.

    All ``systems`` must have the same nodes, elements and source kinds (only parameter
    values differ).  Each result equals the corresponding :func:`simulate` run to
    round-off; failures are reported per run in ``status``, never raised.
    """
    syss = _same_structure(systems)
    ref = syss[0]
    n_out, h = _grid(duration, dt, substeps, t0)
    tab = _method(_resolve_method(method, ref))
    if tab is None:
        _check_exact(ref)
        _same_sines(syss)
    nb = len(syss)
    nf = ref.n_free
    nfr = len(ref.friction)
    nu = len(ref.actuators)
    # packed systems: identical layouts up to the table, which comes last (zero-padded)
    ndata = max(s.kdata.size for s in syss)
    P2 = np.zeros((nb, ndata))
    for r, s in enumerate(syss):
        P2[r, : s.kdata.size] = s.kdata
    IX2 = np.ascontiguousarray(np.stack([s.kindex for s in syss]))
    bounds2 = np.ascontiguousarray(np.stack([s.kernel_bounds(s.bounds) for s in syss]))
    ng = ref.n_groups
    uforce2 = np.ascontiguousarray(np.stack([s.forces for s in syss]))
    y2 = np.zeros((nb, 2 * nf + _k.N_ENERGY))
    mode2 = np.zeros((nb, ng), dtype=np.int64)
    for r, s in enumerate(syss):
        _init_modes(s, y2[r], mode2[r], t0)
    X = np.zeros((nb, n_out + 1, nf))
    V = np.zeros_like(X)
    Acc = np.zeros_like(X)
    PHI = np.zeros((nb, n_out + 1, ng))
    MODES = np.zeros((nb, n_out + 1, ng), dtype=np.int64)
    EN = np.zeros((nb, n_out + 1, _k.N_ENERGY))
    counters = np.zeros((nb, 4), dtype=np.int64)
    probes = (np.zeros((nb, 1, nf)), np.zeros((nb, 1, nf)), np.zeros((nb, 1, nf)),
              np.zeros((nb, 1, ng)), np.zeros((nb, 1, ng), dtype=np.int64),
              np.zeros((nb, 1, _k.N_ENERGY)))
    start = _time.perf_counter()
    if tab is None:
        from ._exact.run import run_batch

        run_batch(P2, IX2, ng, bounds2, uforce2, float(t0), h, n_out * substeps, substeps,
                  y2, mode2, Trace(X, V, Acc, PHI, MODES, EN), counters, Trace(*probes))
    else:
        from ._rk.run import run_batch

        A, B, C = tab
        run_batch(P2, IX2, bounds2, uforce2, A, B, C, float(t0), h, n_out * substeps,
                  substeps, y2, mode2, Trace(X, V, Acc, PHI, MODES, EN), counters,
                  Trace(*probes))
    wall = (_time.perf_counter() - start) / nb
    t = t0 + dt * np.arange(n_out + 1)
    out = []
    for r, s in enumerate(syss):
        BOUNDS = np.broadcast_to(s.bounds, (n_out + 1, nfr)).copy()
        UHIST = np.broadcast_to(s.forces, (n_out + 1, nu)).copy()
        out.append(_finish(s, t, X[r], V[r], Acc[r], PHI[r], MODES[r], EN[r], BOUNDS, UHIST,
                           counters[r], wall))
    return out


def steady_cycle(
    system,
    *,
    duration: float,
    window,
    dt: float = 1e-3,
    force_at: str = GROUND,
    reference: str,
    vary: Mapping[str, np.ndarray] | None = None,
    t0: float = 0.0,
) -> dict:
    """Steady-state measures of many runs of one network over their last ``window``.

    The batched exact kernel: runs side by side in blocks of lanes (vectorised), every
    core busy, no time series kept.  Per run ``r``, over ``[t_end − window[r], t_end]``
    with ``t_end = t0 + duration``: ``peak_force_N`` (largest |F| on the exact flow),
    ``rms_force_N``, ``dissipated_energy_J`` (work of the dampers and friction
    elements), ``equivalent_inertance_kg`` (least squares ``F ≈ b·a``, i.e.
    ``∫F·a / ∫a²``), ``status`` and ``n_events``, where ``F`` is the force on
    ``force_at`` and ``a`` the acceleration of ``reference``.  Integrals are 4-point
    Gauss-Legendre on the exact flow of every step (events split their steps).  Each
    run's trajectory is its :func:`simulate` run with ``method="exact"``.

    Parameters
    ----------
    system : Network or CompiledSystem, or a sequence of them
        One network and per-run values in ``vary`` (fast: no network is built per run),
        or one network per run (any parameter may differ; same structure).
    window : float or array
        Length of the window per run [s] (e.g. one excitation period).
    vary : mapping, optional
        Per-run values (arrays of one length): ``"NODE.amplitude"`` [m],
        ``"NODE.frequency"`` [Hz], ``"NODE.phase"`` [rad], ``"NODE.offset"`` [m] of the
        :class:`~inerter.excitation.Sine` that drives ``NODE``; ``"ELEMENT.bound"`` [N]
        of a friction element; the structural parameters ``"NODE.mass"`` [kg],
        ``"INERTER.b"`` [kg], ``"DAMPER.c"`` [N s/m], ``"SPRING.k"`` [N/m] (the matrices
        of each run assembled in the packed arrays, bitwise those of the network rebuilt
        with its values) and ``"FORCE_ELEMENT.force"`` [N].

    Examples
    --------
    >>> import numpy as np
    >>> from inerter.systems import RigSetup, rig_network
    >>> f = np.array([0.5, 1.0, 2.0])
    >>> out = steady_cycle(rig_network(RigSetup()), duration=4.0, window=1 / f,
    ...                    reference="x1", vary={"x1.frequency": f})
    >>> bool(np.all(out["status"] == 0)), out["peak_force_N"].shape
    (True, (3,))
    """
    from ._exact import layout as _ex
    from ._exact.lanes import sweep_batch

    n_out, h = _grid(duration, dt, 1, t0)
    if isinstance(system, (Network, CompiledSystem)):
        P2, IX2, bounds2, uforce2, MC2, ref = _varied(_as_system(system), vary or {}, force_at,
                                                      reference)
        _check_exact(ref)
    else:
        if vary:
            raise InerterValueError("`vary` takes one network, not a sequence of them.")
        syss = _same_structure(system)
        ref = syss[0]
        _check_exact(ref)
        _same_sines(syss)
        P2 = np.stack([s.kdata for s in syss])
        IX2 = np.stack([s.kindex for s in syss])
        bounds2 = np.stack([s.kernel_bounds(s.bounds) for s in syss])
        uforce2 = np.stack([s.forces for s in syss])
        MC2 = np.stack([np.stack([s.probe(force_at=force_at), s.probe(acceleration_of=reference)])
                        for s in syss])
    nb = P2.shape[0]
    window = np.broadcast_to(np.asarray(window, dtype=float), (nb,))
    if not np.all(np.isfinite(window)) or np.any(window <= 0) or np.any(window > duration):
        raise InerterValueError("`window` must be positive and no longer than `duration`.")
    nf = ref.n_free
    y02 = np.zeros((nb, 2 * nf + _k.N_ENERGY))
    mode2 = np.zeros((nb, ref.n_groups), dtype=np.int64)  # set by the kernel (as simulate)
    t_end = t0 + n_out * h
    t_win = t_end - window
    # lanes of a block share each step: keep runs with close windows in one block
    order = np.argsort(t_win, kind="stable")
    inv = np.empty_like(order)
    inv[order] = np.arange(nb)
    P2, IX2, bounds2, uforce2, MC2, t_win = (np.ascontiguousarray(a[order]) for a in
                                             (P2, IX2, bounds2, uforce2, MC2, t_win))
    met = np.zeros((nb, _ex.N_MET))
    counters = np.zeros((nb, 4), dtype=np.int64)
    sweep_batch(P2, IX2, ref.n_groups, bounds2, uforce2, y02, mode2, MC2, float(t0), h,
                    n_out, t_win, met, counters)
    met = met[inv]
    counters = counters[inv]
    dur = np.where(met[:, _ex.M_DUR] > 0, met[:, _ex.M_DUR], np.nan)
    with np.errstate(invalid="ignore", divide="ignore"):
        beq = np.where(met[:, _ex.M_AA] > 0, met[:, _ex.M_FA] / met[:, _ex.M_AA], np.nan)
    return {
        "peak_force_N": met[:, _ex.M_PEAK].copy(),
        "rms_force_N": np.sqrt(met[:, _ex.M_SQ] / dur),
        "dissipated_energy_J": met[:, _ex.M_DISS].copy(),
        "equivalent_inertance_kg": beq,
        "status": counters[:, 2].copy(),
        "n_events": counters[:, 0].copy(),
        "n_peak_refinements": counters[:, 3].copy(),
    }


_SINE_FIELDS = {"amplitude": 0, "frequency": 1, "phase": 2, "offset": 3}


def _varied(sys: CompiledSystem, vary: Mapping, force_at, reference):
    """Packed per-run arrays of one system with the values of ``vary`` written in."""
    from .compile import _field_of, packed_variants

    lengths = {np.size(v) for v in vary.values()}
    if len(lengths) > 1:
        raise InerterValueError("`vary`: every entry must have the same length.")
    nb = lengths.pop() if lengths else 1
    if nb < 1:
        raise InerterValueError("`vary`: the entries are empty.")
    net = sys.network
    B = np.tile(sys.bounds, (nb, 1))
    U = np.tile(sys.forces, (nb, 1))
    structural = {}
    sines = []
    for key, val in vary.items():
        val = np.asarray(val, dtype=float).ravel()
        if not np.all(np.isfinite(val)):
            raise InerterValueError(f"`vary[{key!r}]` has non-finite values.")
        name, _, field_ = str(key).rpartition(".")
        el = net.elements.get(name)
        if field_ == "bound" and name in sys.friction:
            if np.any(val < 0):
                raise InerterValueError(f"`vary[{key!r}]`: bounds must be >= 0.")
            B[:, sys.friction.index(name)] = val
        elif field_ in _SINE_FIELDS and name in sys.driven:
            p = sys.driven.index(name)
            if sys.src_kind[p] != SRC_SINE:
                raise InerterValueError(f"`vary[{key!r}]`: {name!r} is not driven by a Sine.")
            if field_ == "frequency" and np.any(val <= 0):
                raise InerterValueError(f"`vary[{key!r}]`: frequencies must be > 0.")
            sines.append((p, field_, val))
        elif ((field_ == "mass" and name in net.nodes and name != GROUND)
              or (el is not None and (_field_of(el) or ("",))[0] == field_)):
            if np.any(val < 0):
                raise InerterValueError(f"`vary[{key!r}]`: values must be >= 0.")
            structural[(name, field_)] = val
        elif field_ == "force" and name in sys.actuators:
            U[:, sys.actuators.index(name)] = val
        else:
            raise InerterValueError(
                f"`vary`: unknown entry {key!r} (use NODE.amplitude|frequency|phase|offset of a "
                "Sine-driven node, NODE.mass, FRICTION.bound, INERTER.b, DAMPER.c, SPRING.k "
                "or FORCE_ELEMENT.force)."
            )
    if structural:
        P2, IX2 = packed_variants(sys, structural)
    else:
        P2 = np.tile(sys.kdata, (nb, 1))
        IX2 = np.tile(sys.kindex, (nb, 1))
    for p, field_, val in sines:
        col = sys.kindex[_k.H_OSPAR] + N_SRC_PAR * p + _SINE_FIELDS[field_]
        P2[:, col] = 2.0 * math.pi * val if field_ == "frequency" else val
    onehot = np.zeros((len(sys.friction), sys.n_groups))
    onehot[np.arange(len(sys.friction)), sys.group_of] = 1.0
    bounds2 = B @ onehot
    shared = np.bincount(sys.group_of, minlength=sys.n_groups).max(initial=0) > 1
    acc = sys.probe(acceleration_of=reference)
    values = {k: v for k, v in structural.items() if k[1] != "mass"}
    if shared:  # a group's force is shared in proportion to the bounds
        MC2 = np.stack([np.stack([sys.probe(force_at=force_at, bounds=b,
                                            values={k: v[r:r + 1] for k, v in values.items()})
                                  .reshape(-1), acc]) for r, b in enumerate(B)])
    elif values:
        MC2 = np.stack([sys.probe(force_at=force_at, values=values),
                        np.broadcast_to(acc, (nb, acc.size))], axis=1)
    else:
        MC2 = np.tile(np.stack([sys.probe(force_at=force_at), acc]), (nb, 1, 1))
    return P2, IX2, bounds2, U, MC2, sys
