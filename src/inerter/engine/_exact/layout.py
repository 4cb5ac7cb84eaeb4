"""The exact method's state layout and workspace.

Between events every mode of a network is a linear time-invariant ODE.  When all its
sources are constants, sines (``Constant``, ``Sine``, ``MultiSine``) and piecewise cubics
(``Recorded``: roads, records) the forcing is itself the solution of a linear ODE, so the
state augmented with the sources,

    z = [x (nf), v (nf), (sin, cos) of every sine component,
         (s, s', s'', s''') of every recorded signal, 1, bounds (ng), forces (nu)]

obeys ``z' = A_m z`` in mode ``m``.  :class:`Layout` says where each part of ``z`` is;
the *dynamic* part is ``z[:ndyn]`` (x, v, the sines and the recorded signals), the rest
(1, bounds, forces) is constant between events and segments.

A recorded signal is a cubic on each interval between its breakpoints, so there its four
derivatives obey the chain ``(s, s', s'', s''')' = (s', s'', s''', 0)``: exact.  Its
third derivative jumps at a breakpoint, so the method needs every breakpoint on its step
grid (:class:`inerter.engine.solvers.Exact` checks) and sets the four states from the
interval's coefficients at every step start (:func:`set_splines`).  A road or a record
sampled at the output step is on the grid.

:class:`Workspace` holds every array of the method, each with a leading *lane*
dimension (one run per lane: one lane for a single run, ``LANES`` side by side in the
batch kernel) and, for what depends on the mode, a *slot* dimension (the modes already
met, see :mod:`.slots`).  A numba named tuple costs what a plain tuple costs (its fields
are the tuple's members, read by constant index), so the names are free.
"""
from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from .._jit import borrow, njit
from .._layout import (H_NF, H_NFR, H_NFS, H_NP, H_NU, H_OFSPAR, H_OSPAR, H_OTAB, H_XFK,
                       H_XSK, I_GF, I_GP, N_MATS, unpack)
from .._sources import (N_SRC_PAR, SRC_CONSTANT, SRC_MULTISINE, SRC_SINE, SRC_SPLINE,
                        _interval, _spline_piece)

__all__ = ["Layout", "Workspace", "borrowed", "fill_state", "make_layout", "set_splines",
           "set_time", "workspace"]

MAX_CACHED_GROUPS = 5  # 3^5 = 243 mode slots; more friction groups rebuild on each switch
KMAX = 40  # Taylor terms before the interval is halved
N_GL = 4  # (four: powers4 takes the node states four wide)
GL_X = np.array([0.06943184420297371, 0.33000947820757187, 0.6699905217924281,
                 0.9305681557970262])
TAUS = np.append(GL_X, 1.0)  # the nodes, then the whole step
GL_W = np.array([0.17392742256872692, 0.3260725774312731, 0.3260725774312731,
                 0.17392742256872692])
# metrics accumulated over the window of sweep_batch
M_PEAK, M_SQ, M_DISS, M_FA, M_AA, M_DUR = range(6)
N_MET = 6
# quadrature channels: the four energies, then F^2, F a, a^2 of the probes
N_CH = 7
# rows of the scratch (scratch[0], one for all lanes): state, powers (N_GL x N_CH), -,
# polynomial, the candidates' relative velocities at an event (resolve), -, the states
# at the Gauss-Legendre nodes, then the Taylor terms (KMAX + 1, and the largest terms)
S_Z, S_PW, S_CF, S_W, S_NODES, S_T = 0, 1, 3, 4, 6, 6 + N_GL
LANES = 32

#: Where each part of the augmented state ``z`` is (all int):
#: ``nf`` free coordinates, ``npr`` prescribed ones, ``ng`` friction groups, ``nu``
#: controlled forces, ``nfs`` applied-force sources, ``nt`` sine components, ``na`` the
#: length of ``z``; ``i_trig`` the first sine state, ``i_one`` the constant 1, ``i_bound``
#: the first bound, ``i_force`` the first controlled force; ``ndyn`` the dynamic part's
#: length; ``n_slots`` the mode slots kept per lane (1: rebuilt on each switch); ``ns``
#: recorded (piecewise-cubic) signals, ``i_spl`` the first of their four states each.
Layout = namedtuple("Layout", ["nf", "npr", "ng", "nu", "nfs", "nt", "na", "i_trig", "i_one",
                               "i_bound", "i_force", "ndyn", "n_slots", "ns", "i_spl"])

