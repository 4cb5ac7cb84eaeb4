"""Compile a :class:`~inerter.network.Network` into the flat arrays of the engine."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._errors import InerterValueError
from ..network import GROUND, Damper, ForceElement, Friction, Inerter, Network, Spring
from . import _kernels as _k

__all__ = ["CompiledSystem", "compile_network"]


@dataclass(frozen=True, eq=False)
class CompiledSystem:
    """A network as matrices and index maps (what the kernels read).

    Coordinates are ordered free nodes first, then driven nodes.  ``mats`` is the tuple
    of matrices indexed by the ``I_*`` constants of :mod:`inerter.engine._kernels`;
    ``kdata`` and ``kindex`` are the same system packed into the two flat arrays the
    kernels read (see :func:`inerter.engine._kernels.pack`).
    """

    network: Network = field(repr=False)
    free: tuple
    driven: tuple
    friction: tuple
    actuators: tuple
    mats: tuple = field(repr=False)
    M: np.ndarray = field(repr=False)  # full mass/inertance matrix (free+driven)
    C: np.ndarray = field(repr=False)
    K: np.ndarray = field(repr=False)
    src_kind: np.ndarray = field(repr=False)
    src_par: np.ndarray = field(repr=False)
    fsrc_kind: np.ndarray = field(repr=False)
    fsrc_par: np.ndarray = field(repr=False)
    table: np.ndarray = field(repr=False)
    kinematic: np.ndarray = field(repr=False)
    bounds: np.ndarray = field(repr=False)
    forces: np.ndarray = field(repr=False)
    kdata: np.ndarray = field(repr=False)
    kindex: np.ndarray = field(repr=False)
    group_of: np.ndarray = field(repr=False, default=None)  # friction element -> kernel element
    group_sign: np.ndarray = field(repr=False, default=None)  # its orientation in the group

    @property
    def n_groups(self) -> int:
        """Kernel friction elements: parallel friction elements act as one."""
        return int(self.group_of.max()) + 1 if self.group_of.size else 0

    def kernel_bounds(self, bounds) -> np.ndarray:
        """Bounds of the kernel elements from the bounds of the network's friction elements."""
        return np.bincount(self.group_of, weights=bounds, minlength=self.n_groups).astype(float)

    def split(self, phi_k, modes_k, bounds):
        """Forces and modes of the network's friction elements from the kernel's.

        Parallel elements stick and slip together; the group's force is shared in
        proportion to the bounds (while sticking the split is statically indeterminate
        and this is the convention).  ``bounds`` is per element, ``(n, nfric)`` or
        ``(nfric,)``.
        """
        bounds = np.asarray(bounds, dtype=float)
        gb = np.zeros(bounds.shape[:-1] + (self.n_groups,))
        for e, g in enumerate(self.group_of):
            gb[..., g] += bounds[..., e]
        g = self.group_of
        share = np.divide(bounds, gb[..., g], out=np.zeros_like(bounds), where=gb[..., g] > 0)
        return self.group_sign * share * phi_k[..., g], self.group_sign * modes_k[..., g]

    def probe(self, *, force_at: str | None = None, acceleration_of: str | None = None,
              bounds=None) -> np.ndarray:
        """A linear probe of the state as the exact kernel reads it: coefficients
        ``[x (nc), v (nc), a (nc), φ (groups), u (actuators)]`` over the coordinates, the
        kernel friction groups and the actuators.

        ``force_at=node``: the force the elements exert on ``node`` (as
        :meth:`SimulationResult.transmitted_force`; at ``"ground"`` the load cell);
        ``acceleration_of=node``: that node's acceleration.  ``bounds`` (per friction
        element, default the network's) sets how a group's force is shared.
        """
        from ..network import GROUND as _G

        nc = len(self.coords)
        out = np.zeros(3 * nc + self.n_groups + len(self.actuators))
        index = {n: k for k, n in enumerate(self.coords)}
        if acceleration_of is not None:
            if acceleration_of not in index:
                raise InerterValueError(f"unknown node {acceleration_of!r}.")
            out[2 * nc + index[acceleration_of]] = 1.0
            return out
        node = force_at
        if node != _G and node not in index:
            raise InerterValueError(f"unknown node {node!r}.")
        bounds = self.bounds if bounds is None else np.asarray(bounds, dtype=float)
        gb = self.kernel_bounds(bounds)

        def rel(off, el, w):
            if el.i != _G:
                out[off + index[el.i]] += w
            if el.j != _G:
                out[off + index[el.j]] -= w

        for el in self.network.elements.values():
            sgn = (1.0 if el.j == node else 0.0) - (1.0 if el.i == node else 0.0)
            if sgn == 0.0:
                continue
            if isinstance(el, Spring):
                rel(0, el, sgn * el.k)
            elif isinstance(el, Damper):
                rel(nc, el, sgn * el.c)
            elif isinstance(el, Inerter):
                rel(2 * nc, el, sgn * el.b)
            elif isinstance(el, Friction):
                e = self.friction.index(el.name)
                g = self.group_of[e]
                share = bounds[e] / gb[g] if gb[g] > 0 else 0.0
                out[3 * nc + g] += sgn * self.group_sign[e] * share
            elif isinstance(el, ForceElement):
                out[3 * nc + self.n_groups + self.actuators.index(el.name)] += sgn
        return out

    @property
    def coords(self) -> tuple:
        return self.free + self.driven

    @property
    def n_free(self) -> int:
        return len(self.free)


