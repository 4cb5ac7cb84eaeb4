"""Mechanical networks: nodes, two-terminal elements, sources, composition.

A network is a set of named nodes (each a displacement coordinate, with or without
mass) joined by two-terminal elements, plus sources that drive it.  The node named
``"ground"`` is always there and never moves.

Every element between nodes ``i`` and ``j`` carries a *tension* ``T`` (force on ``j``
is ``+T``, on ``i`` is ``−T``) that depends on the relative motion
``Δ = x_i − x_j``:

============== ========================= ==========================================
element        tension ``T``             parameter
============== ========================= ==========================================
Spring         ``k Δ``                   ``k`` stiffness [N/m]
Damper         ``c Δ'``                  ``c`` damping [N·s/m]
Inerter        ``b Δ''``                 ``b`` inertance [kg]
Friction       ``F·Sign(Δ')``            ``bound`` F [N] (Coulomb / MR, set-valued)
ForceElement   ``u`` (commanded)         ``force`` u [N]
Hysteretic     ``F(Δ, Δ', s)``, internal ``model`` (``"bouc-wen"``, ``"spencer"``,
               states ``s``              ``"dahl"``, ``"lugre"``), ``params``,
                                         ``command`` (V or A)
Backlash       ``k·(Δ ∓ g/2) + c·Δ'``    ``gap`` g [m], contact ``k`` [N/m],
               beyond ``|Δ| ≥ g/2``,     ``c`` [N·s/m]
               else 0
============== ========================= ==========================================

so the power an element absorbs is ``T·Δ'`` (≥ 0 for dampers and friction).

Names and units
---------------
One name per quantity, everywhere: SI in code, the unit in CSV column and JSON key names
(``force_N``, ``time_s``) and in docstrings.

=========  ===============================  ===========  ==================================
symbol     quantity                         unit         in code, files and options
=========  ===============================  ===========  ==================================
t          time                             s            ``time``, ``time_s``, ``--duration``
x, v, a    displacement, velocity,          m, m/s,      ``x``, ``v``, ``a``; ``NODE_m``,
           acceleration (absolute)          m/s²         ``NODE_velocity_m_s``, ...
Δ          relative motion ``x_i − x_j``    m            ``relative(i, j)``,
                                                         ``relative_velocity_m_s``
F, T       force, element tension           N            ``force_N``, ``forces[name]``
b          inertance                        kg           ``b``, ``inertance``,
                                                         ``inertance_kg``, ``--inertance``
b*, b′     target / equivalent inertance    kg           ``target_inertance_kg``,
                                                         ``equivalent_inertance_kg``
k, k_s     stiffness, screw stiffness       N/m          ``k``, ``screw_stiffness``,
                                                         ``--screw-stiffness``
c, c_s     damping, screw damping           N·s/m        ``c``, ``screw_damping``
c_vis      the MR fluid's off-state         N·s/m        ``viscous``
           viscous term
f          inherent (Coulomb) friction      N            ``friction``, ``--friction``,
                                                         ``friction_N``
F_MR       MR force: the magnitude of the   N            ``mr_force``, ``--mr-force``;
           field part (a parameter), or                  ``mr_force_N`` (a parameter in
           the signed force it carries                   ``sweep``, the signed force in
           (a time series)                               ``rig``/``track`` time series)
F_b        Coulomb bound ``f + F_MR``       N            ``bound``, ``FRICTION.bound``,
                                                         ``--bound`` (``structure``)
I          coil current                     A            ``current``, ``current_A``
H          magnetic field strength          A/m          ``H``
τ_y        MR fluid yield stress            Pa           ``tau_y``
m          mass                             kg           ``mass``, ``NODE.mass``
A, f₀      drive amplitude, frequency       m, Hz        ``amplitude``, ``frequency``
                                                         (``--frequency``), ``frequency_Hz``
h, dt      internal step, output step       s            ``dt`` (API), ``--dt-out``
                                                         (``--dt`` in ``road``: an alias)
E          energy                           J            ``*_J`` (``dissipated_energy_J``)
P          power                            W            ``*_W`` (``mean_mr_power_W``)
V          vehicle speed                    m/s          ``speed``, ``--speed``, ``speed_m_s``
c_sky,     skyhook / groundhook gains       N·s/m        ``c_sky``, ``--c-sky``,
c_gnd                                                    ``c_sky_Ns_per_m`` (sweep rows)
PGA        peak ground acceleration         m/s²         ``pga``, ``--pga``, ``pga_m_s2``
=========  ===============================  ===========  ==================================

Examples
--------
The paper's SAI (Fig. 7): inerter ∥ friction between the driven end and an internal
massless node, in series with the screw's stiffness ∥ damping to the fixed end.

>>> from inerter.network import Network
>>> from inerter.excitation import Sine
>>> net = Network()
>>> net.add_node("x1"); net.add_node("x2")
>>> net.add_inerter("b", "x1", "x2", 600.0)
>>> net.add_friction("mr", "x1", "x2", 1310.0)
>>> net.add_spring("ks", "x2", "ground", 5.5e6)
>>> net.add_damper("cs", "x2", "ground", 7000.0)
>>> net.prescribe("x1", Sine(amplitude=0.02, frequency=1.0))
>>> sorted(net.nodes)
['ground', 'x1', 'x2']
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass

from ._errors import InerterTypeError, InerterValueError
from .excitation import Signal

__all__ = [
    "GROUND",
    "Node",
    "Spring",
    "Damper",
    "Inerter",
    "Friction",
    "ForceElement",
    "Hysteretic",
    "Backlash",
    "Network",
]

GROUND = "ground"


def _nonneg(name: str, value, what: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InerterTypeError(f"`{what}` of {name!r} must be a number, got {value!r}.") from None
    if not math.isfinite(value) or value < 0:
        raise InerterValueError(f"`{what}` of {name!r} must be finite and >= 0, got {value!r}.")
    return value


@dataclass(frozen=True)
class Node:
    """A node: a displacement coordinate [m] with a lumped mass [kg] (may be 0)."""

    name: str
    mass: float = 0.0

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InerterValueError(f"node names must be non-empty strings, got {self.name!r}.")
        object.__setattr__(self, "mass", _nonneg(self.name, self.mass, "mass"))


@dataclass(frozen=True)
class _Element:
    name: str
    i: str
    j: str

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise InerterValueError(f"element names must be non-empty strings, got {self.name!r}.")
        if self.i == self.j:
            raise InerterValueError(
                f"element {self.name!r} connects node {self.i!r} to itself."
            )


@dataclass(frozen=True)
class Spring(_Element):
    """Linear spring, tension ``k (x_i − x_j)``; ``k`` [N/m]."""

    k: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "k", _nonneg(self.name, self.k, "k"))


@dataclass(frozen=True)
class Damper(_Element):
    """Linear viscous damper, tension ``c (v_i − v_j)``; ``c`` [N·s/m]."""

    c: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "c", _nonneg(self.name, self.c, "c"))


@dataclass(frozen=True)
class Inerter(_Element):
    """Ideal inerter, tension ``b (a_i − a_j)``; ``b`` inertance [kg]."""

    b: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "b", _nonneg(self.name, self.b, "b"))


@dataclass(frozen=True)
class Friction(_Element):
    """Coulomb / MR element: tension in ``bound·Sign(v_i − v_j)`` [N].

    ``Sign`` is set-valued at zero relative velocity: the element sticks while the force
    needed to keep it stuck stays inside ``[−bound, bound]``.  The bound may be changed
    during a run by a controller.
    """

    bound: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "bound", _nonneg(self.name, self.bound, "bound"))


@dataclass(frozen=True)
class ForceElement(_Element):
    """A commanded two-terminal force (an actuator), tension ``force`` [N]."""

    force: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        try:
            f = float(self.force)
        except (TypeError, ValueError):
            raise InerterTypeError(f"`force` of {self.name!r} must be a number.") from None
        if not math.isfinite(f):
            raise InerterValueError(f"`force` of {self.name!r} must be finite, got {f!r}.")
        object.__setattr__(self, "force", f)


@dataclass(frozen=True)
class Hysteretic(_Element):
    """A hysteretic element: tension ``F(Δ, Δ', s)`` [N] with internal states ``s``.

    ``model`` is ``"bouc-wen"`` (hysteresis), ``"spencer"`` (the Spencer et al. 1997
    MR damper), ``"dahl"`` or ``"lugre"`` (friction with a pre-sliding compliance; LuGre
    with a Stribeck curve); the laws, their parameters in order and their units are in
    :mod:`inerter.engine._hysteresis` (the same laws :mod:`inerter.mrmodels` fits to
    records).  ``params`` is a mapping by name (parameters not given are 0, the filter
    rate ``eta`` 190 1/s) or a sequence in the model's order.  ``command`` (a voltage
    [V] or a current [A], the unit of the ``*b`` coefficients) is the command the
    filter ``u̇ = −η (u − command)`` follows; it starts at it.

    Only the Runge-Kutta solvers take these elements (``solver="auto"`` picks DOP853);
    their fastest rates (:meth:`max_rate`) set the step they need.
    """

    model: str = "bouc-wen"
    params: tuple = ()
    command: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        from .engine._hysteresis import PARAMS

        if self.model not in PARAMS:
            raise InerterValueError(f"hysteretic element {self.name!r}: unknown model "
                                    f"{self.model!r} (use {', '.join(PARAMS)}).")
        names = PARAMS[self.model]
        raw = self.params
        if isinstance(raw, dict):
            unknown = sorted(set(raw) - set(names))
            if unknown:
                raise InerterValueError(
                    f"hysteretic element {self.name!r}: model {self.model!r} has no "
                    f"parameter(s) {', '.join(unknown)} ({', '.join(names)}).")
            raw = [raw.get(n, 190.0 if n == "eta" else 0.0) for n in names]
        try:
            vals = tuple(float(v) for v in raw)
        except (TypeError, ValueError):
            raise InerterTypeError(f"hysteretic element {self.name!r}: `params` must be a "
                                   "mapping or a sequence of numbers.") from None
        if len(vals) != len(names):
            raise InerterValueError(
                f"hysteretic element {self.name!r}: model {self.model!r} takes {len(names)} "
                f"parameters ({', '.join(names)}), got {len(vals)}.")
        p = dict(zip(names, vals))
        for n, v in p.items():
            if not math.isfinite(v) or (v < 0 and n not in ("x0", "beta")):
                raise InerterValueError(f"hysteretic element {self.name!r}: parameter {n} "
                                        f"must be finite{'' if n in ('x0', 'beta') else ' and >= 0'}"
                                        f", got {v!r}.")
        cmd = self.command
        try:
            cmd = float(cmd)
        except (TypeError, ValueError):
            raise InerterTypeError(f"`command` of {self.name!r} must be a number.") from None
        if not math.isfinite(cmd):
            raise InerterValueError(f"`command` of {self.name!r} must be finite, got {cmd!r}.")
        if p["eta"] <= 0:
            raise InerterValueError(f"hysteretic element {self.name!r}: eta must be > 0.")
        if self.model == "spencer" and p["c0a"] + p["c0b"] * cmd + p["c1a"] + p["c1b"] * cmd <= 0:
            raise InerterValueError(f"hysteretic element {self.name!r}: c0 + c1 must be > 0 "
                                    "(the internal coordinate has no damping).")
        if self.model == "lugre" and (p["vs"] <= 0 or p["fca"] + p["fcb"] * cmd <= 0
                                      or p["fsa"] + p["fsb"] * cmd <= 0):
            raise InerterValueError(f"hysteretic element {self.name!r}: LuGre needs vs > 0 and "
                                    "Coulomb and static levels fc, fs > 0 at its command.")
        object.__setattr__(self, "params", vals)
        object.__setattr__(self, "command", cmd)

    @property
    def values(self) -> dict:
        """The parameters by name (SI)."""
        from .engine._hysteresis import PARAMS

        return dict(zip(PARAMS[self.model], self.params))

    def max_rate(self, max_velocity: float) -> float:
        """A bound on the element's fastest rate [1/s] at relative velocities up to
        ``max_velocity`` [m/s] (as :func:`inerter.mrmodels.auto_substeps` bounds it): an
        explicit step ``h`` needs ``h·rate`` below about 3 (DOP853) to be stable."""
        from .engine._hysteresis import rate_bound

        u = self.command
        return rate_bound(self.model, self.values, abs(float(max_velocity)), u, abs(u))


@dataclass(frozen=True)
class Backlash(_Element):
    """A gap (play, dead zone) of width ``gap`` [m] closed by a contact spring ``k``
    [N/m] and dashpot ``c`` [N·s/m]: tension ``k (Δ − sgn(Δ) gap/2) + c Δ'`` while
    ``|Δ| ≥ gap/2``, 0 inside the gap.  Contact and separation are events that the
    Runge-Kutta solvers locate to round-off (the exact solver does not take it)."""

    gap: float = 0.0
    k: float = 0.0
    c: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        for f in ("gap", "k", "c"):
            object.__setattr__(self, f, _nonneg(self.name, getattr(self, f), f))

    # the kernels hold a backlash as a state element of kind "backlash" (its contact
    # mode is its state; see inerter.engine._hysteresis)
    model = "backlash"
    command = 0.0

    @property
    def params(self) -> tuple:
        return (self.k, self.c, self.gap)


class Network:
    """A mechanical network under construction.

    Parameters
    ----------
    terminals : tuple of str, optional
        Names of the nodes by which this network is placed into a host network with
        :meth:`insert` (for a device: its two ends).  Terminal nodes are created.
    """

    def __init__(self, terminals: tuple[str, ...] = ()):
        self.nodes: dict[str, Node] = {GROUND: Node(GROUND)}
        self.elements: dict[str, _Element] = {}
        self.prescribed: dict[str, Signal] = {}
        self.forces: dict[str, Signal] = {}
        self.terminals = tuple(terminals)
        for t in self.terminals:
            if t != GROUND:
                self.add_node(t)

    # ------------------------------------------------------------------ building
    def copy(self) -> "Network":
        """An independent copy."""
        return copy.deepcopy(self)

    def snapshot(self) -> "Network":
        """A copy sharing the (immutable) nodes, elements and signals: what the network is
        now, unaffected by later changes to this one (cheap; no deep copy)."""
        out = Network.__new__(Network)
        out.nodes = dict(self.nodes)
        out.elements = dict(self.elements)
        out.prescribed = dict(self.prescribed)
        out.forces = dict(self.forces)
        out.terminals = self.terminals
        return out

    def add_node(self, name: str, mass: float = 0.0) -> None:
        """Add a node with a lumped ``mass`` [kg] (0 for a massless node)."""
        if name in self.nodes:
            raise InerterValueError(f"duplicate node name {name!r}.")
        self.nodes[name] = Node(name, mass)

    def _add(self, el: _Element) -> None:
        if el.name in self.elements:
            raise InerterValueError(f"duplicate element name {el.name!r}.")
        for end in (el.i, el.j):
            if end not in self.nodes:
                raise InerterValueError(f"element {el.name!r} refers to unknown node {end!r}.")
        self.elements[el.name] = el

    def add_spring(self, name: str, i: str, j: str, k: float) -> None:
        """Spring of stiffness ``k`` [N/m] between nodes ``i`` and ``j``."""
        self._add(Spring(name, i, j, k))

    def add_damper(self, name: str, i: str, j: str, c: float) -> None:
        """Viscous damper of coefficient ``c`` [N·s/m] between ``i`` and ``j``."""
        self._add(Damper(name, i, j, c))

    def add_inerter(self, name: str, i: str, j: str, b: float) -> None:
        """Inerter of inertance ``b`` [kg] between ``i`` and ``j``."""
        self._add(Inerter(name, i, j, b))

    def add_friction(self, name: str, i: str, j: str, bound: float) -> None:
        """Coulomb / MR element of force bound ``bound`` [N] between ``i`` and ``j``."""
        self._add(Friction(name, i, j, bound))

    def add_force_element(self, name: str, i: str, j: str, force: float = 0.0) -> None:
        """Commanded force (actuator) of tension ``force`` [N] between ``i`` and ``j``."""
        self._add(ForceElement(name, i, j, force))

    def add_hysteretic(self, name: str, i: str, j: str, model: str, params,
                       command: float = 0.0) -> None:
        """Hysteretic element (:class:`Hysteretic`: Bouc–Wen, Spencer, Dahl, LuGre) of
        ``model`` with ``params`` (by name or in order, SI) between ``i`` and ``j``;
        ``command`` [V or A] is what its filtered command follows."""
        self._add(Hysteretic(name, i, j, model, params if isinstance(params, dict)
                             else tuple(params), command))

    def add_backlash(self, name: str, i: str, j: str, gap: float, k: float,
                     c: float = 0.0) -> None:
        """Backlash (:class:`Backlash`): a gap of width ``gap`` [m] between ``i`` and ``j``,
        closed by a contact spring ``k`` [N/m] and dashpot ``c`` [N·s/m]."""
        self._add(Backlash(name, i, j, gap, k, c))

    def prescribe(self, node: str, signal: Signal) -> None:
        """Drive ``node`` with the displacement ``signal`` [m]."""
        self._check_source(node, signal, "prescribe")
        if node in self.forces:
            raise InerterValueError(f"node {node!r} has an applied force; it cannot also be driven.")
        self.prescribed[node] = signal

    def apply_force(self, node: str, signal: Signal) -> None:
        """Apply the external force ``signal`` [N] to the free ``node``."""
        self._check_source(node, signal, "apply_force")
        if node in self.prescribed:
            raise InerterValueError(f"node {node!r} is driven; a force on it does nothing.")
        self.forces[node] = signal

    def _check_source(self, node, signal, what):
        if node == GROUND:
            raise InerterValueError(f"{what}: the ground node cannot be driven.")
        if node not in self.nodes:
            raise InerterValueError(f"{what}: unknown node {node!r}.")
        if not isinstance(signal, Signal):
            raise InerterTypeError(f"{what}: `signal` must be a Signal, got {type(signal).__name__}.")
        if node in self.prescribed or node in self.forces:
            raise InerterValueError(f"{what}: node {node!r} already has a source.")

    def insert(self, sub: "Network", connect: dict[str, str], prefix: str) -> None:
        """Place the network ``sub`` into this one.

        Parameters
        ----------
        sub : Network
            The sub-network (for instance a device); its terminals are mapped by
            ``connect`` and every other node and element is added as
            ``prefix + "." + name``.
        connect : dict
            ``{terminal of sub: node of this network}``; every terminal must be given.
        prefix : str
            Name prefix for the inserted nodes and elements.
        """
        missing = [t for t in sub.terminals if t not in connect]
        if missing:
            raise InerterValueError(f"insert: terminal(s) {missing} of the sub-network not connected.")
        extra = [t for t in connect if t not in sub.terminals]
        if extra:
            raise InerterValueError(f"insert: {extra} are not terminals of the sub-network.")
        for host in connect.values():
            if host not in self.nodes:
                raise InerterValueError(f"insert: unknown host node {host!r}.")

        def mapped(n: str) -> str:
            if n in connect:
                return connect[n]
            if n == GROUND:
                return GROUND
            return f"{prefix}.{n}"

        for n, node in sub.nodes.items():
            if n == GROUND or n in connect:
                continue
            self.add_node(mapped(n), node.mass)
        for el in sub.elements.values():
            kw = {f: getattr(el, f) for f in el.__dataclass_fields__}
            kw.update(name=f"{prefix}.{el.name}", i=mapped(el.i), j=mapped(el.j))
            self._add(type(el)(**kw))
        for n, s in sub.prescribed.items():
            self.prescribe(mapped(n), s)
        for n, s in sub.forces.items():
            self.apply_force(mapped(n), s)

    # ------------------------------------------------------------------ queries
    def elements_of(self, kind: type) -> list:
        """Elements of one class, in insertion order."""
        return [e for e in self.elements.values() if isinstance(e, kind)]

    def free_nodes(self) -> list[str]:
        """Nodes that move by the dynamics (not ground, not driven)."""
        return [n for n in self.nodes if n != GROUND and n not in self.prescribed]

    def driven_nodes(self) -> list[str]:
        return [n for n in self.nodes if n in self.prescribed]

    def __repr__(self) -> str:
        return (
            f"Network({len(self.nodes) - 1} nodes, {len(self.elements)} elements, "
            f"{len(self.prescribed)} driven, {len(self.forces)} forced)"
        )