#: The exact method's arrays (``lane`` and ``slot`` leading dimensions as said above):
#:
#: ``layout``       the :class:`Layout`
#: ``mats``         (lane, N_MATS, d, d) the network's matrices ``I_*``, unpacked
#: ``sines``        (lane, nt, 2) angular frequency and phase of each sine component
#: ``sources``      (lane, 3 npr + nfs + 2 ng, na) the sources as rows on ``z``: xp, vp, ap
#:                  of the prescribed coordinates, the applied forces, then each group's
#:                  relative velocity ``w`` (and spare rows)
#: ``slot_code``    (lane, slot) the mode code a slot holds, -1 none
#: ``has_forms``    (lane, slot) 0 until the slot's ``step_forms`` are built, then
#:                  1 + 2 x (bit mask of the channels whose forms are nonzero)
#: ``generator``    (lane, slot, na, na) ``A`` of the mode: ``z' = A z``
#: ``propagator``   (lane, slot, na, na) ``expm(A h)``, one whole step
#: ``step_forms``   (lane, slot, N_CH, na, na) each channel's integral over a whole step
#:                  as a quadratic form of the step's start state
#: ``rows``         (lane, slot, nf + ng + npr + 2 ng + 2, na) linear rows on ``z``: the
#:                  accelerations, the groups' forces, the reactions at the prescribed
#:                  coordinates, the event functions (two per group), the two probes
#: ``h``            the step [s]
#: ``probes``       (lane, 2, 3 nc + ng + nu) the two probes (a force, an acceleration)
#:                  as coefficients over the coordinates' x, v, a, the groups and forces
#: ``scratch``      (1, rows S_*, width) work rows of the event path, shared by the lanes
#: ``power_forms``  (lane, slot, N_CH, na, na) each channel's power as a quadratic form
#: ``node_prop``    (lane, slot, N_GL, na, na) ``expm(A c_i h)`` at the Gauss-Legendre
#:                  nodes of a step
#: ``splines``      (lane, ns, 3) each recorded signal's breakpoints' offset in ``packed``,
#:                  its number of intervals and its breakpoints' mean rate [1/s]
#: ``packed``       (lane, n) each lane's packed data (the recorded signals' tables)
Workspace = namedtuple("Workspace", ["layout", "mats", "sines", "sources", "slot_code",
                                     "has_forms", "generator", "propagator", "step_forms",
                                     "rows", "h", "probes", "scratch", "power_forms",
                                     "node_prop", "splines", "packed"])


@njit(linked=True)
def n_trig(P, IX):
    """Number of sine components over the prescribed and force sources."""
    n = 0
    for p in range(IX[H_NP] + IX[H_NFS]):
        if p < IX[H_NP]:
            kind = IX[IX[H_XSK] + p]
            po = IX[H_OSPAR] + N_SRC_PAR * p
        else:
            kind = IX[IX[H_XFK] + p - IX[H_NP]]
            po = IX[H_OFSPAR] + N_SRC_PAR * (p - IX[H_NP])
        if kind == SRC_SINE:
            n += 1
        elif kind == SRC_MULTISINE:
            n += int(P[po + 1])
    return n


@njit(linked=True)
def n_spline(IX):
    """Number of recorded (piecewise-cubic) signals over the prescribed and force sources."""
    n = 0
    for p in range(IX[H_NP] + IX[H_NFS]):
        kind = IX[IX[H_XSK] + p] if p < IX[H_NP] else IX[IX[H_XFK] + p - IX[H_NP]]
        if kind == SRC_SPLINE:
            n += 1
    return n


@njit
def make_layout(P, IX, ng):
    """The augmented-state :class:`Layout` of a run (``ng`` kernel friction groups)."""
    nf = IX[H_NF]
    nt = n_trig(P, IX)
    ns = n_spline(IX)
    i_one = 2 * nf + 2 * nt + 4 * ns
    nmc = 1
    if ng <= MAX_CACHED_GROUPS:
        for _ in range(ng):
            nmc *= 3
    return Layout(nf, IX[H_NP], ng, IX[H_NU], IX[H_NFS], nt, i_one + 1 + ng + IX[H_NU],
                  2 * nf, i_one, i_one + 1, i_one + 1 + ng, i_one, nmc, ns, 2 * nf + 2 * nt)


