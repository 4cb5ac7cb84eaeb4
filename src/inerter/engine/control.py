"""Controllers in the loop: what the engine asks of a controller, what it gives it at
each sample (:class:`Measurement`), and how a command reaches the packed run.

A controller keeps no run history: what it must remember from one sample to the next
goes into ``m.memory`` (one dict per run) and what it wants returned goes through
``m.record(...)`` into the run's ``SimulationResult.controller_log``.  One controller
object can therefore serve any number of runs, one after another or side by side.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Protocol

import numpy as np

from .._errors import InerterTypeError, InerterValueError
from ..network import GROUND
from .compile import CompiledSystem

__all__ = ["CONTROLLER_PATHS", "Controller", "KernelLaw", "Measurement"]

#: how :func:`~inerter.engine.core.simulate` runs a controller: ``"auto"`` (compiled
#: where the law offers a :class:`KernelLaw`, else Python), ``"compiled"`` (refused for
#: a law that cannot be compiled) or ``"python"`` (a call back into Python per sample)
CONTROLLER_PATHS = ("auto", "compiled", "python")


class Controller(Protocol):
    """What the engine needs of a controller.

    ``sample_period`` [s] is a multiple of the engine's internal step; at ``t0`` and then
    every period the engine calls ``controller(measurement)`` and holds what it returns
    (zero-order hold) until the next sample: a mapping from element names to values, a
    friction element's ``bound`` [N], a force element's ``force`` [N] or a hysteretic
    element's ``command`` [V or A] (which its filter then follows).
    """

    sample_period: float

    def __call__(self, m: "Measurement") -> Mapping[str, float]: ...


@dataclass(frozen=True)
class Measurement:
    """The state of the network at a controller sample (what sensors could report).

    ``memory`` is the run's own scratch dict (empty at ``t0``, the same object at every
    sample of the run): a controller's internal state (a filter, a coil current) lives
    there, not in the controller.  :meth:`record` appends a row to the run's log.
    """

    t: float
    _index: dict = field(repr=False)
    _x: np.ndarray = field(repr=False)
    _v: np.ndarray = field(repr=False)
    _a: np.ndarray = field(repr=False)
    _friction: tuple = field(repr=False, default=())  # (system, kernel phi, kernel modes, bounds)
    actuator_force: dict = field(default_factory=dict)
    #: the hysteretic and backlash elements' tensions [N] (a damper's load cell)
    hysteretic_force: dict = field(default_factory=dict)
    #: the hysteretic elements' commands now in force (V or A)
    command: dict = field(default_factory=dict)
    memory: dict = field(default_factory=dict, repr=False, compare=False)
    _log: dict = field(default_factory=dict, repr=False, compare=False)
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

    def record(self, **values: float) -> None:
        """Append one row to the run's controller log: ``time_s`` (this sample) and
        ``values`` (name -> number; use unit suffixes, e.g. ``current_A``)."""
        log = self._log
        log.setdefault("time_s", []).append(self.t)
        for k, v in values.items():
            log.setdefault(k, []).append(v)


@dataclass(frozen=True, eq=False)
class KernelLaw:
    """A built-in law as data, run inside the engine's loop (:mod:`._laws`).

    ``kind`` is one of ``_laws.LAW_*``; ``params`` (float) and ``index`` (int) are laid
    out as :mod:`._laws` documents; ``log_names`` name the columns of the law's log row
    (the keys its Python twin records).  A controller offers one through a method
    ``kernel_law(system) -> KernelLaw | None`` (None: only the Python path can run it).
    """

    kind: int
    params: np.ndarray
    index: np.ndarray
    log_names: tuple

    def __post_init__(self):
        object.__setattr__(self, "params", np.ascontiguousarray(self.params, dtype=float))
        object.__setattr__(self, "index", np.ascontiguousarray(self.index, dtype=np.int64))

    def log(self, rows: np.ndarray, times: np.ndarray) -> dict:
        """The run's ``controller_log`` from the kernel's rows and the sample times (each
        column copied out of ``rows`` where first read: :class:`~.results.LazyArrays`)."""
        from .results import LazyArrays

        column = {name: k for k, name in enumerate(self.log_names)}
        return LazyArrays(("time_s",) + tuple(self.log_names),
                          lambda name: times if name == "time_s" else rows[:, column[name]].copy())


#: the compiled loop's "law" for a run without a controller (``_laws.LAW_NONE``: it
#: samples nothing), so that a passive run and a controlled one share one kernel (and
#: a first run compiles one, not two)
PASSIVE_LAW = KernelLaw(-1, np.zeros(1), np.zeros(1, dtype=np.int64), ())


def coordinate(sys: CompiledSystem, node: str) -> int:
    """``node``'s index among the measured coordinates (free nodes, then driven ones),
    -1 for the ground."""
    if node == GROUND:
        return -1
    try:
        return sys.coords.index(node)
    except ValueError:
        raise InerterValueError(f"unknown node {node!r}.") from None


def element(sys: CompiledSystem, name: str, kind: str) -> int:
    """The index of element ``name`` among ``sys``'s ``kind`` ("friction", "actuators",
    "hysteretic") elements, as a controller drives it."""
    names = getattr(sys, kind)
    if name not in names:
        what = {"friction": "a friction", "actuators": "a force",
                "hysteretic": "a hysteretic"}[kind]
        raise InerterValueError(f"controller set {name!r}, which is not {what} element.")
    return names.index(name)


def kernel_law(controller, sys: CompiledSystem, path: str = "auto") -> KernelLaw | None:
    """The compiled form of ``controller`` on ``sys`` (None: the Python path runs it)."""
    if path not in CONTROLLER_PATHS:
        raise InerterValueError(f"`controller_path` must be one of {list(CONTROLLER_PATHS)}, "
                                f"got {path!r}.")
    if controller is None or path == "python":
        return None
    make = getattr(controller, "kernel_law", None)
    law = make(sys) if callable(make) else None
    if law is None and path == "compiled":
        raise InerterValueError(
            f"controller {type(controller).__name__} has no compiled form (a law of "
            "inerter.controllers without a coil drive or a callable target has one); use "
            "controller_path='auto' or 'python'.")
    return law


def apply_command(sys: CompiledSystem, command, bounds, uforce) -> None:
    """Write a controller's ``command`` (element name -> value) into ``bounds`` and
    ``uforce`` (one run's friction bounds, and its controlled inputs: the actuator forces,
    then the hysteretic elements' commands)."""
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
        elif name in sys.hysteretic and sys.network.elements[name].model != "backlash":
            uforce[len(sys.actuators) + sys.hysteretic.index(name)] = val
        else:
            raise InerterValueError(
                f"controller set {name!r}, which is not a friction, force or hysteretic "
                "element."
            )


def sample_steps(controller, h: float, n_steps: int) -> int:
    """Internal steps between two controller samples (``n_steps`` without a controller,
    or where one sample holds for the whole run), the sample period checked against the
    step ``h``."""
    if controller is None:
        return n_steps
    period = getattr(controller, "sample_period", None)
    if not isinstance(period, (int, float)) or not period > 0:
        raise InerterValueError(f"controller `sample_period` must be positive, got {period!r}.")
    m = period / h
    if m >= n_steps:  # (one sample, at the start: the hold lasts the whole run)
        return n_steps
    if not m >= 1.0 - 1e-6:
        raise InerterValueError(
            f"controller `sample_period` ({period:g} s) is shorter than the internal step "
            f"({h:g} s): use a lower sample rate or a finer step.")
    if abs(m - round(m)) > 1e-6 * max(1.0, m):
        raise InerterValueError(
            f"controller `sample_period` ({period}) must be a multiple of the internal step "
            f"({h})."
        )
    return int(round(m))


def sample_segments(controller, h: float, n_steps: int) -> list[tuple[int, int]]:
    """The internal steps ``[(i0, i1), ...]`` between controller samples (one segment
    without a controller; :func:`sample_steps` apart)."""
    m = sample_steps(controller, h, n_steps)
    return [(i, min(i + m, n_steps)) for i in range(0, n_steps, m)]
