"""Compiled core: exact stick-slip integration of a compiled mechanical network.

Everything here is a plain function on flat float64 arrays so that numba can compile
it (``cache=True``) and so that the same source runs as Python when the JIT is off
(see :mod:`inerter.engine._jit`).

The system (free coordinates ``x``, prescribed coordinates ``xp(t)``) is::

    M x'' + C x' + K x = Fext(t) - Mfp ap - Cfp vp - Kfp xp - Gf phi - Uf u

where ``phi`` are the forces of the friction (Coulomb / MR) elements and ``u`` those of
the controlled-force elements.  A friction element ``e`` has relative velocity
``w_e = Gf[:, e] . v + Gp[:, e] . vp`` and force ``phi_e`` in ``F_e * Sign(w_e)``
(set-valued at ``w_e = 0``).  Its mode is ``+1``/``-1`` (slipping with that sign) or
``0`` (sticking, ``w_e = 0`` held as a constraint and ``phi_e`` solved from it).

Between events every mode is a smooth linear ODE, integrated with a fixed-step
explicit Runge-Kutta method (DOP853's 8th-order tableau by default).  Events (a
slipping element's relative velocity reaching zero, a sticking element's force
reaching its bound) are located to round-off by a safeguarded Illinois iteration on
true partial steps; at each event the new modes solve the box-constrained
complementarity problem of Coulomb friction exactly (Filippov sense) by enumeration,
which is unique when the Delassus matrix ``Gf' M^-1 Gf`` is positive definite.

Energy bookkeeping rides along as four quadrature states integrated with the same
tableau: work dissipated in dampers, dissipated in friction, absorbed by controlled
forces, and the work put in by the sources.

Data layout (what :func:`pack` builds from a compiled system)
-------------------------------------------------------------
The constant data of a network are two flat arrays:

* ``P`` (float64): the 19 matrices ``I_*`` flattened row-major, one after another,
  then the source parameters (``npr x N_SRC_PAR``), the applied-force source
  parameters (``nfs x N_SRC_PAR``) and last the sources' shared table (so that runs of
  a batch with tables of different lengths can be zero-padded at the end).
* ``IX`` (int64): a header of ``N_HEAD`` entries (sizes ``H_NF .. H_NFS``, offsets
  into ``P`` ``H_OSPAR .. H_OTAB`` and ``H_OMAT + I_*``, offsets into ``IX`` of the
  source kinds, force-source kinds and kinematic flags ``H_XSK .. H_XKIN``, and per
  matrix a flag ``H_NZ + I_*`` that is 0 where the matrix is structurally zero, so
  that its terms are skipped: they would only add exact zeros), followed by those
  integer vectors.

How it is fast
--------------
The arithmetic is that of the straightforward formulation, operation by operation
(results are bitwise those of evaluating the dense formulas at every stage; this
matters: stick/slip decisions at an event can hinge on the last bit).  The speed
comes from the structure:

* one worker, ``_advance``, evaluates every right-hand side.  It runs whole steps
  and the event location itself and returns to ``run_segment`` only at events, so the
  hot loop calls no function and creates no array (in numba each array passed to a
  function, or bound to a new name inside an inlined one, costs an atomic reference
  count increment and decrement);
* its work arrays are small multi-dimensional arrays indexed by loop variables (a
  computed signed index costs numba's negative-index wraparound on every access;
  the tableau's nonzero pattern is kept as uint64, which has none);
* the right-hand side at the current state (slot IW_SC) is kept: after a step without
  event it is the one at that step's end, which gives Runge-Kutta stage 0 of the next
  step, what is recorded, and the event function at the step start, so no evaluation
  is repeated; the sources of all stage times of a step are evaluated first, and
  stages at bitwise equal times share one evaluation;
* within a step the dependency chain from stage to stage (stage state, forces,
  accelerations) is computed apart from the power terms, which are only computed
  where they are used (stages with B != 0, the step end, a refilled start);
* ``_advance`` takes its scalar arguments in the work arrays, so that numba compiles
  it once rather than once per literal argument, and ``run_batch`` calls
  ``run_segment`` with the very types of a single run.
"""
from __future__ import annotations

import math

import numpy as np

from ._jit import njit, prange

# ---------------------------------------------------------------------------
# status codes (failures are data in a batch)
STATUS_OK = 0
STATUS_ZENO = 1  # too many events inside one step
STATUS_LCP = 2  # no consistent stick/slip assignment found (degenerate network)
STATUS_NONFINITE = 3  # the state became NaN or infinite

N_ENERGY = 4  # damping, friction, actuators, input work
MAX_EVENTS_PER_STEP = 64
MAX_ROOT_ITER = 80

# source kinds (prescribed displacements and applied forces share them)
SRC_CONSTANT = 0
SRC_SINE = 1
SRC_SPLINE = 2
SRC_RAMP = 3
SRC_MULTISINE = 4
N_SRC_PAR = 8

# indices into the matrix tuple (``CompiledSystem.mats``) and of the packed matrices
I_MINV, I_CFF, I_KFF, I_MFP, I_CFP, I_KFP, I_GF, I_GP, I_UF, I_UP = range(10)
I_MPF, I_MPP, I_CPF, I_CPP, I_KPF, I_KPP, I_MINVG, I_DEL, I_FSF = range(10, 19)
N_MATS = 19

# header of the packed index array ``IX``
H_NF = 0  # free coordinates
H_NP = 1  # prescribed coordinates (displacement sources)
H_NFR = 2  # friction elements
H_NU = 3  # controlled-force elements
H_NFS = 4  # applied-force sources
H_OSPAR = 5  # P offset of the source parameters
H_OFSPAR = 6  # P offset of the applied-force source parameters
H_OTAB = 7  # P offset of the table
H_XSK = 8  # IX offset of the source kinds
H_XFK = 9  # IX offset of the applied-force source kinds
H_XKIN = 10  # IX offset of the kinematic flags of the friction elements
H_OMAT = 11  # P offsets of the matrices: IX[H_OMAT + I_*]
H_NZ = H_OMAT + N_MATS  # structurally nonzero flags: IX[H_NZ + I_*]
N_HEAD = H_NZ + N_MATS