@njit(linked=True)
def source_rows(P, IX, lay, sines, splines, XP, VP, AP, FS):
    """Rows of the sources on the augmented state, the sine components
    (sines[k] = angular frequency, phase) and the recorded signals (splines[b] = offset
    of the breakpoints in ``P``, intervals, mean rate)."""
    npr = lay.npr
    nfs = lay.nfs
    iT = lay.i_trig
    i1 = lay.i_one
    k = 0
    b = 0
    for p in range(npr + nfs):
        if p < npr:
            kind = IX[IX[H_XSK] + p]
            po = IX[H_OSPAR] + N_SRC_PAR * p
        else:
            kind = IX[IX[H_XFK] + p - npr]
            po = IX[H_OFSPAR] + N_SRC_PAR * (p - npr)
        if kind == SRC_SPLINE:
            splines[b, 0] = IX[H_OTAB] + P[po]
            splines[b, 1] = P[po + 1]
            splines[b, 2] = P[po + 2]
            js = lay.i_spl + 4 * b
            if p < npr:
                XP[p, js] = 1.0
                VP[p, js + 1] = 1.0
                AP[p, js + 2] = 1.0
            else:
                FS[p - npr, js] = 1.0
            b += 1
            continue
        if kind == SRC_CONSTANT:
            off = P[po]
            ncomp = 0
        elif kind == SRC_SINE:
            off = P[po + 3]
            ncomp = 1
        else:
            off = P[po + 3]
            ncomp = int(P[po + 1])
        if p < npr:
            XP[p, i1] = off
        else:
            FS[p - npr, i1] = off
        for m in range(ncomp):
            if kind == SRC_SINE:
                amp = P[po]
                om = P[po + 1]
                ph = P[po + 2]
            else:
                to = IX[H_OTAB] + int(P[po]) + 3 * m
                amp = P[to]
                om = P[to + 1]
                ph = P[to + 2]
            sines[k, 0] = om
            sines[k, 1] = ph
            js = iT + 2 * k
            if p < npr:
                XP[p, js] = amp
                VP[p, js + 1] = amp * om
                AP[p, js] = -amp * om * om
            else:
                FS[p - npr, js] = amp
            k += 1


@njit(linked=True)
def borrowed(ws):
    """The workspace as views that hold no reference (:func:`~._jit.borrow`); the caller
    keeps ``ws`` alive.  The event path hands the workspace to its helpers, and numba
    counts a tuple argument array by array: once a third of the batch kernel's time."""
    return Workspace(ws.layout, borrow(ws.mats), borrow(ws.sines), borrow(ws.sources),
                     borrow(ws.slot_code), borrow(ws.has_forms), borrow(ws.generator),
                     borrow(ws.propagator), borrow(ws.step_forms), borrow(ws.rows), ws.h,
                     borrow(ws.probes), borrow(ws.scratch), borrow(ws.power_forms),
                     borrow(ws.node_prop), borrow(ws.splines), borrow(ws.packed))