def _incidence(el, index, n):
    g = np.zeros(n)
    if el.i != GROUND:
        g[index[el.i]] += 1.0
    if el.j != GROUND:
        g[index[el.j]] -= 1.0
    return g


def _check_connected(net: Network) -> None:
    used = {GROUND}
    for el in net.elements.values():
        used.update((el.i, el.j))
    for n in net.nodes:
        if n not in used:
            raise InerterValueError(f"node {n!r} is not connected to any element.")


def compile_network(net: Network) -> CompiledSystem:
    """Check ``net`` and turn it into a :class:`CompiledSystem`.

    Raises
    ------
    InerterValueError
        For a dangling node, or a free node with no inertance path (no mass and no
        inerter linking it to mass, ground or a driven node): its acceleration would
        be undefined.
    """
    if not isinstance(net, Network):
        raise InerterValueError(f"expected a Network, got {type(net).__name__}.")
    key = _content(net)
    held = getattr(net, "_compiled", None)
    if held is not None and _same_content(held[0], key):
        return held[1]
    out = _compile(net)
    net._compiled = (key, out)
    return out


def _content(net: Network) -> tuple:
    """What a network is made of: its (immutable) nodes, elements and signals."""
    return (net.terminals, tuple(net.nodes.items()), tuple(net.elements.items()),
            tuple(net.prescribed.items()), tuple(net.forces.items()))


def _same_content(a: tuple, b: tuple) -> bool:
    """The same names bound to the very same immutable objects (so compiling again would
    give the same system)."""
    if a[0] != b[0]:
        return False
    for xa, xb in zip(a[1:], b[1:]):
        if len(xa) != len(xb):
            return False
        for (ka, va), (kb, vb) in zip(xa, xb):
            if ka != kb or va is not vb:
                return False
    return True