def pack(mats, src_kind, src_par, fsrc_kind, fsrc_par, table, kinematic):
    """The flat ``(P, IX)`` form of a compiled system (plain Python, see the module
    docstring for the layout)."""
    mats = [np.asarray(m, dtype=np.float64) for m in mats]
    src_kind = np.asarray(src_kind, dtype=np.int64).ravel()
    fsrc_kind = np.asarray(fsrc_kind, dtype=np.int64).ravel()
    kinematic = np.asarray(kinematic, dtype=np.int64).ravel()
    src_par = np.asarray(src_par, dtype=np.float64).ravel()
    fsrc_par = np.asarray(fsrc_par, dtype=np.float64).ravel()
    table = np.asarray(table, dtype=np.float64).ravel()
    nf = mats[I_MINV].shape[0]
    npr, nfs, nfr = src_kind.size, fsrc_kind.size, kinematic.size
    sizes = [m.size for m in mats]
    offs = np.cumsum([0] + sizes)
    nmat = int(offs[-1])
    P = np.empty(nmat + src_par.size + fsrc_par.size + table.size)
    for k, m in enumerate(mats):
        P[offs[k]:offs[k + 1]] = m.ravel()
    o = nmat
    P[o:o + src_par.size] = src_par
    o += src_par.size
    P[o:o + fsrc_par.size] = fsrc_par
    o += fsrc_par.size
    P[o:] = table
    IX = np.empty(N_HEAD + npr + nfs + nfr, dtype=np.int64)
    IX[H_NF], IX[H_NP], IX[H_NFR] = nf, npr, nfr
    IX[H_NU], IX[H_NFS] = mats[I_UF].shape[1], nfs
    IX[H_OSPAR] = nmat
    IX[H_OFSPAR] = nmat + src_par.size
    IX[H_OTAB] = nmat + src_par.size + fsrc_par.size
    IX[H_XSK] = N_HEAD
    IX[H_XFK] = N_HEAD + npr
    IX[H_XKIN] = N_HEAD + npr + nfs
    IX[H_OMAT:H_OMAT + N_MATS] = offs[:-1]
    IX[H_NZ:H_NZ + N_MATS] = [1 if m.any() else 0 for m in mats]
    IX[N_HEAD:N_HEAD + npr] = src_kind
    IX[N_HEAD + npr:N_HEAD + npr + nfs] = fsrc_kind
    IX[N_HEAD + npr + nfs:] = kinematic
    return P, IX


# ---------------------------------------------------------------------------
# sources
@njit(inline="always")
def _src_simple(kind, p0, p1, p2, p3, t):
    """Constant, sine and ramp sources from their first four parameters (scalars only,
    so that it inlines into hot loops at no cost)."""
    if kind == SRC_SINE:
        amp = p0
        om = p1
        arg = om * t + p2
        s = math.sin(arg)
        c = math.cos(arg)
        return p3 + amp * s, amp * om * c, -amp * om * om * s
    if kind == SRC_RAMP:
        # x = x0 + v0 (t - t0) + a0 (t - t0)^2 / 2 for t >= t0 (x0 before)
        dt = t - p3
        if dt <= 0.0:
            return p0, 0.0, 0.0
        return p0 + p1 * dt + 0.5 * p2 * dt * dt, p1 + p2 * dt, p2
    # SRC_CONSTANT
    return p0, 0.0, 0.0


@njit
def _src_eval(kind, par, po, table, to, t):
    """Displacement, velocity and acceleration of the source with parameters
    ``par[po: po + N_SRC_PAR]`` (table offsets relative to ``table[to:]``) at ``t``."""
    if kind != SRC_MULTISINE and kind != SRC_SPLINE:
        return _src_simple(kind, par[po], par[po + 1], par[po + 2], par[po + 3], t)
    if kind == SRC_MULTISINE:
        off = to + int(par[po])
        n = int(par[po + 1])
        x = par[po + 3]
        v = 0.0
        a = 0.0
        for k in range(n):
            amp = table[off + 3 * k]
            om = table[off + 3 * k + 1]
            arg = om * t + table[off + 3 * k + 2]
            s = math.sin(arg)
            x += amp * s
            v += amp * om * math.cos(arg)
            a -= amp * om * om * s
        return x, v, a
    # SRC_SPLINE: piecewise cubic; table[off: off+n+1] breakpoints, then 4*n coefficients
    off = to + int(par[po])
    n = int(par[po + 1])
    tb0 = table[off]
    tbn = table[off + n]
    tt = t
    hold = False
    if tt <= tb0:
        tt = tb0
        hold = t < tb0
    elif tt >= tbn:
        tt = tbn
        hold = t > tbn
    lo = 0
    hi = n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if table[off + mid] <= tt:
            lo = mid
        else:
            hi = mid
    d = tt - table[off + lo]
    cbase = off + n + 1
    c3 = table[cbase + lo]
    c2 = table[cbase + n + lo]
    c1 = table[cbase + 2 * n + lo]
    c0 = table[cbase + 3 * n + lo]
    x = ((c3 * d + c2) * d + c1) * d + c0
    if hold:
        return x, 0.0, 0.0
    v = (3.0 * c3 * d + 2.0 * c2) * d + c1
    a = 6.0 * c3 * d + 2.0 * c2
    return x, v, a


@njit
def source_eval(kind, par, table, t):
    """Displacement, velocity and acceleration of one source at time ``t``
    (``par``: its ``N_SRC_PAR`` parameters, ``table``: its table)."""
    return _src_eval(kind, par, 0, table, 0, t)