@njit
def workspace(P2, IX2, ng, h, probes):
    """The :class:`Workspace` of ``P2.shape[0]`` lanes (one run each) of one network
    structure (its slots not yet built).

    ``probes[l]``: two linear probes (a measured force and a reference acceleration) as
    coefficient vectors ``[x (nc), v (nc), a (nc), φ (ng), u (nu)]`` over the coordinates
    (free then driven), friction groups and actuators; ``h`` the step.
    """
    nl = P2.shape[0]
    lay = make_layout(P2[0], IX2[0], ng)
    nf = lay.nf
    npr = lay.npr
    nfr = IX2[0][H_NFR]
    nu = lay.nu
    nfs = lay.nfs
    na = lay.na
    nt = lay.nt
    nmc = lay.n_slots
    d = max(max(max(nf, npr), max(nfr, nu)), max(nfs, 1))
    mats = np.zeros((nl, N_MATS, d, d))
    sines = np.zeros((nl, max(nt, 1), 2))
    splines = np.zeros((nl, max(lay.ns, 1), 3))
    sources = np.zeros((nl, 3 * npr + nfs + 2 * ng, na))  # XP, VP, AP, FS, W rows, spare
    slot_code = np.full((nl, nmc), -1, dtype=np.int64)  # code held in a slot, -1 none
    has_forms = np.zeros((nl, nmc), dtype=np.int64)
    generator = np.zeros((nl, nmc, na, na))
    propagator = np.zeros((nl, nmc, na, na))
    step_forms = np.zeros((nl, nmc, N_CH, na, na))  # per-step quadratic forms of the channels
    rows = np.zeros((nl, nmc, nf + ng + npr + 2 * ng + 2, na))  # acc, phi, fp, ev, probes
    # one scratch for every lane: the event path takes one lane at a time, and the
    # block's lanes sharing it keep it in cache (one per lane was 16 KB a lane, cold)
    scratch = np.zeros((1, S_T + KMAX + 2, max(max(na, KMAX + 1), max(npr, N_GL * N_CH))))
    for l in range(nl):
        unpack(P2[l], IX2[l], mats[l])
        XP = sources[l, 0:npr]
        VP = sources[l, npr:2 * npr]
        AP = sources[l, 2 * npr:3 * npr]
        FS = sources[l, 3 * npr:3 * npr + nfs]
        source_rows(P2[l], IX2[l], lay, sines[l], splines[l], XP, VP, AP, FS)
        WR = sources[l, 3 * npr + nfs:3 * npr + nfs + ng]
        for e in range(ng):
            for i in range(nf):
                WR[e, nf + i] = mats[l, I_GF, i, e]
            for p in range(npr):
                for c in range(na):
                    WR[e, c] += mats[l, I_GP, p, e] * VP[p, c]
    power_forms = np.zeros((nl, nmc, N_CH, na, na))  # the channels' powers as quadratic forms
    node_prop = np.zeros((nl, nmc, N_GL, na, na))  # expm(A c_i h) at the Gauss-Legendre nodes
    return Workspace(lay, mats, sines, sources, slot_code, has_forms, generator, propagator,
                     step_forms, rows, np.float64(h), probes.copy(), scratch, power_forms,
                     node_prop, splines, P2)


@njit(inline="always")
def set_time(l, z, t, ws):
    """The sine and recorded-signal states of ``z`` at time ``t``, the start of a step
    (exact)."""
    lay = ws.layout
    sines = ws.sines
    iT = lay.i_trig
    for k in range(lay.nt):
        arg = sines[l, k, 0] * t + sines[l, k, 1]
        z[iT + 2 * k] = math.sin(arg)
        z[iT + 2 * k + 1] = math.cos(arg)
    if lay.ns > 0:
        set_splines(l, z, t, lay, ws.splines, ws.packed, ws.h)


@njit(linked=True)
def set_splines(l, z, t, lay, splines, packed, h):
    """The four states (value and three derivatives) of every recorded signal at ``t``,
    the start of a step of length ``h``, on the cubic of the interval that holds the step
    (the one that holds its midpoint: the breakpoints are step boundaries).  Before the
    first breakpoint and after the last the signal holds its end value, as
    :mod:`.._sources` evaluates it."""
    P = packed[l]
    for b in range(lay.ns):
        off = int(splines[l, b, 0])
        n = int(splines[l, b, 1])
        j = lay.i_spl + 4 * b
        tm = t + 0.5 * h
        hold = tm <= P[off] or tm >= P[off + n]
        if tm <= P[off]:
            lo = 0
            d = 0.0
        elif tm >= P[off + n]:
            lo = n - 1
            d = P[off + n] - P[off + n - 1]
        else:
            lo = _interval(P, off, n, tm, splines[l, b, 2])
            d = t - P[off + lo]
        c3, c2, c1, c0 = _spline_piece(P, off, n, lo)
        z[j] = ((c3 * d + c2) * d + c1) * d + c0
        if hold:
            z[j + 1] = 0.0
            z[j + 2] = 0.0
            z[j + 3] = 0.0
        else:
            z[j + 1] = (3.0 * c3 * d + 2.0 * c2) * d + c1
            z[j + 2] = 6.0 * c3 * d + 2.0 * c2
            z[j + 3] = 6.0 * c3


@njit(linked=True)
def fill_state(l, z, y, bounds, uforce, t, ws):
    """The augmented state at time ``t`` from the engine's state ``y`` (x, v), the bounds
    and the controlled forces."""
    lay = ws.layout
    for c in range(z.shape[0]):
        z[c] = 0.0
    for j in range(2 * lay.nf):
        z[j] = y[j]
    z[lay.i_one] = 1.0
    for e in range(lay.ng):
        z[lay.i_bound + e] = bounds[e]
    for j in range(lay.nu):
        z[lay.i_force + j] = uforce[j]
    set_time(l, z, t, ws)