def _compile(net: Network) -> CompiledSystem:
    _check_connected(net)
    free = tuple(net.free_nodes())
    driven = tuple(net.driven_nodes())
    coords = free + driven
    index = {n: k for k, n in enumerate(coords)}
    n = len(coords)
    nf = len(free)
    M = np.zeros((n, n))
    C = np.zeros((n, n))
    K = np.zeros((n, n))
    for name, node in net.nodes.items():
        if name != GROUND:
            M[index[name], index[name]] += node.mass
    for el in net.elements.values():
        g = _incidence(el, index, n)
        if isinstance(el, Inerter):
            M += el.b * np.outer(g, g)
        elif isinstance(el, Damper):
            C += el.c * np.outer(g, g)
        elif isinstance(el, Spring):
            K += el.k * np.outer(g, g)
    fric = net.elements_of(Friction)
    acts = net.elements_of(ForceElement)
    # parallel friction elements (same two nodes) stick and slip together: one kernel
    # element each, else their stick constraints would be redundant
    groups: dict = {}
    group_of = np.zeros(len(fric), dtype=np.int64)
    group_sign = np.ones(len(fric))
    leaders = []
    for e, el in enumerate(fric):
        key = frozenset((el.i, el.j))
        if key not in groups:
            groups[key] = len(leaders)
            leaders.append(el)
        group_of[e] = groups[key]
        group_sign[e] = 1.0 if leaders[groups[key]].i == el.i else -1.0
    G = np.array([_incidence(e, index, n) for e in leaders]).reshape(len(leaders), n).T
    U = np.array([_incidence(e, index, n) for e in acts]).reshape(len(acts), n).T

    Mff = M[:nf, :nf]
    for k, name in enumerate(free):
        if Mff[k, k] <= 0.0:
            raise InerterValueError(
                f"free node {name!r} has no mass and no inerter: give it a mass, connect an "
                "inerter, or drive it."
            )
    try:
        np.linalg.cholesky(Mff)
        Minv = np.linalg.inv(Mff)
    except np.linalg.LinAlgError:
        raise InerterValueError(
            "the free nodes " + ", ".join(repr(f) for f in free) + " have no inertance path "
            "to ground, a mass or a driven node (singular mass matrix)."
        ) from None
    Minv = 0.5 * (Minv + Minv.T)
    Gf, Gp = G[:nf], G[nf:]
    MinvG = Minv @ Gf
    Del = Gf.T @ MinvG
    kin = np.array([1 if np.all(Gf[:, e] == 0) else 0 for e in range(len(leaders))],
                   dtype=np.int64)

    # sources
    tables = []
    off = 0

    def pack(sig):
        nonlocal off
        kind, par, table = sig._kernel()
        par = par.copy()
        if kind in (_k.SRC_SPLINE, _k.SRC_MULTISINE):
            par[0] += off
        if table.size:
            tables.append(table)
            off += table.size
        return kind, par

    src = [pack(net.prescribed[d]) for d in driven]
    fsrc_nodes = list(net.forces)
    fsrc = [pack(net.forces[d]) for d in fsrc_nodes]
    FsF = np.zeros((nf, len(fsrc_nodes)))
    for q, node in enumerate(fsrc_nodes):
        FsF[index[node], q] = 1.0
    table = np.concatenate(tables) if tables else np.zeros(1)

    def c2(a):
        return np.ascontiguousarray(a, dtype=np.float64).reshape(a.shape)

    mats = [None] * _k.N_MATS
    mats[_k.I_MINV] = Minv
    mats[_k.I_CFF] = C[:nf, :nf]
    mats[_k.I_KFF] = K[:nf, :nf]
    mats[_k.I_MFP] = M[:nf, nf:]
    mats[_k.I_CFP] = C[:nf, nf:]
    mats[_k.I_KFP] = K[:nf, nf:]
    mats[_k.I_GF] = Gf
    mats[_k.I_GP] = Gp
    mats[_k.I_UF] = U[:nf]
    mats[_k.I_UP] = U[nf:]
    mats[_k.I_MPF] = M[nf:, :nf]
    mats[_k.I_MPP] = M[nf:, nf:]
    mats[_k.I_CPF] = C[nf:, :nf]
    mats[_k.I_CPP] = C[nf:, nf:]
    mats[_k.I_KPF] = K[nf:, :nf]
    mats[_k.I_KPP] = K[nf:, nf:]
    mats[_k.I_MINVG] = MinvG
    mats[_k.I_DEL] = Del
    mats[_k.I_FSF] = FsF
    mats = tuple(c2(m) for m in mats)
    src_kind = np.array([s[0] for s in src], dtype=np.int64)
    src_par = c2(np.array([s[1] for s in src]).reshape(len(src), _k.N_SRC_PAR))
    fsrc_kind = np.array([s[0] for s in fsrc], dtype=np.int64)
    fsrc_par = c2(np.array([s[1] for s in fsrc]).reshape(len(fsrc), _k.N_SRC_PAR))
    table = c2(table)
    kdata, kindex = _k.pack(mats, src_kind, src_par, fsrc_kind, fsrc_par, table, kin)
    return CompiledSystem(
        network=net,
        free=free,
        driven=driven,
        friction=tuple(e.name for e in fric),
        actuators=tuple(e.name for e in acts),
        mats=mats,
        M=M,
        C=C,
        K=K,
        src_kind=src_kind,
        src_par=src_par,
        fsrc_kind=fsrc_kind,
        fsrc_par=fsrc_par,
        table=table,
        kinematic=kin,
        bounds=np.array([e.bound for e in fric], dtype=float),
        forces=np.array([e.force for e in acts], dtype=float),
        kdata=kdata,
        kindex=kindex,
        group_of=group_of,
        group_sign=group_sign,
    )