@njit
def small_inverse(A, n, out):
    """Gauss-Jordan inverse of the leading ``n x n`` block of ``A`` into ``out``.

    Returns False when the block is singular (to round-off).
    """
    W = np.zeros((n, 2 * n))
    scale = 0.0
    for i in range(n):
        for j in range(n):
            W[i, j] = A[i, j]
            scale = max(scale, abs(A[i, j]))
        W[i, n + i] = 1.0
    if scale == 0.0:
        return n == 0
    for col in range(n):
        piv = col
        best = abs(W[col, col])
        for r in range(col + 1, n):
            if abs(W[r, col]) > best:
                best = abs(W[r, col])
                piv = r
        if best <= 1e-13 * scale:
            return False
        if piv != col:
            for j in range(2 * n):
                tmp = W[col, j]
                W[col, j] = W[piv, j]
                W[piv, j] = tmp
        inv = 1.0 / W[col, col]
        for j in range(2 * n):
            W[col, j] *= inv
        for r in range(n):
            if r != col:
                fac = W[r, col]
                if fac != 0.0:
                    for j in range(2 * n):
                        W[r, j] -= fac * W[col, j]
    for i in range(n):
        for j in range(n):
            out[i, j] = W[i, n + j]
    return True


# ---------------------------------------------------------------------------
# work arrays of one run
#
# Small multi-dimensional arrays, indexed by loop variables (no index arithmetic in the
# hot loops); d = max(nf, npr, nfr, nu, nfs, 1), ns + 2 slots: slots 0 .. ns-1 are the
# Runge-Kutta stages, slots ns and ns + 1 hold the right-hand side at the current
# state (IW_SC) and at the end of the step being taken (IW_SE):
#   MT (N_MATS + 1, d, d)   the matrices I_* (zero-padded), then the inverse Delassus
#                           matrix of the sticking set
#   SR (ns + 2, 4, d)       per slot the sources: xp, vp, ap, applied forces
#   ZS (ns + 2, 2, d)       per slot the state: x, v
#   QS (ns + 2, 4, d)       per slot accelerations, friction forces, generalised forces r,
#                           sticking right-hand sides
#   KK (ns + 2, ny)         per slot the derivative
#   YB (4, ny)              the state y, step end, trial end, bracket end
#   TB (ns + 2, ns)         the tableau: A, then B, then C
#   IU (ns, ns + 1) uint64  the nonzero columns of each row of A, their count last
# IW (int64): the header IW_*, then the modes (nfr), the sticking set (nfr) and per
# stage 1 when its power terms are used (B != 0) (ns).  W (float64): the header W_*,
# then the bounds (nfr) and the controlled forces (nu).
IW_NS = 0
IW_SC = 1
IW_SE = 2
IW_HAVE = 3  # slot IW_SC holds the right-hand side at (W_THAVE, y)
IW_NSTICK = 4  # size of the sticking set
IW_SFIRST = 5  # 1 when stage 0 is the right-hand side at the step start (C[0] == 0)
IW_JOB = 6  # the arguments of _advance (passed here, so that it has one signature)
IW_ILO = 7
IW_IHI = 8
IW_NSUB = 9
N_IWHEAD = 10
W_THAVE = 0
W_GHAVE = 1  # event function at (W_THAVE, y)
W_TC = 2  # an event located: start time of the partial step, its size, bracket, end time
W_HH = 3
W_HI = 4
W_TEND = 5
W_TSTART = 6  # arguments of _advance
W_H = 7
W_TCIN = 8
W_TENDIN = 9
N_WHEAD = 10
I_WS = N_MATS  # the inverse Delassus matrix of the sticking set in MT


@njit
def _offsets(IX, ns):
    """Offsets of the modes, sticking set and stage flags in IW, of the bounds and
    controlled forces in W, and the sizes of IW and W."""
    nfr = IX[H_NFR]
    iMODE = N_IWHEAD
    iS = iMODE + nfr
    iFULL = iS + nfr
    oBND = N_WHEAD
    oUF = oBND + nfr
    return iMODE, iS, iFULL, iFULL + ns, oBND, oUF, oUF + IX[H_NU]


# ---------------------------------------------------------------------------
# integration
JOB_RUN = 0  # whole steps i_lo .. i_hi-1 until one has an event
JOB_STEP = 1  # the rest of a step, from (tc, y) to t_end
JOB_REFILL = 2  # the right-hand side at (tc, y) into slot IW_SC
FLAG_DONE = 0
FLAG_EVENT = 1  # an event located (W_TC, W_HH, W_HI, W_TEND; bracket end in YB[3])
FLAG_STOP = 2  # the state became non-finite
_PH_STEP = 0
_PH_ROOT = 1
_PH_REFILL = 2


@njit
def _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, out_x, out_v, out_a, out_phi,
             out_mode, out_energy, counters):
    """The one place where right-hand sides are evaluated; the hot loop calls nothing
    and creates no array (which would cost reference counting).

    Its scalar arguments ``job``, ``i_lo``, ``i_hi``, ``n_sub`` (IW_JOB ..) and ``t_start``,
    ``h``, ``tc``, ``t_end`` (W_TSTART ..) are passed in the work arrays, so that numba
    compiles it once (not once per literal argument).

    ``JOB_RUN``: steps ``i_lo .. i_hi-1`` (times ``t_start + i*h``), recording every
    ``n_sub``-th step start, until a step has an event, which it then locates.  Returns
    ``(FLAG_DONE, i_hi)``, ``(FLAG_EVENT, i)`` (event in step ``i``) or
    ``(FLAG_STOP, i)``.  ``JOB_STEP``: the rest of a step from ``(tc, y)`` to ``t_end``;
    returns ``FLAG_DONE`` (taken) or ``FLAG_EVENT``.  ``JOB_REFILL``: the right-hand side
    at ``(tc, y)`` into slot IW_SC.

    A step is explicit Runge-Kutta with the tableau in TB; stage 0 is slot IW_SC when
    C[0] == 0 (the right-hand side at the step start, known from the end of the
    previous step).  A step whose end has a negative event function is not taken: the
    first zero in (0, hh] is located by a safeguarded Illinois iteration on true
    partial steps, and the caller resolves the modes at the end of the bracket
    (W_TC + W_HI, state YB[3]).  The event function is the smallest over the friction
    elements of ``s * w`` (slipping), ``F - |phi|`` (sticking) and ``-|w|`` (a kinematic
    element at rest).

    The right-hand side is the dense formulas term by term in their original order;
    terms of structurally zero matrices are skipped (they would add exact zeros).  The
    sources of a pass are evaluated for all its times first (bitwise equal consecutive
    times share one evaluation); the dependency chain from stage to stage (stage state,
    forces, accelerations) is computed before, and apart from, the power terms, which
    only stages with B != 0, the step end and a refilled start need.
    """
    job = IW[IW_JOB]
    i_lo = IW[IW_ILO]
    i_hi = IW[IW_IHI]
    n_sub = IW[IW_NSUB]
    t_start = W[W_TSTART]
    h = W[W_H]
    tc = W[W_TCIN]
    t_end = W[W_TENDIN]
    ns = IW[IW_NS]
    nf = IX[H_NF]
    npr = IX[H_NP]
    nfr = IX[H_NFR]
    nu = IX[H_NU]
    nfs = IX[H_NFS]
    ny = 2 * nf + N_ENERGY
    iMODE, iS, iFULL, _, oBND, oUF, _ = _offsets(IX, ns)
    s_first = IW[IW_SFIRST]
    ospar = IX[H_OSPAR]
    ofspar = IX[H_OFSPAR]
    otab = IX[H_OTAB]
    xsk = IX[H_XSK]
    xfk = IX[H_XFK]
    xkin = IX[H_XKIN]
    zCff = IX[H_NZ + I_CFF] != 0
    zKff = IX[H_NZ + I_KFF] != 0
    zMfp = IX[H_NZ + I_MFP] != 0
    zCfp = IX[H_NZ + I_CFP] != 0
    zKfp = IX[H_NZ + I_KFP] != 0
    zMpf = IX[H_NZ + I_MPF] != 0
    zMpp = IX[H_NZ + I_MPP] != 0
    zCpf = IX[H_NZ + I_CPF] != 0
    zCpp = IX[H_NZ + I_CPP] != 0
    zKpf = IX[H_NZ + I_KPF] != 0
    zKpp = IX[H_NZ + I_KPP] != 0
    nS = IW[IW_NSTICK]
    wA = IU.shape[1] - 1
    rB = ns  # rows of B and C in TB
    rC = ns + 1
    phase = _PH_REFILL if job == JOB_REFILL else _PH_STEP
    i = i_lo
    if job == JOB_RUN and i >= i_hi:
        return FLAG_DONE, i_hi
    # state of the event location
    rt_tc = 0.0
    rt_hh = 0.0
    rt_tend = 0.0
    lo = 0.0
    hi = 0.0
    glo = 0.0
    ghi = 0.0
    tau = 0.0
    side = 0
    it = 0
    while True:
        sc = IW[IW_SC]
        se = IW[IW_SE]
        # --- what this pass evaluates: slot sc at (t0, y) when `refill`; the stages
        # s_first .. ns-1 and slot se at (t1, end state YB[yr1]) when `step`
        if phase == _PH_STEP:
            if job == JOB_RUN:
                t0 = t_start + i * h
                t1 = t_start + (i + 1) * h
            else:
                t0 = tc
                t1 = t_end
            hs = t1 - t0
            yr1 = 1
            refill = not (IW[IW_HAVE] == 1 and W[W_THAVE] == t0)
            step = True
        elif phase == _PH_ROOT:
            t0 = rt_tc
            t1 = rt_tc + tau
            hs = tau
            yr1 = 2
            refill = False
            step = True
        else:
            t0 = tc
            t1 = tc
            hs = 0.0
            yr1 = 0
            refill = True
            step = False
        sg0 = -1 if refill else s_first
        sg1 = ns if step else -1
        # --- sources at all evaluation times
        tprev = 0.0
        sprev = 0
        sg = sg0
        while sg <= sg1:
            if sg < 0:
                sl = sc
                ts = t0
            elif sg < ns:
                sl = sg
                ts = t0 + TB[rC, sg] * hs
            else:
                sl = se
                ts = t1
            if sg > sg0 and ts == tprev:
                for c in range(4):
                    for p in range(SR.shape[2]):
                        SR[sl, c, p] = SR[sprev, c, p]
            else:
                for p in range(npr):
                    kind = IX[xsk + p]
                    po = ospar + N_SRC_PAR * p
                    if kind == SRC_MULTISINE or kind == SRC_SPLINE:
                        x, v, a = _src_eval(kind, P, po, P, otab, ts)
                    else:
                        x, v, a = _src_simple(kind, P[po], P[po + 1], P[po + 2], P[po + 3],
                                              ts)
                    SR[sl, 0, p] = x
                    SR[sl, 1, p] = v
                    SR[sl, 2, p] = a
                for q in range(nfs):
                    kind = IX[xfk + q]
                    po = ofspar + N_SRC_PAR * q
                    if kind == SRC_MULTISINE or kind == SRC_SPLINE:
                        x, v, a = _src_eval(kind, P, po, P, otab, ts)
                    else:
                        x, v, a = _src_simple(kind, P[po], P[po + 1], P[po + 2], P[po + 3],
                                              ts)
                    SR[sl, 3, q] = x
            tprev = ts
            sprev = sl
            sg += 1
            if sg == 0 and s_first == 1:
                sg = 1
        # --- the dependency chain: stage states, forces, accelerations
        sg = sg0
        while sg <= sg1:
            if sg == 1 and s_first == 1:
                # stage 0 is the right-hand side at the step start
                for j in range(ny):
                    KK[0, j] = KK[sc, j]
            if sg < 0:
                sl = sc
                for j in range(nf):
                    ZS[sl, 0, j] = YB[0, j]
                    ZS[sl, 1, j] = YB[0, nf + j]
            elif sg < ns:
                # stage state (the energy states are not read by the right-hand side)
                sl = sg
                cnt = IU[sg, wA]
                for j in range(2 * nf):
                    s = YB[0, j]
                    for k in range(cnt):
                        m = IU[sg, k]
                        s += hs * TB[sg, m] * KK[m, j]
                    if j < nf:
                        ZS[sl, 0, j] = s
                    else:
                        ZS[sl, 1, j - nf] = s
            else:
                sl = se
                for j in range(2 * nf):
                    s = 0.0
                    for m in range(ns):
                        s += TB[rB, m] * KK[m, j]
                    zj = YB[0, j] + hs * s
                    YB[yr1, j] = zj
                    if j < nf:
                        ZS[sl, 0, j] = zj
                    else:
                        ZS[sl, 1, j - nf] = zj
            # r = -(Cff v + Kff x) - (Mfp ap + Cfp vp + Kfp xp) - Uf u
            for i_ in range(nf):
                s = 0.0
                if zCff or zKff:
                    for j in range(nf):
                        q = 0.0
                        if zCff:
                            q = MT[I_CFF, i_, j] * ZS[sl, 1, j]
                        if zKff:
                            q = q + MT[I_KFF, i_, j] * ZS[sl, 0, j]
                        s -= q
                if zMfp or zCfp or zKfp:
                    for p in range(npr):
                        q = 0.0
                        if zMfp:
                            q = MT[I_MFP, i_, p] * SR[sl, 2, p]
                        if zCfp:
                            q = q + MT[I_CFP, i_, p] * SR[sl, 1, p]
                        if zKfp:
                            q = q + MT[I_KFP, i_, p] * SR[sl, 0, p]
                        s -= q
                for j in range(nu):
                    s -= MT[I_UF, i_, j] * W[oUF + j]
                QS[sl, 2, i_] = s
            # applied forces
            for q in range(nfs):
                fq = SR[sl, 3, q]
                for i_ in range(nf):
                    c = MT[I_FSF, i_, q]
                    if c != 0.0:
                        QS[sl, 2, i_] += c * fq
            # slipping (and kinematic) friction forces
            for e in range(nfr):
                me = IW[iMODE + e]
                f = 0.0
                if me != 0:
                    f = me * W[oBND + e]
                QS[sl, 1, e] = f
                if me != 0 and IX[xkin + e] == 0:
                    for i_ in range(nf):
                        QS[sl, 2, i_] -= MT[I_GF, i_, e] * f
            # sticking forces from the constraints w_S' = 0
            if nS > 0:
                for k in range(nS):
                    e = IW[iS + k]
                    s = 0.0
                    for i_ in range(nf):
                        s += MT[I_MINVG, i_, e] * QS[sl, 2, i_]
                    for p in range(npr):
                        s += MT[I_GP, p, e] * SR[sl, 2, p]
                    QS[sl, 3, k] = s
                for k in range(nS):
                    s = 0.0
                    for m in range(nS):
                        s += MT[I_WS, k, m] * QS[sl, 3, m]
                    QS[sl, 1, IW[iS + k]] = s
                for k in range(nS):
                    e = IW[iS + k]
                    f = QS[sl, 1, e]
                    for i_ in range(nf):
                        QS[sl, 2, i_] -= MT[I_GF, i_, e] * f
            for i_ in range(nf):
                s = 0.0
                for j in range(nf):
                    s += MT[I_MINV, i_, j] * QS[sl, 2, j]
                QS[sl, 0, i_] = s
                KK[sl, i_] = ZS[sl, 1, i_]
                KK[sl, nf + i_] = s
            sg += 1
            if sg == 0 and s_first == 1:
                sg = 1
        # --- the power terms, of the slots where they are used (B != 0, the step end,
        # a refilled start): off the chain
        b = 2 * nf
        sg = sg0
        while sg <= sg1:
            if sg < 0:
                sl = sc
                full = True
            elif sg < ns:
                sl = sg
                full = IW[iFULL + sg] != 0
            else:
                sl = se
                full = True
            if full:
                pd = 0.0
                if zCff or zCfp:
                    for i_ in range(nf):
                        vi = ZS[sl, 1, i_]
                        if zCff:
                            for j in range(nf):
                                pd += vi * MT[I_CFF, i_, j] * ZS[sl, 1, j]
                        if zCfp:
                            for p in range(npr):
                                pd += 2.0 * vi * MT[I_CFP, i_, p] * SR[sl, 1, p]
                if zCpp:
                    for p in range(npr):
                        for q in range(npr):
                            pd += SR[sl, 1, p] * MT[I_CPP, p, q] * SR[sl, 1, q]
                pf = 0.0
                for e in range(nfr):
                    w = 0.0
                    for i_ in range(nf):
                        w += MT[I_GF, i_, e] * ZS[sl, 1, i_]
                    for p in range(npr):
                        w += MT[I_GP, p, e] * SR[sl, 1, p]
                    pf += QS[sl, 1, e] * w
                pu = 0.0
                for j in range(nu):
                    w = 0.0
                    for i_ in range(nf):
                        w += MT[I_UF, i_, j] * ZS[sl, 1, i_]
                    for p in range(npr):
                        w += MT[I_UP, p, j] * SR[sl, 1, p]
                    pu += W[oUF + j] * w
                pin = 0.0
                for q in range(nfs):
                    fq = SR[sl, 3, q]
                    for i_ in range(nf):
                        c = MT[I_FSF, i_, q]
                        if c != 0.0:
                            pin += c * fq * ZS[sl, 1, i_]
                for p in range(npr):
                    fp = 0.0
                    if zMpf or zCpf or zKpf:
                        for i_ in range(nf):
                            q = 0.0
                            if zMpf:
                                q = MT[I_MPF, p, i_] * QS[sl, 0, i_]
                            if zCpf:
                                q = q + MT[I_CPF, p, i_] * ZS[sl, 1, i_]
                            if zKpf:
                                q = q + MT[I_KPF, p, i_] * ZS[sl, 0, i_]
                            fp += q
                    if zMpp or zCpp or zKpp:
                        for m in range(npr):
                            q = 0.0
                            if zMpp:
                                q = MT[I_MPP, p, m] * SR[sl, 2, m]
                            if zCpp:
                                q = q + MT[I_CPP, p, m] * SR[sl, 1, m]
                            if zKpp:
                                q = q + MT[I_KPP, p, m] * SR[sl, 0, m]
                            fp += q
                    for e in range(nfr):
                        fp += MT[I_GP, p, e] * QS[sl, 1, e]
                    for j in range(nu):
                        fp += MT[I_UP, p, j] * W[oUF + j]
                    pin += fp * SR[sl, 1, p]
                KK[sl, b] = pd
                KK[sl, b + 1] = pf
                KK[sl, b + 2] = pu
                KK[sl, b + 3] = pin
            else:
                # the power terms of a stage with B == 0 are never used
                for j in range(N_ENERGY):
                    KK[sl, b + j] = 0.0
            sg += 1
            if sg == 0 and s_first == 1:
                sg = 1
        if step:
            # the energy states of the step end
            for j in range(b, ny):
                s = 0.0
                for m in range(ns):
                    s += TB[rB, m] * KK[m, j]
                YB[yr1, j] = YB[0, j] + hs * s
        # --- event functions at slot sc (refill) and at the end (step)
        g0 = 0.0
        g1 = 0.0
        for which in range(2):
            if which == 0:
                if not refill:
                    continue
                sl = sc
            else:
                if not step:
                    continue
                sl = se
            g = np.inf
            for e in range(nfr):
                be = W[oBND + e]
                if be <= 0.0:
                    continue
                me = IW[iMODE + e]
                if me != 0 or IX[xkin + e] != 0:
                    w = 0.0
                    for i_ in range(nf):
                        w += MT[I_GF, i_, e] * ZS[sl, 1, i_]
                    for p in range(npr):
                        w += MT[I_GP, p, e] * SR[sl, 1, p]
                    if me != 0:
                        ge = me * w
                    else:
                        ge = -abs(w)
                else:
                    ge = be - abs(QS[sl, 1, e])
                if ge < g:
                    g = ge
            if which == 0:
                g0 = g
            else:
                g1 = g
        if refill:
            IW[IW_HAVE] = 1
            W[W_THAVE] = t0
            W[W_GHAVE] = g0
        if phase == _PH_REFILL:
            return FLAG_DONE, 0
        counters[1] += 1
        if phase == _PH_STEP:
            if job == JOB_RUN and i % n_sub == 0:
                # record the step start
                k = i // n_sub
                for j in range(nf):
                    out_x[k, j] = YB[0, j]
                    out_v[k, j] = YB[0, nf + j]
                    out_a[k, j] = QS[sc, 0, j]
                for e in range(nfr):
                    out_phi[k, e] = QS[sc, 1, e]
                    out_mode[k, e] = IW[iMODE + e]
                for j in range(N_ENERGY):
                    out_energy[k, j] = YB[0, 2 * nf + j]
            if not (g1 < 0.0):
                # take the step: its end is the start of the next
                if not np.isfinite(g1) and g1 != np.inf:
                    counters[2] = STATUS_NONFINITE
                for j in range(ny):
                    YB[0, j] = YB[1, j]
                IW[IW_SC] = se
                IW[IW_SE] = sc
                IW[IW_HAVE] = 1
                W[W_THAVE] = t1
                W[W_GHAVE] = g1
                if job == JOB_STEP:
                    return FLAG_DONE, i
                for j in range(ny):
                    if not np.isfinite(YB[0, j]):
                        counters[2] = STATUS_NONFINITE
                if counters[2] == STATUS_NONFINITE:
                    return FLAG_STOP, i
                i += 1
                if i >= i_hi:
                    return FLAG_DONE, i_hi
                continue
            # locate the first zero of the event function in (0, hs]
            rt_tc = t0
            rt_hh = hs
            rt_tend = t1
            glo = W[W_GHAVE]
            if glo < 0.0:
                glo = 0.0
            lo = 0.0
            hi = hs
            ghi = g1
            for j in range(ny):
                YB[3, j] = YB[1, j]
            side = 0
            it = 0
        else:
            counters[3] += 1
            if g1 < 0.0:
                hi = tau
                ghi = g1
                for j in range(ny):
                    YB[3, j] = YB[2, j]
                if side == -1:
                    glo *= 0.5
                side = -1
            else:
                lo = tau
                glo = g1
                if side == 1:
                    ghi *= 0.5
                side = 1
            it += 1
        if it >= MAX_ROOT_ITER or hi - lo <= 4e-16 * (abs(rt_tc) + rt_hh) + 1e-300:
            W[W_TC] = rt_tc
            W[W_HH] = rt_hh
            W[W_HI] = hi
            W[W_TEND] = rt_tend
            return FLAG_EVENT, i
        denom = glo - ghi
        tau = lo + glo * (hi - lo) / denom if denom > 0.0 else 0.5 * (lo + hi)
        # keep the trial point well inside the bracket, else bisect
        width = hi - lo
        if not (tau > lo + 0.01 * width and tau < hi - 0.01 * width) or it % 4 == 3:
            tau = 0.5 * (lo + hi)
        phase = _PH_ROOT


@njit(inline="always")
def _refill(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters):
    """The right-hand side at ``(t, y)`` into slot IW_SC (see ``_advance``; inlined: a
    library of its own would make numba optimise and compile ``_advance`` again)."""
    z2 = np.zeros((1, 1))
    z2i = np.zeros((1, 1), dtype=np.int64)
    IW[IW_JOB] = JOB_REFILL
    W[W_TCIN] = t
    _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, z2, z2, z2, z2, z2i, z2, counters)


@njit
def _record(k, IX, IW, QS, YB, out_x, out_v, out_a, out_phi, out_mode, out_energy):
    """Row ``k`` of the outputs from the state and the right-hand side in slot IW_SC."""
    nf = IX[H_NF]
    sc = IW[IW_SC]
    iMODE = N_IWHEAD
    for j in range(nf):
        out_x[k, j] = YB[0, j]
        out_v[k, j] = YB[0, nf + j]
        out_a[k, j] = QS[sc, 0, j]
    for e in range(IX[H_NFR]):
        out_phi[k, e] = QS[sc, 1, e]
        out_mode[k, e] = IW[iMODE + e]
    for j in range(N_ENERGY):
        out_energy[k, j] = YB[0, 2 * nf + j]


# ---------------------------------------------------------------------------
# events
@njit(inline="always")
def resolve_modes(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters):
    """Settle the modes at an event or segment start (exact Coulomb complementarity).

    Inlined into its one call site in ``run_segment`` (a library of its own would make
    numba optimise and compile ``_advance`` again).

    Elements that stick or whose relative velocity has reached zero form the set Z.
    Their relative velocities are projected to exactly zero (minimum-kinetic-energy
    correction of the free velocities), then every assignment stick/+/- of Z is tried
    until one is consistent: a sticking element's force strictly inside its bound, a
    slipping one accelerating in its own direction.  Works on the state, modes and
    sticking set held in the work arrays (slot IW_SC as scratch, left invalid).
    Returns the status.
    """
    nf = IX[H_NF]
    npr = IX[H_NP]
    nfr = IX[H_NFR]
    iMODE, iS, _, _, oBND, _, _ = _offsets(IX, IW[IW_NS])
    xkin = IX[H_XKIN]
    # the sources at t (a right-hand side of the old modes)
    _refill(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
    sc = IW[IW_SC]
    Z = np.empty(nfr, dtype=np.int64)
    nZ = 0
    for e in range(nfr):
        w = 0.0
        for i in range(nf):
            w += MT[I_GF, i, e] * YB[0, nf + i]
        for p in range(npr):
            w += MT[I_GP, p, e] * SR[sc, 1, p]
        me = IW[iMODE + e]
        if IX[xkin + e] != 0:
            if me == 0 or me * w <= 0.0:
                if w > 0.0:
                    IW[iMODE + e] = 1
                elif w < 0.0:
                    IW[iMODE + e] = -1
                else:
                    wd = 0.0
                    for p in range(npr):
                        wd += MT[I_GP, p, e] * SR[sc, 2, p]
                    IW[iMODE + e] = 1 if wd > 0.0 else (-1 if wd < 0.0 else 0)
            continue
        if W[oBND + e] <= 0.0:
            # a zero bound carries no force whatever its mode: use slip, not stick
            IW[iMODE + e] = -1 if w < 0.0 else 1
            continue
        if me == 0 or me * w <= 0.0:
            Z[nZ] = e
            nZ += 1
    IW[IW_HAVE] = 0
    if nZ == 0:
        IW[IW_NSTICK] = 0
        return STATUS_OK
    # project w_Z -> 0
    AZ = np.empty((nZ, nZ))
    for a in range(nZ):
        for b in range(nZ):
            AZ[a, b] = MT[I_DEL, Z[a], Z[b]]
    AZi = np.empty((nZ, nZ))
    if small_inverse(AZ, nZ, AZi):
        wz = np.empty(nZ)
        for a in range(nZ):
            w = 0.0
            for i in range(nf):
                w += MT[I_GF, i, Z[a]] * YB[0, nf + i]
            for p in range(npr):
                w += MT[I_GP, p, Z[a]] * SR[sc, 1, p]
            wz[a] = w
        for a in range(nZ):
            lam = 0.0
            for b in range(nZ):
                lam += AZi[a, b] * wz[b]
            for i in range(nf):
                YB[0, nf + i] -= MT[I_MINVG, i, Z[a]] * lam
    # enumerate assignments: digit 0 stick, 1 slip +, 2 slip -
    WS = MT[I_WS]
    ncomb = 1
    for a in range(nZ):
        ncomb *= 3
    best_code = -1
    best_viol = np.inf
    AS = np.empty((nZ, nZ))
    for code in range(ncomb):
        c = code
        nS = 0
        for a in range(nZ):
            dgt = c % 3
            c //= 3
            e = Z[a]
            if dgt == 0:
                IW[iMODE + e] = 0
                IW[iS + nS] = e
                nS += 1
            elif dgt == 1:
                IW[iMODE + e] = 1
            else:
                IW[iMODE + e] = -1
        for a in range(nS):
            for b in range(nS):
                AS[a, b] = MT[I_DEL, IW[iS + a], IW[iS + b]]
        if not small_inverse(AS, nS, WS):
            continue
        IW[IW_NSTICK] = nS
        _refill(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
        viol = 0.0
        for a in range(nZ):
            e = Z[a]
            me = IW[iMODE + e]
            if me == 0:
                ex = abs(QS[sc, 1, e]) - W[oBND + e]
                if ex >= 0.0:
                    viol += ex / W[oBND + e] + 1e-300
            else:
                wd = 0.0
                for i in range(nf):
                    wd += MT[I_GF, i, e] * QS[sc, 0, i]
                for p in range(npr):
                    wd += MT[I_GP, p, e] * SR[sc, 2, p]
                # a slipping element must accelerate along its direction; at a stick-slip
                # boundary that acceleration is zero to round-off, so allow 1e-9 of what
                # the bound itself produces (else both directions can fail by one ulp)
                dee = MT[I_DEL, e, e]
                if me * wd < -1e-9 * dee * W[oBND + e]:
                    viol += -me * wd / (dee * W[oBND + e]) if dee > 0 else 1.0
        if viol == 0.0:
            IW[IW_HAVE] = 0
            return STATUS_OK
        if viol < best_viol:
            best_viol = viol
            best_code = code
    # no exactly consistent assignment: take the least violating one
    c = best_code if best_code >= 0 else 0
    nS = 0
    for a in range(nZ):
        dgt = c % 3
        c //= 3
        e = Z[a]
        if dgt == 0:
            IW[iMODE + e] = 0
            IW[iS + nS] = e
            nS += 1
        else:
            IW[iMODE + e] = 1 if dgt == 1 else -1
    for a in range(nS):
        for b in range(nS):
            AS[a, b] = MT[I_DEL, IW[iS + a], IW[iS + b]]
    small_inverse(AS, nS, WS)
    IW[IW_NSTICK] = nS
    IW[IW_HAVE] = 0
    return STATUS_LCP


@njit
def run_segment(P, IX, bounds, uforce, A, B, C, t_start, h, i0, i1, n_sub, y, mode, out_x,
                out_v, out_a, out_phi, out_mode, out_energy, counters, record_last, px, pv, pa,
                pphi, pmode, pen):
    """Integrate internal steps ``i0 .. i1-1`` (times ``t_start + i*h``) with constant
    bounds and controlled forces, recording every ``n_sub``-th step start.

    ``P, IX`` are the packed system (:func:`pack`); ``A, B, C`` the Runge-Kutta tableau;
    ``y`` and ``mode`` the state and modes, updated in place.  ``counters`` =
    [n_events, n_rhs_steps, status, n_root_iterations].  The state at the segment end
    is written to the one-row probe arrays ``px .. pen`` (what a controller measures).
    """
    ns = B.shape[0]
    nf = IX[H_NF]
    npr = IX[H_NP]
    nfr = IX[H_NFR]
    nu = IX[H_NU]
    nfs = IX[H_NFS]
    ny = 2 * nf + N_ENERGY
    d = max(max(max(nf, npr), max(nfr, nu)), max(nfs, 1))
    iMODE, _, iFULL, nIW, oBND, oUF, nW = _offsets(IX, ns)
    IW = np.zeros(nIW, dtype=np.int64)
    W = np.zeros(nW)
    MT = np.zeros((N_MATS + 1, d, d))
    SR = np.zeros((ns + 2, 4, d))
    ZS = np.zeros((ns + 2, 2, d))
    QS = np.zeros((ns + 2, 4, d))
    KK = np.zeros((ns + 2, ny))
    YB = np.zeros((4, ny))
    TB = np.zeros((ns + 2, ns))
    IU = np.zeros((ns, ns + 1), dtype=np.uint64)
    # the matrices, unpacked
    dims = (nf, nf, nf, nf, nf, nf, nf, npr, nf, npr, npr, npr, npr, npr, npr, npr, nf, nfr,
            nf)
    cols = (nf, nf, nf, npr, npr, npr, nfr, nfr, nu, nu, nf, npr, nf, npr, nf, npr, nfr, nfr,
            nfs)
    for k in range(N_MATS):
        o = IX[H_OMAT + k]
        nc = cols[k]
        for a in range(dims[k]):
            for b in range(nc):
                MT[k, a, b] = P[o + a * nc + b]
    IW[IW_NS] = ns
    IW[IW_NSUB] = n_sub
    W[W_TSTART] = t_start
    W[W_H] = h
    IW[IW_SC] = ns + 1
    IW[IW_SE] = ns
    # stage 0 is the right-hand side at the step start when C[0] == 0
    IW[IW_SFIRST] = 1 if C[0] == 0.0 else 0
    for j in range(ny):
        YB[0, j] = y[j]
    for e in range(nfr):
        W[oBND + e] = bounds[e]
        IW[iMODE + e] = mode[e]
    for j in range(nu):
        W[oUF + j] = uforce[j]
    for st in range(ns):
        TB[ns, st] = B[st]
        TB[ns + 1, st] = C[st]
        IW[iFULL + st] = 1 if B[st] != 0.0 else 0
        n = 0
        for m in range(ns):
            TB[st, m] = A[st, m]
            # the nonzero columns of row st of A (zero coefficients are skipped)
            if m < st and A[st, m] != 0.0:
                IU[st, n] = m
                n += 1
        IU[st, ns] = n
    # Settle the modes at the segment start (bounds may have changed), then take
    # whole steps; at each event resolve the modes at the end of the located bracket
    # and go on with the rest of that step.  One call site of resolve_modes.
    at_start = True
    tc = t_start + i0 * h
    t_end = tc
    nev = 0
    i = i0
    while True:
        if not at_start:
            for j in range(ny):
                YB[0, j] = YB[3, j]
            tc = W[W_TC] + W[W_HI]
            t_end = W[W_TEND]
            if W[W_HI] >= W[W_HH]:
                tc = t_end
        st = resolve_modes(tc, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
        if st != STATUS_OK:
            counters[2] = st
        if not at_start:
            counters[0] += 1
            nev += 1
            if nev > MAX_EVENTS_PER_STEP:
                counters[2] = STATUS_ZENO
                break
            if tc < t_end:
                # the rest of the step
                IW[IW_JOB] = JOB_STEP
                IW[IW_ILO] = i
                IW[IW_IHI] = i + 1
                W[W_TCIN] = tc
                W[W_TENDIN] = t_end
                flag, _ = _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, out_x,
                                   out_v, out_a, out_phi, out_mode, out_energy, counters)
                if flag == FLAG_EVENT:
                    continue
            # step i is complete
            for j in range(ny):
                if not np.isfinite(YB[0, j]):
                    counters[2] = STATUS_NONFINITE
            if counters[2] == STATUS_NONFINITE:
                break
            i += 1
        at_start = False
        if i >= i1:
            break
        # whole steps until one has an event, which is then located
        IW[IW_JOB] = JOB_RUN
        IW[IW_ILO] = i
        IW[IW_IHI] = i1
        flag, i = _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, out_x, out_v, out_a,
                           out_phi, out_mode, out_energy, counters)
        if flag != FLAG_EVENT:
            break
        nev = 0
    t_fin = t_start + i1 * h
    if not (IW[IW_HAVE] == 1 and W[W_THAVE] == t_fin):
        _refill(t_fin, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
    _record(i1 - i1, IX, IW, QS, YB, px, pv, pa, pphi, pmode, pen)
    for j in range(ny):
        y[j] = YB[0, j]
    for e in range(nfr):
        mode[e] = IW[iMODE + e]
    if counters[2] == STATUS_ZENO or counters[2] == STATUS_NONFINITE:
        return
    if record_last and i1 % n_sub == 0:
        _record(i1 // n_sub, IX, IW, QS, YB, out_x, out_v, out_a, out_phi, out_mode,
                out_energy)


@njit(parallel=True)
def run_batch(P2, IX2, bounds2, uforce2, A, B, C, t_start, h, n_steps, n_sub, y2, mode2,
              out_x3, out_v3, out_a3, out_phi3, out_mode3, out_energy3, counters2, px3, pv3,
              pa3, pphi3, pmode3, pen3):
    """Many independent runs of one network structure, one per thread slot
    (row ``r`` of every argument is run ``r``; ``P2`` rows zero-padded at the end)."""
    nb = y2.shape[0]
    # no literal arguments: run_segment is then called with the very types (and so the
    # very compiled code) of a single run
    i0 = n_steps - n_steps
    last = n_steps >= i0
    for r in prange(nb):
        run_segment(P2[r], IX2[r], bounds2[r], uforce2[r], A, B, C, t_start, h, i0, n_steps,
                    n_sub, y2[r], mode2[r], out_x3[r], out_v3[r], out_a3[r], out_phi3[r],
                    out_mode3[r], out_energy3[r], counters2[r], last, px3[r], pv3[r], pa3[r],
                    pphi3[r], pmode3[r], pen3[r])
