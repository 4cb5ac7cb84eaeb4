"""Exact piecewise-linear propagation: the ``"exact"`` method of the engine.

Between events every mode of a network is a linear time-invariant ODE.  When all its
sources are constants and sines (``Constant``, ``Sine``, ``MultiSine``) the forcing is
itself the solution of a linear ODE, so the state augmented with the sources,

    z = [x (nf), v (nf), (sin, cos) of every sine component, 1, bounds (ng), forces (nu)]

obeys ``z' = A_m z`` in mode ``m`` and a step of length ``h`` is exactly
``z(t + h) = expm(A_m h) z(t)``: one small matrix-vector product, with no truncation
error.  ``expm(A_m h)`` is computed once per mode and run (Taylor series with scaling and
squaring, accurate to round-off for any ``‖A h‖``) and kept.

Events are found on the exact flow: a step whose end has a negative event function
(the same functions as the Runge-Kutta kernel: ``s·w`` of a slipping element, ``F - |φ|``
of a sticking one) is redone from its start with the Taylor polynomial of the flow,
``z(θH) = Σ_k (A H)^k z / k! θ^k``, summed until it has converged to round-off (the
interval is halved where it would not), and the first zero is located on that
polynomial to round-off.  The modes are then resolved by the very complementarity rule
of the Runge-Kutta kernel (projection of the velocities onto the sticking constraints,
enumeration of stick/slip assignments) and the rest of the step goes on in the new
mode.

Energy quadratures (damping, friction, actuators, input work) are 4-point Gauss-Legendre
on the exact flow (nodes from ``expm(A_m c_i h)``, kept per mode): for the step sizes
that resolve the dynamics their error is far below round-off of the stored energy.

Work arrays carry a leading *lane* dimension so that one set of functions serves a
single run (one lane) and the vectorised batch kernel (:func:`sweep_batch`), which steps
``LANES`` runs side by side, systems inside the time loop, branch-free, and hands the
lanes whose step has an event to the scalar event path.

Cost notes (measured; see ``benchmarks/run_all.py`` and ``benchmarks/bench_events.py``):
the vectorised rig step is ~3 ns per lane.  On the exact path an event-free step costs
~0.45 µs, a step with an event ~1.1 µs and one inside the measuring window ~2.2 µs; in a
random batch an event costs ~2-2.5 µs with its share of the slip modes' slot builds and
the lane reload, about half of the batch's time.  Rewriting the Taylor terms, Horner
sums or dot products in registers, or as two interleaved recurrences (A²), or inlining
them, measured no faster on the event path: its cost is spread over many small steps.
Numba counts every array argument (a tuple member by member) with atomic increments, so
the event path's helpers take the arrays they read, and the batch and single-run
drivers hand them views that hold no reference (:func:`_borrowed`, ``_jit.borrow``)
while they keep the owners alive.
"""
from __future__ import annotations

import math

import numpy as np

from . import _kernels as _k
from ._jit import borrow, njit, prange

# layout vector LAY
L_NF, L_NP, L_NG, L_NU, L_NFS, L_NT, L_NA, L_IT, L_IONE, L_IF, L_IU, L_NDYN, L_NMC = range(13)
N_LAY = 13
MAX_CACHED_GROUPS = 5  # 3^5 = 243 mode slots; more friction groups rebuild on each switch
KMAX = 40  # Taylor terms before the interval is halved
N_GL = 4  # (four: _powers4 takes the node states four wide)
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
# scratch rows (SCR[0], one for all lanes): state, powers (N_GL x N_CH), -, polynomial,
# -, -, the states at the Gauss-Legendre nodes, then the Taylor terms (KMAX + 1, and the
# largest terms)
S_Z, S_PW, S_CF, S_NODES, S_T = 0, 1, 3, 6, 6 + N_GL
LANES = 32


def supported_kinds():
    return (_k.SRC_CONSTANT, _k.SRC_SINE, _k.SRC_MULTISINE)


# ---------------------------------------------------------------------------------
# set-up of one run (lane)
@njit
def _n_trig(P, IX):
    """Number of sine components over the prescribed and force sources."""
    n = 0
    for p in range(IX[_k.H_NP] + IX[_k.H_NFS]):
        if p < IX[_k.H_NP]:
            kind = IX[IX[_k.H_XSK] + p]
            po = IX[_k.H_OSPAR] + _k.N_SRC_PAR * p
        else:
            kind = IX[IX[_k.H_XFK] + p - IX[_k.H_NP]]
            po = IX[_k.H_OFSPAR] + _k.N_SRC_PAR * (p - IX[_k.H_NP])
        if kind == _k.SRC_SINE:
            n += 1
        elif kind == _k.SRC_MULTISINE:
            n += int(P[po + 1])
    return n


@njit
def layout(P, IX, ng):
    """The augmented-state layout of a run (``ng`` kernel friction groups)."""
    LAY = np.zeros(N_LAY, dtype=np.int64)
    nf = IX[_k.H_NF]
    nt = _n_trig(P, IX)
    LAY[L_NF] = nf
    LAY[L_NP] = IX[_k.H_NP]
    LAY[L_NG] = ng
    LAY[L_NU] = IX[_k.H_NU]
    LAY[L_NFS] = IX[_k.H_NFS]
    LAY[L_NT] = nt
    LAY[L_IT] = 2 * nf
    LAY[L_IONE] = 2 * nf + 2 * nt
    LAY[L_IF] = LAY[L_IONE] + 1
    LAY[L_IU] = LAY[L_IF] + ng
    LAY[L_NA] = LAY[L_IU] + IX[_k.H_NU]
    LAY[L_NDYN] = 2 * nf + 2 * nt
    nmc = 1
    if ng <= MAX_CACHED_GROUPS:
        for _ in range(ng):
            nmc *= 3
    LAY[L_NMC] = nmc
    return LAY


@njit
def _unpack(P, IX, MT):
    nf = IX[_k.H_NF]
    npr = IX[_k.H_NP]
    nfr = IX[_k.H_NFR]
    nu = IX[_k.H_NU]
    nfs = IX[_k.H_NFS]
    dims = (nf, nf, nf, nf, nf, nf, nf, npr, nf, npr, npr, npr, npr, npr, npr, npr, nf, nfr,
            nf)
    cols = (nf, nf, nf, npr, npr, npr, nfr, nfr, nu, nu, nf, npr, nf, npr, nf, npr, nfr, nfr,
            nfs)
    for k in range(_k.N_MATS):
        o = IX[_k.H_OMAT + k]
        nc = cols[k]
        for a in range(dims[k]):
            for b in range(nc):
                MT[k, a, b] = P[o + a * nc + b]


@njit
def _sources(P, IX, LAY, TRG, XP, VP, AP, FS):
    """Rows of the sources on the augmented state, and the sine components
    (TRG[k] = angular frequency, phase)."""
    npr = LAY[L_NP]
    nfs = LAY[L_NFS]
    iT = LAY[L_IT]
    i1 = LAY[L_IONE]
    k = 0
    for p in range(npr + nfs):
        if p < npr:
            kind = IX[IX[_k.H_XSK] + p]
            po = IX[_k.H_OSPAR] + _k.N_SRC_PAR * p
        else:
            kind = IX[IX[_k.H_XFK] + p - npr]
            po = IX[_k.H_OFSPAR] + _k.N_SRC_PAR * (p - npr)
        if kind == _k.SRC_CONSTANT:
            off = P[po]
            ncomp = 0
        elif kind == _k.SRC_SINE:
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
            if kind == _k.SRC_SINE:
                amp = P[po]
                om = P[po + 1]
                ph = P[po + 2]
            else:
                to = IX[_k.H_OTAB] + int(P[po]) + 3 * m
                amp = P[to]
                om = P[to + 1]
                ph = P[to + 2]
            TRG[k, 0] = om
            TRG[k, 1] = ph
            js = iT + 2 * k
            if p < npr:
                XP[p, js] = amp
                VP[p, js + 1] = amp * om
                AP[p, js] = -amp * om * om
            else:
                FS[p - npr, js] = amp
            k += 1


@njit
def _digits(code, ng, modes):
    c = code
    for e in range(ng):
        d = c % 3
        c //= 3
        modes[e] = 0 if d == 0 else (1 if d == 1 else -1)


@njit
def mode_code(modes, ng):
    code = 0
    mul = 1
    for e in range(ng):
        m = modes[e]
        code += mul * (0 if m == 0 else (1 if m > 0 else 2))
        mul *= 3
    return code


@njit
def _rows(modes, MT, LAY, XP, VP, AP, FS, ACC, PHR):
    """Acceleration rows (nf) and friction-force rows (ng) of the mode ``modes`` on the
    augmented state: the Runge-Kutta kernel's right-hand side, as linear maps.  Returns
    False when the sticking set's Delassus matrix is singular."""
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    ng = LAY[L_NG]
    nu = LAY[L_NU]
    nfs = LAY[L_NFS]
    na = LAY[L_NA]
    iF = LAY[L_IF]
    iU = LAY[L_IU]
    R = np.zeros((nf, na))
    for i in range(nf):
        for j in range(nf):
            R[i, nf + j] -= MT[_k.I_CFF, i, j]
            R[i, j] -= MT[_k.I_KFF, i, j]
        for p in range(npr):
            for c in range(na):
                R[i, c] -= (MT[_k.I_MFP, i, p] * AP[p, c] + MT[_k.I_CFP, i, p] * VP[p, c]
                            + MT[_k.I_KFP, i, p] * XP[p, c])
        for j in range(nu):
            R[i, iU + j] -= MT[_k.I_UF, i, j]
        for q in range(nfs):
            for c in range(na):
                R[i, c] += MT[_k.I_FSF, i, q] * FS[q, c]
    S = np.empty(ng, dtype=np.int64)
    nS = 0
    for e in range(ng):
        for c in range(na):
            PHR[e, c] = 0.0
        me = modes[e]
        if me != 0:
            PHR[e, iF + e] = me
            for i in range(nf):
                R[i, iF + e] -= MT[_k.I_GF, i, e] * me
        else:
            S[nS] = e
            nS += 1
    if nS > 0:
        DS = np.empty((nS, nS))
        WS = np.empty((nS, nS))
        for a in range(nS):
            for b in range(nS):
                DS[a, b] = MT[_k.I_DEL, S[a], S[b]]
        if not _k.small_inverse(DS, nS, WS):
            return False
        ZT = np.zeros((nS, na))
        for a in range(nS):
            e = S[a]
            for c in range(na):
                s = 0.0
                for i in range(nf):
                    s += MT[_k.I_MINVG, i, e] * R[i, c]
                for p in range(npr):
                    s += MT[_k.I_GP, p, e] * AP[p, c]
                ZT[a, c] = s
        for a in range(nS):
            e = S[a]
            for c in range(na):
                s = 0.0
                for b in range(nS):
                    s += WS[a, b] * ZT[b, c]
                PHR[e, c] = s
        for a in range(nS):
            e = S[a]
            for i in range(nf):
                g = MT[_k.I_GF, i, e]
                if g != 0.0:
                    for c in range(na):
                        R[i, c] -= g * PHR[e, c]
    for i in range(nf):
        for c in range(na):
            s = 0.0
            for j in range(nf):
                s += MT[_k.I_MINV, i, j] * R[j, c]
            ACC[i, c] = s
    return True


@njit
def _balance(A, n, Ab, d):
    """Ab = D^-1 A D with D = diag(d) powers of two (exact), making row and column norms
    comparable (the Parlett-Reinsch iteration of LAPACK's gebal)."""
    for i in range(n):
        d[i] = 1.0
        for j in range(n):
            Ab[i, j] = A[i, j]
    for _ in range(100):
        done = True
        for i in range(n):
            c = 0.0
            r = 0.0
            for j in range(n):
                if j != i:
                    c += abs(Ab[j, i])
                    r += abs(Ab[i, j])
            if c == 0.0 or r == 0.0:
                continue
            f = 1.0
            s = c + r
            g = r / 2.0
            while c < g:
                f *= 2.0
                c *= 4.0
            g = r * 2.0
            while c > g:
                f /= 2.0
                c /= 4.0
            if (c + r) / f < 0.95 * s:
                done = False
                d[i] *= f
                for j in range(n):
                    Ab[i, j] /= f
                for j in range(n):
                    Ab[j, i] *= f
        if done:
            break


@njit
def _matmul_into(A, B, n, out, scale):
    """out = scale · A B (rows accumulated along B's rows: independent sums side by side,
    each still over m in order)."""
    for i in range(n):
        for j in range(n):
            out[i, j] = 0.0
        for m in range(n):
            a = A[i, m]
            if a != 0.0:
                for j in range(n):
                    out[i, j] += a * B[m, j]
        if scale != 1.0:
            for j in range(n):
                out[i, j] *= scale


@njit
def _expm_many(Am, n, h, taus, out):
    """``out[i] = expm(Am·taus[i]·h)`` (``taus`` in [0, 1]).  The matrix is balanced (exact
    power-of-two scaling, so that the mechanical modes' ``‖A h‖`` is near ``ω h``:
    without it the stiffness term ``k/m·h`` forces squarings that each double the
    propagator's round-off, which then accumulates over thousands of steps); where
    ``‖A h‖ <= 1/2`` one Taylor series ``T_k = (A h)^k / k!`` (summed to 1e-18) serves
    every ``tau`` by Horner, else each is scaled by 2^-s, summed and squared s times."""
    Ab = np.zeros((n, n))
    d = np.zeros(n)
    _balance(Am, n, Ab, d)
    nrm = 0.0
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += abs(Ab[i, j])
        nrm = max(nrm, s)
    nrm *= abs(h)
    X = np.zeros((n, n))
    T2 = np.zeros((n, n))
    if nrm <= 0.5:
        TT = np.zeros((31, n, n))
        for i in range(n):
            TT[0, i, i] = 1.0
        K = 30
        for k in range(1, 31):
            _matmul_into(TT[k - 1], Ab, n, TT[k], h / k)
            big = 0.0
            for i in range(n):
                for j in range(n):
                    big = max(big, abs(TT[k, i, j]))
            if big <= 1e-18:
                K = k
                break
        for q in range(taus.shape[0]):
            tau = taus[q]
            for i in range(n):
                for j in range(n):
                    X[i, j] = TT[K, i, j]
            for k in range(K - 1, -1, -1):
                for i in range(n):
                    for j in range(n):
                        X[i, j] = X[i, j] * tau + TT[k, i, j]
            for i in range(n):
                for j in range(n):
                    out[q, i, j] = d[i] * X[i, j] / d[j]
        return
    T = np.zeros((n, n))
    for q in range(taus.shape[0]):
        hq = taus[q] * h
        sq = 0
        nq = nrm * taus[q]
        while nq > 0.25:
            nq *= 0.5
            sq += 1
        hs = hq / (2.0 ** sq)
        for i in range(n):
            for j in range(n):
                X[i, j] = 0.0
                T[i, j] = 0.0
            X[i, i] = 1.0
            T[i, i] = 1.0
        for k in range(1, 19):
            _matmul_into(T, Ab, n, T2, hs / k)
            for i in range(n):
                for j in range(n):
                    T[i, j] = T2[i, j]
                    X[i, j] += T2[i, j]
        for _ in range(sq):
            _matmul_into(X, X, n, T2, 1.0)
            for i in range(n):
                for j in range(n):
                    X[i, j] = T2[i, j]
        for i in range(n):
            for j in range(n):
                out[q, i, j] = d[i] * X[i, j] / d[j]


# ---------------------------------------------------------------------------------
# work arrays (leading dimension: lanes)
@njit
def _borrowed(ws):
    """The workspace as views that hold no reference (:func:`~._jit.borrow`); the caller
    keeps ``ws`` alive.  The event path hands the workspace to its helpers, and numba
    counts a tuple argument array by array: once a third of the batch kernel's time."""
    return (borrow(ws[0]), borrow(ws[1]), borrow(ws[2]), borrow(ws[3]), borrow(ws[4]),
            borrow(ws[5]), borrow(ws[6]), borrow(ws[7]), borrow(ws[8]), borrow(ws[9]), ws[10],
            borrow(ws[11]), borrow(ws[12]), borrow(ws[13]), borrow(ws[14]))


@njit
def workspace(P2, IX2, ng, h, MC2):
    """Work arrays of ``P2.shape[0]`` lanes (one run each) of one network structure.

    ``MC2[l]``: two linear probes (a measured force and a reference acceleration) as
    coefficient vectors ``[x (nc), v (nc), a (nc), φ (ng), u (nu)]`` over the coordinates
    (free then driven), friction groups and actuators; ``h`` the step.
    """
    nl = P2.shape[0]
    LAY = layout(P2[0], IX2[0], ng)
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    nfr = IX2[0][_k.H_NFR]
    nu = LAY[L_NU]
    nfs = LAY[L_NFS]
    na = LAY[L_NA]
    nt = LAY[L_NT]
    nmc = LAY[L_NMC]
    d = max(max(max(nf, npr), max(nfr, nu)), max(nfs, 1))
    MT = np.zeros((nl, _k.N_MATS, d, d))
    TRG = np.zeros((nl, max(nt, 1), 2))
    SRC = np.zeros((nl, 3 * npr + nfs + 2 * ng, na))  # XP, VP, AP, FS, W rows, spare
    HAVE = np.full((nl, nmc), -1, dtype=np.int64)  # code held in a slot, -1 none
    HNODE = np.zeros((nl, nmc), dtype=np.int64)
    AM = np.zeros((nl, nmc, na, na))
    PHI = np.zeros((nl, nmc, na, na))
    NODE = np.zeros((nl, nmc, N_CH, na, na))  # per-step quadratic forms of the channels
    ROWS = np.zeros((nl, nmc, nf + ng + npr + 2 * ng + 2, na))  # acc, phi, fp, ev, probes
    # one scratch for every lane: the event path takes one lane at a time, and the
    # block's lanes sharing it keep it in cache (one per lane was 16 KB a lane, cold)
    SCR = np.zeros((1, S_T + KMAX + 2, max(max(na, KMAX + 1), max(npr, N_GL * N_CH))))
    for l in range(nl):
        _unpack(P2[l], IX2[l], MT[l])
        XP = SRC[l, 0:npr]
        VP = SRC[l, npr:2 * npr]
        AP = SRC[l, 2 * npr:3 * npr]
        FS = SRC[l, 3 * npr:3 * npr + nfs]
        _sources(P2[l], IX2[l], LAY, TRG[l], XP, VP, AP, FS)
        WR = SRC[l, 3 * npr + nfs:3 * npr + nfs + ng]
        for e in range(ng):
            for i in range(nf):
                WR[e, nf + i] = MT[l, _k.I_GF, i, e]
            for p in range(npr):
                for c in range(na):
                    WR[e, c] += MT[l, _k.I_GP, p, e] * VP[p, c]
    QP = np.zeros((nl, nmc, N_CH, na, na))  # the channels' powers as quadratic forms
    FNODE = np.zeros((nl, nmc, N_GL, na, na))  # expm(A c_i h) at the Gauss-Legendre nodes
    return (LAY, MT, TRG, SRC, HAVE, HNODE, AM, PHI, NODE, ROWS, np.float64(h), MC2.copy(), SCR,
            QP, FNODE)


@njit
def _slot(l, code, ws):
    """The cache slot of mode ``code`` in lane ``l``, built on first use.  Returns -1
    when the mode's sticking set is singular."""
    s = _cached(l, code, ws[0], ws[4])
    return s if s > -2 else _build_slot(l, code, code if ws[0][L_NMC] > 1 else 0, ws)


@njit
def _cached(l, code, LAY, HAVE):
    """The slot of mode ``code`` in lane ``l`` if built (-1: singular), else -2.  Hot
    paths test this before passing the workspace on: a tuple argument costs a
    reference count per array (a third of the batch kernel's time, once)."""
    s = code if LAY[L_NMC] > 1 else 0
    return s if HAVE[l, s] == code else -2


@njit
def _build_slot(l, code, s, ws):
    """Builds slot ``s`` of lane ``l`` for mode ``code`` (see :func:`_slot`)."""
    LAY = ws[0]
    MT = ws[1]
    TRG = ws[2]
    SRC = ws[3]
    HAVE = ws[4]
    HNODE = ws[5]
    AM = ws[6]
    PHI = ws[7]
    ROWS = ws[9]
    h = ws[10]
    MC2 = ws[11]
    nmc = LAY[L_NMC]
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    ng = LAY[L_NG]
    nu = LAY[L_NU]
    nfs = LAY[L_NFS]
    na = LAY[L_NA]
    nt = LAY[L_NT]
    iT = LAY[L_IT]
    iF = LAY[L_IF]
    iU = LAY[L_IU]
    i1 = LAY[L_IONE]
    XP = SRC[l, 0:npr]
    VP = SRC[l, npr:2 * npr]
    AP = SRC[l, 2 * npr:3 * npr]
    FS = SRC[l, 3 * npr:3 * npr + nfs]
    WR = SRC[l, 3 * npr + nfs:3 * npr + nfs + ng]
    modes = np.empty(ng, dtype=np.int64)
    _digits(code, ng, modes)
    if nmc > 1:
        # the mode with every slip reversed, if built, gives this one by signs alone
        for e in range(ng):
            modes[e] = -modes[e]
        mirror = mode_code(modes, ng)
        for e in range(ng):
            modes[e] = -modes[e]
        if mirror != code and HAVE[l, mirror] == mirror:
            return _mirror(l, code, s, mirror, modes, ws)
    R = ROWS[l, s]
    ACC = R[0:nf]
    PHR = R[nf:nf + ng]
    FPR = R[nf + ng:nf + ng + npr]
    EV = R[nf + ng + npr:nf + ng + npr + 2 * ng]
    PR = R[nf + ng + npr + 2 * ng:nf + ng + npr + 2 * ng + 2]
    M = MT[l]
    if not _rows(modes, M, LAY, XP, VP, AP, FS, ACC, PHR):
        return -1
    A = AM[l, s]
    for i in range(na):
        for c in range(na):
            A[i, c] = 0.0
    for j in range(nf):
        A[j, nf + j] = 1.0
        for c in range(na):
            A[nf + j, c] = ACC[j, c]
    for k in range(nt):
        om = TRG[l, k, 0]
        A[iT + 2 * k, iT + 2 * k + 1] = om
        A[iT + 2 * k + 1, iT + 2 * k] = -om
    # reactions at the prescribed coordinates
    for p in range(npr):
        for c in range(na):
            s_ = 0.0
            for i in range(nf):
                s_ += M[_k.I_MPF, p, i] * ACC[i, c]
            for m in range(npr):
                s_ += (M[_k.I_MPP, p, m] * AP[m, c] + M[_k.I_CPP, p, m] * VP[m, c]
                       + M[_k.I_KPP, p, m] * XP[m, c])
            for e in range(ng):
                s_ += M[_k.I_GP, p, e] * PHR[e, c]
            FPR[p, c] = s_
        for i in range(nf):
            FPR[p, nf + i] += M[_k.I_CPF, p, i]
            FPR[p, i] += M[_k.I_KPF, p, i]
        for j in range(nu):
            FPR[p, iU + j] += M[_k.I_UP, p, j]
    _event_rows(EV, modes, WR, PHR, ng, na, i1, iF)
    # the two probes
    nc = nf + npr
    MC = MC2[l]
    for q in range(2):
        for c in range(na):
            s_ = 0.0
            for j in range(nf):
                s_ += MC[q, 2 * nc + j] * ACC[j, c]
            for p in range(npr):
                s_ += (MC[q, nf + p] * XP[p, c] + MC[q, nc + nf + p] * VP[p, c]
                       + MC[q, 2 * nc + nf + p] * AP[p, c])
            for e in range(ng):
                s_ += MC[q, 3 * nc + e] * PHR[e, c]
            PR[q, c] = s_
        for j in range(nf):
            PR[q, j] += MC[q, j]
            PR[q, nf + j] += MC[q, nc + j]
        for j in range(nu):
            PR[q, iU + j] += MC[q, 3 * nc + ng + j]
    # the step's propagator and its Gauss-Legendre nodes' from one series
    FN = np.zeros((N_GL + 1, na, na))
    _expm_many(A, na, h, TAUS, FN)
    PHI[l, s] = FN[N_GL]
    ws[14][l, s] = FN[:N_GL]
    _power_forms(l, s, ws, False)
    HNODE[l, s] = 0
    HAVE[l, s] = code
    return s


@njit
def _event_rows(EV, modes, WR, PHR, ng, na, i1, iF):
    """The event rows of a mode: an event where ``row · z < 0`` (``s·w`` of a slipping
    element, ``F ∓ φ`` of a sticking one)."""
    for e in range(ng):
        me = modes[e]
        for c in range(na):
            if me != 0:
                EV[2 * e, c] = me * WR[e, c]
                EV[2 * e + 1, c] = 0.0
            else:
                EV[2 * e, c] = -PHR[e, c]
                EV[2 * e + 1, c] = PHR[e, c]
        if me != 0:
            EV[2 * e + 1, i1] = 1.0
        else:
            EV[2 * e, iF + e] += 1.0
            EV[2 * e + 1, iF + e] += 1.0


@njit
def _mirror(l, code, s, s2, modes, ws):
    """Slot ``s`` of mode ``code`` from slot ``s2`` of its mirror, the same mode with
    every slip reversed.  The mirror is the same system with the slipping elements'
    bounds negated: with ``D`` the diagonal of -1 at those bounds' coordinates and 1
    elsewhere, ``A = D A₂ D``, so ``Φ = D Φ₂ D`` (and the node propagators), every
    linear row ``R = R₂ D`` and every quadratic form ``Q = D Q₂ D``.  Each is an exact
    sign change of what a build computes (the same sums, negated term by term); only
    the event rows (``s·w``) are built anew.  Half the slot builds of a one-element
    network, which a random batch makes per lane."""
    LAY = ws[0]
    SRC = ws[3]
    HAVE = ws[4]
    HNODE = ws[5]
    AM = ws[6]
    PHI = ws[7]
    NODE = ws[8]
    ROWS = ws[9]
    QP = ws[13]
    FN = ws[14]
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    ng = LAY[L_NG]
    nfs = LAY[L_NFS]
    na = LAY[L_NA]
    iF = LAY[L_IF]
    dd = np.ones(na)
    for e in range(ng):
        if modes[e] != 0:
            dd[iF + e] = -1.0
    nodes = HNODE[l, s2] != 0  # (the window's forms only where the mirror has them)
    for i in range(na):
        for c in range(na):
            g = dd[i] * dd[c]
            AM[l, s, i, c] = g * AM[l, s2, i, c]
            PHI[l, s, i, c] = g * PHI[l, s2, i, c]
            for k in range(N_GL):
                FN[l, s, k, i, c] = g * FN[l, s2, k, i, c]
            for q in range(N_CH):
                QP[l, s, q, i, c] = g * QP[l, s2, q, i, c]
                if nodes:
                    NODE[l, s, q, i, c] = g * NODE[l, s2, q, i, c]
    oev = nf + ng + npr
    for r in range(ROWS.shape[2]):
        if oev <= r < oev + 2 * ng:
            continue
        for c in range(na):
            ROWS[l, s, r, c] = ROWS[l, s2, r, c] * dd[c]
    WR = SRC[l, 3 * npr + nfs:3 * npr + nfs + ng]
    _event_rows(ROWS[l, s, oev:oev + 2 * ng], modes, WR, ROWS[l, s, nf:nf + ng], ng, na,
                LAY[L_IONE], iF)
    HNODE[l, s] = HNODE[l, s2]
    HAVE[l, s] = code
    return s


@njit
def _pair(Q, a, b, w, W, FN, hw, u, v):
    """Q += w (a b' + b a') / 2: a product of two linear functions of the state, part of
    a channel's power.  With ``hw`` (> 0) also its whole-step integral
    ``W += hw Σ_i g_i Φ_i' (w (a b' + b a') / 2) Φ_i`` over the Gauss-Legendre nodes
    ``Φ_i = FN[i]`` (weights ``g_i``): ``u = Φ_i' a``, ``v = Φ_i' b``."""
    n = a.shape[0]
    for i in range(n):
        if a[i] != 0.0 or b[i] != 0.0:
            for j in range(n):
                Q[i, j] += 0.5 * w * (a[i] * b[j] + b[i] * a[j])
    if hw <= 0.0:
        return
    for g in range(N_GL):
        F = FN[g]
        for c in range(n):
            u[c] = 0.0
            v[c] = 0.0
        for r in range(n):
            ar = a[r]
            br = b[r]
            if ar != 0.0 or br != 0.0:
                for c in range(n):
                    u[c] += ar * F[r, c]
                    v[c] += br * F[r, c]
        cw = 0.5 * w * hw * GL_W[g]
        for r in range(n):
            ur = u[r]
            vr = v[r]
            if ur != 0.0 or vr != 0.0:
                for c in range(n):
                    W[r, c] += cw * (ur * v[c] + vr * u[c])


@njit
def _power_forms(l, s, ws, whole):
    """The power of every quadrature channel in slot ``s`` as a quadratic form of the
    state, ``p_q = z' Q_q z``: damping, friction, actuators, input (the Runge-Kutta
    kernel's power terms), then F^2, F a, a^2 of the probes, each a sum of products of
    two linear functions (:func:`_pair`).  The one definition of those powers: pieces
    of steps evaluate them at their Gauss-Legendre nodes (:func:`_powers4`), and with
    ``whole`` their whole-step integrals ``W_q`` are built too (:func:`_nodes`)."""
    LAY = ws[0]
    MT = ws[1]
    SRC = ws[3]
    ROWS = ws[9]
    QP = ws[13]
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    ng = LAY[L_NG]
    nu = LAY[L_NU]
    nfs = LAY[L_NFS]
    na = LAY[L_NA]
    iU = LAY[L_IU]
    M = MT[l]
    R = ROWS[l, s]
    VP = SRC[l, npr:2 * npr]
    FS = SRC[l, 3 * npr:3 * npr + nfs]
    WR = SRC[l, 3 * npr + nfs:3 * npr + nfs + ng]
    Q = QP[l, s]
    Q[:] = 0.0
    a = np.zeros(na)
    b = np.zeros(na)
    u = np.zeros(na)
    v = np.zeros(na)
    W = ws[8][l, s]
    FN = ws[14][l, s]
    hw = ws[10] if whole else 0.0
    if whole:
        W[:] = 0.0
    for i in range(nf):  # damping: v'Cff v + 2 v'Cfp vp + vp'Cpp vp
        a[:] = 0.0
        b[:] = 0.0
        a[nf + i] = 1.0
        for j in range(nf):
            b[nf + j] += M[_k.I_CFF, i, j]
        for p in range(npr):
            for c in range(na):
                b[c] += 2.0 * M[_k.I_CFP, i, p] * VP[p, c]
        _pair(Q[0], a, b, 1.0, W[0], FN, hw, u, v)
    for p in range(npr):
        b[:] = 0.0
        for q in range(npr):
            for c in range(na):
                b[c] += M[_k.I_CPP, p, q] * VP[q, c]
        _pair(Q[0], VP[p], b, 1.0, W[0], FN, hw, u, v)
    for e in range(ng):  # friction: phi w
        _pair(Q[1], R[nf + e], WR[e], 1.0, W[1], FN, hw, u, v)
    for j in range(nu):  # actuators: u (Uf'v + Up'vp)
        a[:] = 0.0
        b[:] = 0.0
        a[iU + j] = 1.0
        for i in range(nf):
            b[nf + i] += M[_k.I_UF, i, j]
        for p in range(npr):
            for c in range(na):
                b[c] += M[_k.I_UP, p, j] * VP[p, c]
        _pair(Q[2], a, b, 1.0, W[2], FN, hw, u, v)
    for q in range(nfs):  # input: applied forces and the reactions at the prescribed nodes
        b[:] = 0.0
        for i in range(nf):
            b[nf + i] = M[_k.I_FSF, i, q]
        _pair(Q[3], FS[q], b, 1.0, W[3], FN, hw, u, v)
    for p in range(npr):
        _pair(Q[3], R[nf + ng + p], VP[p], 1.0, W[3], FN, hw, u, v)
    o = nf + ng + npr + 2 * ng
    _pair(Q[4], R[o], R[o], 1.0, W[4], FN, hw, u, v)
    _pair(Q[5], R[o], R[o + 1], 1.0, W[5], FN, hw, u, v)
    _pair(Q[6], R[o + 1], R[o + 1], 1.0, W[6], FN, hw, u, v)


@njit
def _nodes(l, s, ws):
    """The per-step quadratic forms of slot ``s`` (built on first use): channel ``q``'s
    integral over a whole step from state ``z`` is ``z' W_q z``, with
    ``W_q = h Σ_i w_i Φ(c_i h)' Q_q Φ(c_i h)`` (4-point Gauss-Legendre on the exact
    flow) and ``Q_q`` the power of channel ``q`` (:func:`_power_forms`)."""
    LAY = ws[0]
    HNODE = ws[5]
    NODE = ws[8]
    if HNODE[l, s] != 0:
        return
    na = LAY[L_NA]
    _power_forms(l, s, ws, True)
    W = NODE[l, s]
    mask = 0
    for q in range(N_CH):
        nz = False
        for r in range(na):
            for c in range(na):
                if W[q, r, c] != 0.0:
                    nz = True
        if nz:
            mask |= 1 << q
    HNODE[l, s] = 1 + 2 * mask


# ---------------------------------------------------------------------------------
# quantities on a state
@njit
def _powers4(l, s, ZQ, QP, na, out, q0, q1):
    """Channels ``q0 .. q1-1``: their powers at the four node states ``ZQ[i]`` (length
    ``na``) in the mode of slot ``s``, ``out[i·N_CH + q] = z_i' Q_q z_i`` with
    ``Q_q = QP[l, s, q]`` (:func:`_power_forms`).  The four states go side by side
    (independent sums, each over r and c in order).  (Hot helpers take the arrays they
    read, not the workspace: a tuple argument costs a reference count per member.)"""
    for q in range(q0, q1):
        t0 = t1 = t2 = t3 = 0.0
        for r in range(na):
            a0 = a1 = a2 = a3 = 0.0
            for c in range(na):
                w = QP[l, s, q, r, c]
                a0 += w * ZQ[0, c]
                a1 += w * ZQ[1, c]
                a2 += w * ZQ[2, c]
                a3 += w * ZQ[3, c]
            t0 += ZQ[0, r] * a0
            t1 += ZQ[1, r] * a1
            t2 += ZQ[2, r] * a2
            t3 += ZQ[3, r] * a3
        out[q] = t0
        out[N_CH + q] = t1
        out[2 * N_CH + q] = t2
        out[3 * N_CH + q] = t3


@njit
def _dot(row, z, n):
    s = 0.0
    for c in range(n):
        s += row[c] * z[c]
    return s


# ---------------------------------------------------------------------------------
# Taylor polynomial of the flow
@njit
def _taylor(A, na, ndyn, z0, H, T):
    """``T[k] = (A H)^k z0 / k!``; returns the number of terms K (``z(θH) = Σ_{k<=K}
    T[k] θ^k`` to round-off for θ in [0, 1]) or -1 when not converged in KMAX terms.
    Row ``KMAX + 1`` of ``T`` is scratch (the largest term of each component).  The
    constant part of ``z`` (components ``ndyn ..``) is in ``T[0]`` only: its later rows
    are left unset, and the readers (:func:`_horner`, :func:`_coeffs`) skip them.
    Four dynamic components (one free coordinate and one sine) run at a literal width,
    so that the loops unroll; the same operations as the general path."""
    if ndyn == 4:
        return _taylor_w(A, na, z0, H, T, 4)
    return _taylor_w(A, na, z0, H, T, ndyn)


@njit(inline="always")
def _taylor_w(A, na, z0, H, T, ndyn):
    big = KMAX + 1
    for c in range(na):
        T[0, c] = z0[c]
        T[big, c] = abs(z0[c])
    ok_run = 0
    for k in range(1, KMAX + 1):
        ok = True
        fac = H / k
        for r in range(ndyn):
            acc = 0.0
            if k == 1:  # (the constant part of z: in T[0] only)
                for c in range(na):
                    acc += A[r, c] * T[0, c]
            else:
                for c in range(ndyn):
                    acc += A[r, c] * T[k - 1, c]
            t = acc * fac
            T[k, r] = t
            at = abs(t)
            if at > 1e-17 * T[big, r]:
                ok = False
            if at > T[big, r]:
                T[big, r] = at
        if ok:
            ok_run += 1
            if ok_run >= 2 and k >= 4:
                return k
        else:
            ok_run = 0
    return -1


@njit
def _horner(T, K, theta, na, nd, out):
    """``out[c] = Σ_k T[k, c] θ^k`` (Horner in each component).  The components go
    side by side, the terms outermost: the same operations per component as one Horner
    chain after another (bitwise), written as independent sums.  The constant part
    (components ``nd ..``, nonzero in ``T[0]`` only) is copied.  Four dynamic
    components run at a literal width (as :func:`_taylor`)."""
    if nd == 4:
        _horner_w(T, K, theta, na, out, 4)
    else:
        _horner_w(T, K, theta, na, out, nd)


@njit(inline="always")
def _horner_w(T, K, theta, na, out, nd):
    for c in range(nd):
        out[c] = T[K, c]
    for i in range(K):
        k = K - 1 - i
        for c in range(nd):
            out[c] = out[c] * theta + T[k, c]
    for c in range(nd, na):
        out[c] = T[0, c]


@njit
def _coeffs(ROWS, l, s, j, T, K, na, nd, cf):
    """``cf[k] = Σ_c R[c] T[k, c]`` for k = 0..K with ``R = ROWS[l, s, j]``: the Taylor
    coefficients of the linear function ``R·z`` on the flow.  Summed over c in order
    (as :func:`_dot`), one term after another along the rows of ``T`` (the K + 1 sums
    are independent; no row view is made: a view costs a reference count).  The
    constant part of ``z`` (components ``nd ..``) is in ``T[0]`` only, so it adds to
    ``cf[0]`` only.  Four dynamic components run at a literal width (as :func:`_taylor`;
    with the terms innermost instead, reading ``T`` down its columns, measured 5 %
    slower on an event step)."""
    if nd == 4:
        _coeffs_w(ROWS, l, s, j, T, K, na, cf, 4)
    else:
        _coeffs_w(ROWS, l, s, j, T, K, na, cf, nd)


@njit(inline="always")
def _coeffs_w(ROWS, l, s, j, T, K, na, cf, nd):
    for k in range(K + 1):
        acc = 0.0
        for c in range(nd):
            acc += ROWS[l, s, j, c] * T[k, c]
        cf[k] = acc
    for c in range(nd, na):
        cf[0] += ROWS[l, s, j, c] * T[0, c]


@njit
def _poly(cf, K, theta):
    s = cf[K]
    for k in range(K - 1, -1, -1):
        s = s * theta + cf[k]
    return s


@njit(inline="always")
def _scan8(cf, K, th_end, d):
    """``p(th_end·m/8)`` (``d`` 0) or ``p'(th_end·m/8)`` (``d`` 1) for m = 1..8: the
    scans of the root finder and of :func:`_poly_peak`, as eight independent Horner
    sums in one pass (about one evaluation instead of eight).  Bitwise the scalar
    Horner from the top term (:func:`_poly`, p' with coefficients ``k·cf[k]``)."""
    t1 = th_end * 1 / 8
    t2 = th_end * 2 / 8
    t3 = th_end * 3 / 8
    t4 = th_end * 4 / 8
    t5 = th_end * 5 / 8
    t6 = th_end * 6 / 8
    t7 = th_end * 7 / 8
    t8 = th_end * 8 / 8
    a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = 0.0
    for k in range(K, d - 1, -1):
        c = k * cf[k] if d == 1 else cf[k]
        a1 = a1 * t1 + c
        a2 = a2 * t2 + c
        a3 = a3 * t3 + c
        a4 = a4 * t4 + c
        a5 = a5 * t5 + c
        a6 = a6 * t6 + c
        a7 = a7 * t7 + c
        a8 = a8 * t8 + c
    return (a1, a2, a3, a4, a5, a6, a7, a8)


@njit
def _first_root(cf, K):
    """First θ in (0, 1] where the polynomial ``cf`` (nonnegative at 0 up to round-off)
    becomes negative: the smallest float found with a negative value just after the
    root (Newton from a bracket of an 8-point scan, safeguarded by bisection), or 2.0
    if the polynomial stays nonnegative on the scan (steps resolve the dynamics, so
    the flow is smooth on this scale).  Returns ``(θ, n)`` with ``n`` the number of
    polynomial evaluations after the scan (the cost, a regression guard in the tests)."""
    return _root_in_scan(cf, K, _scan8(cf, K, 1.0, 0))


@njit
def _root_in_scan(cf, K, scan):
    """:func:`_first_root` given the scan's values ``scan`` (:func:`_scan8`)."""
    n_scan = 8
    lo = 0.0
    hi = 0.0
    plo = 0.0
    phi_ = 0.0
    found = False
    for m in range(1, n_scan + 1):
        th = m / n_scan
        p = scan[m - 1]
        if p < 0.0:
            hi = th
            phi_ = p
            found = True
            break
        lo = th
        plo = p
    if not found:
        return 2.0, 0
    # a secant start, or the midpoint where the bracket's low end is itself a zero (an
    # element that has just started to slip: w(0) = 0 exactly) -- Newton would sit there
    th = lo + (hi - lo) * plo / (plo - phi_) if plo > 0.0 else 0.5 * (lo + hi)
    conv = False
    nit = 0
    for _ in range(60):
        nit += 1
        p = cf[K]
        dp = 0.0
        for k in range(K - 1, -1, -1):
            dp = dp * th + p
            p = p * th + cf[k]
        if p < 0.0:
            hi = th
            phi_ = p
        else:
            lo = th
            plo = p
        if hi - lo <= 2.2e-16 * hi:
            conv = True
            break
        nt = th - p / dp if dp != 0.0 else 0.5 * (lo + hi)
        if abs(nt - th) <= 4.4e-16 * abs(th):
            # (before the bracket test: at p = 0 exactly the step is nil and th is the
            # bracket's low end -- halving from there took one bit per iteration)
            th = nt
            conv = True
            break
        if nt <= lo and plo == 0.0 and lo > 0.0:
            # Newton points at the low end, an exact zero already evaluated: the root
            th = lo
            conv = True
            break
        if not (lo < nt < hi):
            # Newton leaves the bracket (a curved p overshoots past a root next to the
            # other end): the secant of the bracket, else its midpoint
            nt = lo + (hi - lo) * plo / (plo - phi_) if plo > 0.0 else 0.5 * (lo + hi)
            if not (lo < nt < hi):
                nt = 0.5 * (lo + hi)
        th = nt
    if not conv:
        for _ in range(80):  # bisection to adjacent floats
            mid = 0.5 * (lo + hi)
            if mid <= lo or mid >= hi:
                break
            nit += 1
            if _poly(cf, K, mid) < 0.0:
                hi = mid
            else:
                lo = mid
        return hi, nit
    # the first float past the root with a negative value
    x = th
    if _poly(cf, K, x) < 0.0:
        for _ in range(16):
            y = np.nextafter(x, -1.0)
            nit += 1
            if y <= 0.0 or _poly(cf, K, y) >= 0.0:
                break
            x = y
    else:
        for _ in range(16):
            x = np.nextafter(x, 2.0)
            nit += 1
            if _poly(cf, K, x) < 0.0:
                break
    return x, nit


# ---------------------------------------------------------------------------------
# mode resolution (the Runge-Kutta kernel's rule on the augmented state)
@njit
def _resolve(l, z, modes, ws):
    """Settle the modes at ``z`` (projected onto the new sticking constraints).
    Returns (status, slot)."""
    LAY = ws[0]
    MT = ws[1]
    SRC = ws[3]
    HAVE = ws[4]
    ROWS = ws[9]
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    ng = LAY[L_NG]
    na = LAY[L_NA]
    iF = LAY[L_IF]
    nfs = LAY[L_NFS]
    M = MT[l]
    WR = SRC[l, 3 * npr + nfs:3 * npr + nfs + ng]
    AP = SRC[l, 2 * npr:3 * npr]
    Z = np.empty(ng, dtype=np.int64)
    nZ = 0
    for e in range(ng):
        w = _dot(WR[e], z, na)
        me = modes[e]
        if z[iF + e] <= 0.0:
            modes[e] = -1 if w < 0.0 else 1
            continue
        if me == 0 or me * w <= 0.0:
            Z[nZ] = e
            nZ += 1
    if nZ == 0:
        mc = mode_code(modes, ng)
        s = _cached(l, mc, LAY, HAVE)
        if s == -2:
            s = _slot(l, mc, ws)
        return (_k.STATUS_OK if s >= 0 else _k.STATUS_LCP), s
    if nZ == 1:
        # one element: the projection without work arrays (bitwise small_inverse's)
        e = Z[0]
        dee = M[_k.I_DEL, e, e]
        if dee != 0.0:
            lam = (1.0 / dee) * _dot(WR[e], z, na)
            for i in range(nf):
                z[nf + i] -= M[_k.I_MINVG, i, e] * lam
        AZ = M[0, :0, :0]
        AZi = AZ
    else:
        AZ = np.empty((nZ, nZ))
        for a in range(nZ):
            for b in range(nZ):
                AZ[a, b] = M[_k.I_DEL, Z[a], Z[b]]
        AZi = np.empty((nZ, nZ))
    if nZ > 1 and _k.small_inverse(AZ, nZ, AZi):
        wz = np.empty(nZ)
        for a in range(nZ):
            wz[a] = _dot(WR[Z[a]], z, na)
        for a in range(nZ):
            lam = 0.0
            for b in range(nZ):
                lam += AZi[a, b] * wz[b]
            for i in range(nf):
                z[nf + i] -= M[_k.I_MINVG, i, Z[a]] * lam
    ncomb = 1
    for a in range(nZ):
        ncomb *= 3
    best_code = -1
    best_viol = np.inf
    for code in range(ncomb):
        c = code
        for a in range(nZ):
            dgt = c % 3
            c //= 3
            modes[Z[a]] = 0 if dgt == 0 else (1 if dgt == 1 else -1)
        # the candidate's rows (kept: a later event tries the same modes again)
        mc = mode_code(modes, ng)
        sl = _cached(l, mc, LAY, HAVE)
        if sl == -2:
            sl = _slot(l, mc, ws)
        if sl < 0:
            continue
        R = ROWS[l, sl]
        viol = 0.0
        for a in range(nZ):
            e = Z[a]
            me = modes[e]
            F = z[iF + e]
            if me == 0:
                ex = abs(_dot(R[nf + e], z, na)) - F
                if ex >= 0.0:
                    viol += ex / F + 1e-300
            else:
                wd = 0.0
                for i in range(nf):
                    wd += M[_k.I_GF, i, e] * _dot(R[i], z, na)
                for p in range(npr):
                    wd += M[_k.I_GP, p, e] * _dot(AP[p], z, na)
                dee = M[_k.I_DEL, e, e]
                if me * wd < -1e-9 * dee * F:
                    viol += -me * wd / (dee * F) if dee > 0 else 1.0
        if viol == 0.0:
            return _k.STATUS_OK, sl
        if viol < best_viol:
            best_viol = viol
            best_code = code
    c = best_code if best_code >= 0 else 0
    for a in range(nZ):
        dgt = c % 3
        c //= 3
        modes[Z[a]] = 0 if dgt == 0 else (1 if dgt == 1 else -1)
    return _k.STATUS_LCP, _slot(l, mode_code(modes, ng), ws)


# ---------------------------------------------------------------------------------
# one interval on the Taylor path, with events
@njit
def _interval(l, z, modes, s, t_a, t_b, ws, en, do_en, met, do_met, counters):
    """Advance ``z`` from ``t_a`` to ``t_b`` on the exact flow, locating events and
    resolving modes; quadratures into ``en`` (energies) / ``met`` (probe integrals) when
    asked.  Returns the slot of the final mode (-1 on failure, status in counters)."""
    LAY = ws[0]
    AM = ws[6]
    ROWS = ws[9]
    SCR = ws[12]
    QP = ws[13]
    nf = LAY[L_NF]
    npr = LAY[L_NP]
    ng = LAY[L_NG]
    na = LAY[L_NA]
    ndyn = LAY[L_NDYN]
    ev0 = nf + ng + npr
    nev = 0
    t = t_a
    zt = SCR[0, S_Z]
    pw = SCR[0, S_PW]
    cf = SCR[0, S_CF]
    ZQ = SCR[0, S_NODES:S_T]
    T = SCR[0, S_T:]
    while t < t_b:
        H = t_b - t
        whole = True
        K = _taylor(AM[l, s], na, ndyn, z, H, T)
        halvings = 0
        while K < 0:
            H *= 0.5
            whole = False
            halvings += 1
            if halvings > 60:
                counters[2] = _k.STATUS_NONFINITE
                return -1
            K = _taylor(AM[l, s], na, ndyn, z, H, T)
        counters[1] += 1
        # earliest event in this piece (loops written out: no array views in here)
        th_ev = 2.0
        jmin = 0
        for j in range(2 * ng):
            if j & 1 and modes[j >> 1] != 0:
                continue  # (a slipping element's second row is the constant 1)
            _coeffs(ROWS, l, s, ev0 + j, T, K, na, ndyn, cf)
            scan = _scan8(cf, K, 1.0, 0)
            if scan[7] < 0.0:  # p(1)
                th, _ = _root_in_scan(cf, K, scan)
                if th < th_ev:
                    th_ev = th
                    jmin = j
        at_end = False  # zt holds the state at th_end already
        if th_ev <= 1.0:
            # the state there must show the event itself (the resolution reads the state,
            # not the polynomial): nudge forward until it does
            dth = 2.2e-16 * th_ev
            for _ in range(48):
                _horner(T, K, th_ev, na, ndyn, zt)
                g = 0.0
                for c in range(na):
                    g += ROWS[l, s, ev0 + jmin, c] * zt[c]
                if g < 0.0 or th_ev >= 1.0:
                    at_end = True
                    break
                th_ev = min(1.0, th_ev + dth)
                dth *= 2.0
        th_end = th_ev if th_ev <= 1.0 else 1.0
        dur = th_end * H
        if do_met:
            # extrema of the probe force inside this piece
            opr = ev0 + 2 * ng
            _coeffs(ROWS, l, s, opr, T, K, na, ndyn, cf)
            _poly_peak(cf, K, th_end, met)
        if do_en or do_met:
            # the states at the nodes, then their powers side by side
            for i in range(N_GL):
                _horner(T, K, GL_X[i] * th_end, na, ndyn, ZQ[i])
            if do_en:
                _powers4(l, s, ZQ, QP, na, pw, 0, 4)
            if do_met:
                _powers4(l, s, ZQ, QP, na, pw, 0, 2)  # (no actuator or input work)
                _powers4(l, s, ZQ, QP, na, pw, 4, N_CH)
            for i in range(N_GL):
                wq = GL_W[i] * dur
                o = i * N_CH
                if do_en:
                    for q in range(4):
                        en[q] += wq * pw[o + q]
                if do_met:
                    met[M_SQ] += wq * pw[o + 4]
                    met[M_FA] += wq * pw[o + 5]
                    met[M_AA] += wq * pw[o + 6]
                    met[M_DISS] += wq * (pw[o] + pw[o + 1])
                    met[M_DUR] += wq
        if not at_end:
            _horner(T, K, th_end, na, ndyn, zt)
        for c in range(na):
            z[c] = zt[c]
        if th_ev > 1.0:
            t = t_b if whole else t + H
            continue
        t = t + dur
        nev += 1
        counters[0] += 1
        if nev > _k.MAX_EVENTS_PER_STEP:
            counters[2] = _k.STATUS_ZENO
            return -1
        st, s = _resolve(l, z, modes, ws)
        if st != _k.STATUS_OK:
            counters[2] = st
            if s < 0:
                return -1
        if do_met:
            _probe_peak(l, s, z, ROWS, LAY, met)
    return s


@njit
def _probe_peak(l, s, z, ROWS, LAY, met):
    o = LAY[L_NF] + LAY[L_NG] + LAY[L_NP] + 2 * LAY[L_NG]
    F = abs(_dot(ROWS[l, s, o], z, LAY[L_NA]))
    if F > met[M_PEAK]:
        met[M_PEAK] = F


@njit
def _refine_peak(l, s, z0, LAY, AM, ROWS, h, SCR, met):
    """Largest |F| of the probe on the exact flow over one step from ``z0`` in slot
    ``s`` (skipped when the step has an event: the event points are sampled anyway)."""
    na = LAY[L_NA]
    ng = LAY[L_NG]
    oev = LAY[L_NF] + ng + LAY[L_NP]
    T = SCR[0, S_T:]
    cf = SCR[0, S_CF]
    K = _taylor(AM[l, s], na, LAY[L_NDYN], z0, h, T)
    if K < 0:
        return
    for j in range(2 * ng):
        _coeffs(ROWS, l, s, oev + j, T, K, na, LAY[L_NDYN], cf)
        if _poly(cf, K, 1.0) < 0.0:
            return
    _coeffs(ROWS, l, s, oev + 2 * ng, T, K, na, LAY[L_NDYN], cf)
    _poly_peak(cf, K, 1.0, met)


@njit
def _poly_peak(cf, K, th_end, met):
    """Largest |p(θ)| at the zeros of p' in [0, th_end] into ``met[M_PEAK]`` (a scan
    for sign changes of p' at nine points, evaluated in one pass, then Newton)."""
    n_scan = 8
    d0 = cf[1] if K >= 1 else 0.0  # p'(0)
    ds = _scan8(cf, K, th_end, 1)
    dprev = d0
    for m in range(1, n_scan + 1):
        th = th_end * m / n_scan
        d = ds[m - 1]
        if d == 0.0 or (d > 0.0) != (dprev > 0.0):
            x = th - 0.5 * th_end / n_scan
            for _ in range(30):
                d1 = 0.0
                d2 = 0.0
                for k in range(K, 0, -1):
                    d1 = d1 * x + k * cf[k]
                for k in range(K, 1, -1):
                    d2 = d2 * x + k * (k - 1) * cf[k]
                if d2 == 0.0:
                    break
                xn = x - d1 / d2
                if abs(xn - x) <= 1e-15:
                    x = xn
                    break
                x = xn
            if 0.0 <= x <= th_end:
                v = abs(_poly(cf, K, x))
                if v > met[M_PEAK]:
                    met[M_PEAK] = v
        dprev = d


@njit
def _affine(l, s, z, LAY, PHI, NODE, ROWS, B, GC, WL, KQ, do_q):
    """What the constant part of ``z`` (1, bounds, forces: fixed between events and
    segments) contributes to a step of slot ``s``: offsets of the propagated rows
    ``B``, of the event functions ``GC``, and the linear ``WL`` and constant ``KQ``
    parts of the channels' quadratic forms (when ``do_q``).  Returns the probe
    force's constant part."""
    na = LAY[L_NA]
    nd = LAY[L_NDYN]
    ng = LAY[L_NG]
    oev = LAY[L_NF] + ng + LAY[L_NP]
    Fm = PHI[l, s]
    Rm = ROWS[l, s]
    for r in range(nd):
        acc = 0.0
        for c in range(nd, na):
            acc += Fm[r, c] * z[c]
        B[r] = acc
    for j in range(2 * ng):
        acc = 0.0
        for c in range(nd, na):
            acc += Rm[oev + j, c] * z[c]
        GC[j] = acc
    if do_q:
        W = NODE[l, s]
        for q in range(N_CH):
            kq = 0.0
            for r in range(na):
                acc = 0.0
                for c in range(nd, na):
                    acc += W[q, r, c] * z[c]
                if r < nd:
                    WL[q, r] = 2.0 * acc
                else:
                    kq += z[r] * acc
            KQ[q] = kq
    acc = 0.0
    for c in range(nd, na):
        acc += Rm[oev + 2 * ng, c] * z[c]
    return acc


@njit
def _run(l, z, zn, modes, s, i_from, i_to, t0, ws, en, do_en, counters, n_sub, rec, out_x,
         out_v, out_a, out_phi, out_mode, out_energy):
    """Whole steps ``i_from .. i_to-1`` (times ``t0 + i·h``): the exact propagator where a
    step has no event, the Taylor path where it has; every ``n_sub``-th step start
    recorded when ``rec``; energies (``do_en``) as the per-step quadratic forms.  One
    function, so that the hot loop calls nothing; the constant part of the state is
    folded in once per mode (:func:`_affine`) and the sine states turn by their 2x2
    rotation.  Four dynamic components (one free coordinate and one sine: the rig, the
    isolator) run at a literal width, so that the step's loops unroll (the same
    operations).  Returns the final slot (-1 on failure, status in ``counters``)."""
    if ws[0][L_NDYN] == 4:
        return _run_w(l, z, zn, modes, s, i_from, i_to, t0, ws, en, do_en, counters, n_sub,
                      rec, out_x, out_v, out_a, out_phi, out_mode, out_energy, 4)
    return _run_w(l, z, zn, modes, s, i_from, i_to, t0, ws, en, do_en, counters, n_sub, rec,
                  out_x, out_v, out_a, out_phi, out_mode, out_energy, ws[0][L_NDYN])


@njit(inline="always")
def _run_w(l, z, zn, modes, s, i_from, i_to, t0, ws, en, do_en, counters, n_sub, rec, out_x,
           out_v, out_a, out_phi, out_mode, out_energy, nd):
    LAY = ws[0]
    HNODE = ws[5]
    PHI = ws[7]
    NODE = ws[8]
    ROWS = ws[9]
    h = ws[10]
    na = LAY[L_NA]
    nf = LAY[L_NF]
    ng = LAY[L_NG]
    nt = LAY[L_NT]
    iT = LAY[L_IT]
    nx = 2 * nf
    oev = nf + ng + LAY[L_NP]
    quad = do_en
    nev = 2 * ng
    B = np.zeros(nd)
    GC = np.zeros(max(nev, 1))
    WL = np.zeros((N_CH, nd))
    KQ = np.zeros(N_CH)
    gv = np.zeros(max(nev, 1))
    met = np.zeros(N_MET)
    act = np.zeros(N_CH, dtype=np.bool_)
    if quad:
        _nodes(l, s, ws)
    Fm = PHI[l, s]
    Rm = ROWS[l, s]
    Wm = NODE[l, s]
    _affine(l, s, z, LAY, PHI, NODE, ROWS, B, GC, WL, KQ, quad)
    mask = HNODE[l, s] >> 1
    for q in range(4):
        act[q] = ((mask >> q) & 1) == 1
    for i in range(i_from, i_to):
        if rec and i % n_sub == 0:
            k = i // n_sub
            for j in range(nf):
                out_x[k, j] = z[j]
                out_v[k, j] = z[nf + j]
                acc = 0.0
                for c in range(na):
                    acc += Rm[j, c] * z[c]
                out_a[k, j] = acc
            for e in range(ng):
                acc = 0.0
                for c in range(na):
                    acc += Rm[nf + e, c] * z[c]
                out_phi[k, e] = acc
                out_mode[k, e] = modes[e]
            for q in range(4):
                out_energy[k, q] = en[q]
        for r in range(nx):
            acc = 0.0
            for c in range(nd):
                acc += Fm[r, c] * z[c]
            zn[r] = acc + B[r]
        for k in range(nt):
            a = iT + 2 * k
            sa = z[a]
            ca = z[a + 1]
            zn[a] = Fm[a, a] * sa + Fm[a, a + 1] * ca
            zn[a + 1] = Fm[a + 1, a] * sa + Fm[a + 1, a + 1] * ca
        g = np.inf
        for j in range(nev):
            acc = 0.0
            for c in range(nd):
                acc += Rm[oev + j, c] * zn[c]
            acc += GC[j]
            if acc < g:
                g = acc
        if g >= 0.0:
            counters[1] += 1
            if quad:
                for q in range(4):
                    if act[q]:
                        tot = 0.0
                        for r in range(nd):
                            acc = 0.0
                            for c in range(nd):
                                acc += Wm[q, r, c] * z[c]
                            tot += z[r] * (acc + WL[q, r])
                        en[q] += tot + KQ[q]
            for c in range(nd):
                z[c] = zn[c]
        else:
            s = _interval(l, z, modes, s, t0 + i * h, t0 + (i + 1) * h, ws, en, do_en, met,
                          False, counters)
            if s < 0:
                return s
            if quad:
                _nodes(l, s, ws)
            Fm = PHI[l, s]
            Rm = ROWS[l, s]
            Wm = NODE[l, s]
            _affine(l, s, z, LAY, PHI, NODE, ROWS, B, GC, WL, KQ, quad)
            mask = HNODE[l, s] >> 1
            for q in range(4):
                act[q] = ((mask >> q) & 1) == 1
        for j in range(nx):
            if not np.isfinite(z[j]):
                counters[2] = _k.STATUS_NONFINITE
                return -1
    return s


@njit
def set_time(l, z, t, ws):
    """The sine states of ``z`` at time ``t`` (exact)."""
    LAY = ws[0]
    TRG = ws[2]
    iT = LAY[L_IT]
    for k in range(LAY[L_NT]):
        arg = TRG[l, k, 0] * t + TRG[l, k, 1]
        z[iT + 2 * k] = math.sin(arg)
        z[iT + 2 * k + 1] = math.cos(arg)


# ---------------------------------------------------------------------------------
# the drop-in segment runner of simulate()
@njit
def run_segment(ws, bounds, uforce, t_start, i0, i1, n_sub, y, mode, out_x, out_v, out_a,
                out_phi, out_mode, out_energy, counters, record_last, px, pv, pa, pphi, pmode,
                pen):
    """As :func:`inerter.engine._kernels.run_segment` (same state ``y``, modes, outputs,
    probes and counters), on the exact propagator.  ``ws`` is a one-lane
    :func:`workspace`; the step is the workspace's."""
    ws = _borrowed(ws)  # (the argument lives for the call)
    LAY = ws[0]
    h = ws[10]
    nf = LAY[L_NF]
    na = LAY[L_NA]
    l = 0
    z = np.zeros(na)
    zn = np.zeros(na)
    _fill_state(l, z, y, bounds, uforce, t_start + i0 * h, ws)
    en = np.zeros(4)
    for q in range(4):
        en[q] = y[2 * nf + q]
    st, s = _resolve(l, z, mode, ws)
    if st != _k.STATUS_OK:
        counters[2] = st
    if s >= 0:
        s = _run(l, z, zn, mode, s, i0, i1, t_start, ws, en, True, counters, n_sub, True, out_x,
                 out_v, out_a, out_phi, out_mode, out_energy)
    for j in range(2 * nf):
        y[j] = z[j]
    for q in range(4):
        y[2 * nf + q] = en[q]
    if s < 0 or counters[2] == _k.STATUS_ZENO or counters[2] == _k.STATUS_NONFINITE:
        return
    _record_row(0, l, s, z, mode, en, ws, px, pv, pa, pphi, pmode, pen)
    if record_last and i1 % n_sub == 0:
        _record_row(i1 // n_sub, l, s, z, mode, en, ws, out_x, out_v, out_a, out_phi,
                    out_mode, out_energy)


@njit
def _record_row(k, l, s, z, modes, en, ws, out_x, out_v, out_a, out_phi, out_mode, out_energy):
    LAY = ws[0]
    ROWS = ws[9]
    nf = LAY[L_NF]
    ng = LAY[L_NG]
    na = LAY[L_NA]
    R = ROWS[l, s]
    for j in range(nf):
        out_x[k, j] = z[j]
        out_v[k, j] = z[nf + j]
        out_a[k, j] = _dot(R[j], z, na)
    for e in range(ng):
        out_phi[k, e] = _dot(R[nf + e], z, na)
        out_mode[k, e] = modes[e]
    for q in range(4):
        out_energy[k, q] = en[q]


# ---------------------------------------------------------------------------------
# the batch kernel of sweeps: steady-state probe integrals, lanes side by side
@njit
def _fill_state(l, z, y, bounds, uforce, t, ws):
    """The augmented state at time ``t`` from the engine's state ``y`` (x, v), the bounds
    and the controlled forces."""
    LAY = ws[0]
    for c in range(z.shape[0]):
        z[c] = 0.0
    for j in range(2 * LAY[L_NF]):
        z[j] = y[j]
    z[LAY[L_IONE]] = 1.0
    for e in range(LAY[L_NG]):
        z[LAY[L_IF] + e] = bounds[e]
    for j in range(LAY[L_NU]):
        z[LAY[L_IU] + j] = uforce[j]
    set_time(l, z, t, ws)


@njit
def _lane_init(l, z, modes, y0, bounds, uforce, t0, ws, counters):
    LAY = ws[0]
    _fill_state(l, z, y0, bounds, uforce, t0, ws)
    # an element not yet given a mode slips in the direction of its relative velocity
    # (0: at rest, settled by the resolution), as simulate() starts its runs
    npr = LAY[L_NP]
    o = 3 * npr + LAY[L_NFS]
    SRC = ws[3]
    for e in range(LAY[L_NG]):
        if modes[e] == 0:
            w = _dot(SRC[l, o + e], z, z.shape[0])
            modes[e] = 1 if w > 0.0 else (-1 if w < 0.0 else 0)
    st, s = _resolve(l, z, modes, ws)
    if st != _k.STATUS_OK:
        counters[2] = st
    return s


@njit(inline="always")
def _lanes_rows(P, Z, B, out, nr, nl, w):
    """``out[r, l] = Σ_{c<w} P[r, c, l] Z[c, l] + B[r, l]``, lanes innermost.  Called with
    a literal width ``w`` (arrays zero-padded to it) the column loop unrolls and the
    lane loop is vectorised; the sum runs over c in order, as in the scalar step."""
    for r in range(nr):
        for l in range(nl):
            acc = 0.0
            for c in range(w):
                acc += P[r, c, l] * Z[c, l]
            out[r, l] = acc + B[r, l]


@njit(inline="always")
def _lanes_min_rows(P, Z, B, out, nr, nl, w):
    """``out[l] = min_r (Σ_{c<w} P[r, c, l] Z[c, l] + B[r, l])`` (see :func:`_lanes_rows`)."""
    for l in range(nl):
        out[l] = np.inf
    for r in range(nr):
        for l in range(nl):
            acc = 0.0
            for c in range(w):
                acc += P[r, c, l] * Z[c, l]
            out[l] = min(out[l], acc + B[r, l])


@njit(inline="always")
def _lanes_quad(WQ, WLQ, KQQ, Z, WIN, ACC, nl, w):
    """``ACC[q, l] += WIN[l] (z' W_q z + WL_q z + K_q)`` for the four window channels."""
    for q in range(4):
        for l in range(nl):
            tot = 0.0
            for r in range(w):
                acc = 0.0
                for c in range(w):
                    acc += WQ[q, r, c, l] * Z[c, l]
                tot += Z[r, l] * (acc + WLQ[q, r, l])
            ACC[q, l] += WIN[l] * (tot + KQQ[q, l])


@njit
def _load_lane(l, s, z, LAY, PHI, NODE, ROWS, PS, BS, RS, GS, GC, PRS, PRC, WQ, WLQ, KQQ, B,
               GCl, WL, KQ, quad):
    """Lane ``l``'s propagator, offsets, rotations, event rows, probe row and (``quad``)
    window quadratic forms of slot ``s`` (built: :func:`_nodes`) into the lane-minor
    arrays of the vectorised loop: the scalar loop's very numbers."""
    nd = LAY[L_NDYN]
    nx = 2 * LAY[L_NF]
    iT = LAY[L_IT]
    o = LAY[L_NF] + LAY[L_NG] + LAY[L_NP]
    PRC[0, l] = _affine(l, s, z, LAY, PHI, NODE, ROWS, B, GCl, WL, KQ, quad)
    for r in range(nx):
        for c in range(nd):
            PS[r, c, l] = PHI[l, s, r, c]
        BS[r, l] = B[r]
    for k in range(LAY[L_NT]):
        a = iT + 2 * k
        RS[k, 0, l] = PHI[l, s, a, a]
        RS[k, 1, l] = PHI[l, s, a, a + 1]
        RS[k, 2, l] = PHI[l, s, a + 1, a]
        RS[k, 3, l] = PHI[l, s, a + 1, a + 1]
    for j in range(2 * LAY[L_NG]):
        for c in range(nd):
            GS[j, c, l] = ROWS[l, s, o + j, c]
        GC[j, l] = GCl[j]
    for c in range(nd):
        PRS[0, c, l] = ROWS[l, s, o + 2 * LAY[L_NG], c]
    if quad:
        # window channels: dissipation (damping + friction), F^2, F a, a^2
        W = NODE[l, s]
        for r in range(nd):
            for c in range(nd):
                WQ[0, r, c, l] = W[0, r, c] + W[1, r, c]
                WQ[1, r, c, l] = W[4, r, c]
                WQ[2, r, c, l] = W[5, r, c]
                WQ[3, r, c, l] = W[6, r, c]
            WLQ[0, r, l] = WL[0, r] + WL[1, r]
            WLQ[1, r, l] = WL[4, r]
            WLQ[2, r, l] = WL[5, r]
            WLQ[3, r, l] = WL[6, r]
        KQQ[0, l] = KQ[0] + KQ[1]
        KQQ[1, l] = KQ[4]
        KQQ[2, l] = KQ[5]
        KQQ[3, l] = KQ[6]


@njit
def _block(P2, IX2, ng, bounds2, uforce2, y02, mode2, MC2, t0, h, n_steps, i_win, t_win,
           met2, counters2):
    """One block of lanes, every step vectorised: the scalar step with the lanes
    innermost (lane-minor arrays, branch-free), including the window's quadratures and
    peak tracking.  A lane whose step ends with a negative event function, or whose
    window starts inside the step, is redone from its step start on the exact event
    path; so every lane follows its single run's arithmetic exactly."""
    nl = P2.shape[0]
    own = workspace(P2, IX2, ng, h, MC2)
    ws = _borrowed(own)  # (own stays in use to the end)
    LAY = ws[0]
    HNODE = ws[5]
    AM = ws[6]
    PHI = ws[7]
    NODE = ws[8]
    ROWS = ws[9]
    SCR = ws[12]
    na = LAY[L_NA]
    nd = LAY[L_NDYN]
    nx = 2 * LAY[L_NF]
    nt = LAY[L_NT]
    iT = LAY[L_IT]
    nev = 2 * LAY[L_NG]
    # the step's rows are zero-padded to a width of 4 or 8 (a literal in the loops
    # below, so they unroll and vectorise over the lanes); wider networks run at nd
    ndp = 4 if nd <= 4 else (8 if nd <= 8 else nd)
    Z = np.zeros((max(na, ndp), nl))
    ZN = np.zeros((ndp, nl))
    ZP = np.zeros((nd, nl))
    ZPP = np.zeros((nd, nl))
    FC = np.zeros(nl)
    FP = np.zeros(nl)
    FPP = np.zeros(nl)
    # the arrays handed to helpers on the event path, as views that hold no reference
    # (borrow); their owners, in keep, live to the end
    keep = (np.zeros((nx, ndp, nl)), np.zeros((nx, nl)), np.zeros((max(nt, 1), 4, nl)),
            np.zeros((max(nev, 1), ndp, nl)), np.zeros((max(nev, 1), nl)),
            np.zeros((1, ndp, nl)), np.zeros((1, nl)), np.zeros((4, ndp, ndp, nl)),
            np.zeros((4, ndp, nl)), np.zeros((4, nl)), np.zeros(nd), np.zeros(max(nev, 1)),
            np.zeros((N_CH, nd)), np.zeros(N_CH), np.zeros(na), np.zeros(4))
    PS = borrow(keep[0])  # propagator rows
    BS = borrow(keep[1])  # their offsets
    RS = borrow(keep[2])  # sine rotations
    GS = borrow(keep[3])  # event rows
    GC = borrow(keep[4])  # their offsets
    PRS = borrow(keep[5])  # probe row
    PRC = borrow(keep[6])  # its offset
    WQ = borrow(keep[7])  # window channels' quadratic,
    WLQ = borrow(keep[8])  # linear
    KQQ = borrow(keep[9])  # and constant parts
    B = borrow(keep[10])
    GCl = borrow(keep[11])
    WL = borrow(keep[12])
    KQ = borrow(keep[13])
    zl = borrow(keep[14])
    en = borrow(keep[15])
    met2 = borrow(met2)  # (arguments: alive for the call)
    counters2 = borrow(counters2)
    mode2 = borrow(mode2)
    FV = np.zeros((1, nl))
    ACC = np.zeros((5, nl))
    PEAK = np.zeros(nl)
    GM = np.zeros(nl)
    WIN = np.zeros(nl)
    UP = np.zeros(nl, dtype=np.bool_)
    slots = np.zeros(nl, dtype=np.int64)
    sP = np.zeros(nl, dtype=np.int64)
    sPP = np.zeros(nl, dtype=np.int64)
    dead = np.zeros(nl, dtype=np.bool_)
    i_first = n_steps
    for l in range(nl):
        if i_win[l] < i_first:
            i_first = i_win[l]
    for l in range(nl):
        s = _lane_init(l, zl, mode2[l], y02[l], bounds2[l], uforce2[l], t0, ws, counters2[l])
        slots[l] = s
        for c in range(na):
            Z[c, l] = zl[c]
        if s < 0:
            dead[l] = True
        else:
            if i_first == 0 and HNODE[l, s] == 0:
                _nodes(l, s, ws)
            _load_lane(l, s, zl, LAY, PHI, NODE, ROWS, PS, BS, RS, GS, GC, PRS, PRC, WQ, WLQ,
                       KQQ, B, GCl, WL, KQ, i_first == 0)
    for i in range(n_steps):
        inwin = i >= i_first
        if i == i_first and i > 0:
            # the window's quadratic forms from here on
            for l in range(nl):
                if not dead[l]:
                    for c in range(na):
                        zl[c] = Z[c, l]
                    if HNODE[l, slots[l]] == 0:
                        _nodes(l, slots[l], ws)
                    _load_lane(l, slots[l], zl, LAY, PHI, NODE, ROWS, PS, BS, RS, GS, GC, PRS,
                               PRC, WQ, WLQ, KQQ, B, GCl, WL, KQ, True)
        if ndp == 4:
            _lanes_rows(PS, Z, BS, ZN, nx, nl, 4)
        elif ndp == 8:
            _lanes_rows(PS, Z, BS, ZN, nx, nl, 8)
        else:
            _lanes_rows(PS, Z, BS, ZN, nx, nl, ndp)
        for k in range(nt):
            a = iT + 2 * k
            for l in range(nl):
                sa = Z[a, l]
                ca = Z[a + 1, l]
                ZN[a, l] = RS[k, 0, l] * sa + RS[k, 1, l] * ca
                ZN[a + 1, l] = RS[k, 2, l] * sa + RS[k, 3, l] * ca
        if ndp == 4:
            _lanes_min_rows(GS, ZN, GC, GM, nev, nl, 4)
        elif ndp == 8:
            _lanes_min_rows(GS, ZN, GC, GM, nev, nl, 8)
        else:
            _lanes_min_rows(GS, ZN, GC, GM, nev, nl, ndp)
        if inwin:
            # quadratures of the lanes inside their window on an event-free step
            for l in range(nl):
                WIN[l] = 1.0 if (i > i_win[l]) & (GM[l] >= 0.0) else 0.0
            if ndp == 4:
                _lanes_quad(WQ, WLQ, KQQ, Z, WIN, ACC, nl, 4)
            elif ndp == 8:
                _lanes_quad(WQ, WLQ, KQQ, Z, WIN, ACC, nl, 8)
            else:
                _lanes_quad(WQ, WLQ, KQQ, Z, WIN, ACC, nl, ndp)
            for l in range(nl):
                ACC[4, l] += WIN[l] * h
        nbad = 0
        for l in range(nl):
            nbad += (GM[l] < 0.0) | (i == i_win[l])
        if nbad > 0:
            for l in range(nl):
                if dead[l] or not ((GM[l] < 0.0) or (i == i_win[l])):
                    continue
                for c in range(na):
                    zl[c] = Z[c, l]
                s = slots[l]
                met = met2[l]
                cnt = counters2[l]
                ta = t0 + i * h
                if i == i_win[l]:
                    s = _interval(l, zl, mode2[l], s, ta, t_win[l], ws, en, False, met, False,
                                  cnt)
                    if s >= 0:
                        _probe_peak(l, s, zl, ROWS, LAY, met)
                        s = _interval(l, zl, mode2[l], s, t_win[l], ta + h, ws, en, False, met,
                                      True, cnt)
                else:
                    s = _interval(l, zl, mode2[l], s, ta, ta + h, ws, en, False, met,
                                  i > i_win[l], cnt)
                if s < 0:
                    dead[l] = True
                    continue
                for c in range(nd):
                    ZN[c, l] = zl[c]
                slots[l] = s
                if inwin and HNODE[l, s] == 0:
                    _nodes(l, s, ws)
                _load_lane(l, s, zl, LAY, PHI, NODE, ROWS, PS, BS, RS, GS, GC, PRS, PRC, WQ,
                           WLQ, KQQ, B, GCl, WL, KQ, inwin)
        for c in range(nd):
            for l in range(nl):
                Z[c, l] = ZN[c, l]
        if inwin:
            # |F| at the step ends; at a local maximum of the samples that comes near the
            # largest so far, the true maximum is sought on the exact flow of the two
            # steps around that sample (ringing makes peaks of nearly equal height).  The
            # step holding the window start has its pieces searched in _interval.
            if ndp == 4:
                _lanes_rows(PRS, Z, PRC, FV, 1, nl, 4)
            elif ndp == 8:
                _lanes_rows(PRS, Z, PRC, FV, 1, nl, 8)
            else:
                _lanes_rows(PRS, Z, PRC, FV, 1, nl, ndp)
            for l in range(nl):
                f = abs(FV[0, l])
                FC[l] = f
                # (branch-free: & of the tests, a select for the running maximum)
                UP[l] = ((i - 2 >= i_win[l]) & (FP[l] >= FPP[l]) & (FP[l] > f)
                         & (FP[l] >= 0.998 * max(PEAK[l], met2[l, M_PEAK])))
                PEAK[l] = f if (i >= i_win[l]) & (f > PEAK[l]) else PEAK[l]
            for l in range(nl):
                if UP[l] and not dead[l]:
                    for c in range(nd, na):
                        zl[c] = Z[c, l]
                    for c in range(nd):
                        zl[c] = ZPP[c, l]
                    _refine_peak(l, sPP[l], zl, LAY, AM, ROWS, h, SCR, met2[l])
                    for c in range(nd):
                        zl[c] = ZP[c, l]
                    _refine_peak(l, sP[l], zl, LAY, AM, ROWS, h, SCR, met2[l])
                    counters2[l, 3] += 1
        if i + 1 >= i_first:
            for c in range(nd):
                for l in range(nl):
                    ZPP[c, l] = ZP[c, l]
                    ZP[c, l] = Z[c, l]
            for l in range(nl):
                FPP[l] = FP[l]
                FP[l] = FC[l]
                sPP[l] = sP[l]
                sP[l] = slots[l]
    for l in range(nl):
        counters2[l, 1] += n_steps
        if dead[l]:
            continue
        met = met2[l]
        met[M_DISS] += ACC[0, l]
        met[M_SQ] += ACC[1, l]
        met[M_FA] += ACC[2, l]
        met[M_AA] += ACC[3, l]
        met[M_DUR] += ACC[4, l]
        if PEAK[l] > met[M_PEAK]:
            met[M_PEAK] = PEAK[l]
        for c in range(na):
            zl[c] = Z[c, l]
        for c in range(nx):
            if not np.isfinite(zl[c]):
                counters2[l, 2] = _k.STATUS_NONFINITE
            y02[l, c] = zl[c]
        # the last step: its maximum has no later sample to show it
        for c in range(nd):
            zl[c] = ZPP[c, l]
        _refine_peak(l, sPP[l], zl, LAY, AM, ROWS, h, SCR, met)
    own[0][0] = LAY[0]  # (own and keep in use to here: the views are valid while they live)
    keep[0][0, 0, 0] = PS[0, 0, 0]


@njit(parallel=True)
def run_batch(P2, IX2, ng, bounds2, uforce2, t_start, h, n_steps, n_sub, y2, mode2, out_x3,
              out_v3, out_a3, out_phi3, out_mode3, out_energy3, counters2, px3, pv3, pa3,
              pphi3, pmode3, pen3):
    """:func:`run_segment` over many runs of one structure, one per thread slot."""
    nb = y2.shape[0]
    i0 = n_steps - n_steps
    last = n_steps >= i0
    for r in prange(nb):
        MC = np.zeros((1, 2, 3 * (IX2[r, _k.H_NF] + IX2[r, _k.H_NP]) + ng + IX2[r, _k.H_NU]))
        ws = workspace(P2[r:r + 1], IX2[r:r + 1], ng, h, MC)
        run_segment(ws, bounds2[r], uforce2[r], t_start, i0, n_steps, n_sub, y2[r], mode2[r],
                    out_x3[r], out_v3[r], out_a3[r], out_phi3[r], out_mode3[r], out_energy3[r],
                    counters2[r], last, px3[r], pv3[r], pa3[r], pphi3[r], pmode3[r], pen3[r])


@njit(parallel=True)
def sweep_batch(P2, IX2, ng, bounds2, uforce2, y02, mode2, MC2, t0, h, n_steps, t_win, met2,
                counters2):
    """Runs ``r = 0 .. nb-1`` in blocks of ``LANES``, over every core.  Per run: probe
    integrals over ``[t_win[r], t0 + n_steps·h]`` into ``met2[r]`` (peak |F| on the
    steps and events, ∫F², dissipated energy, ∫F·a, ∫a², duration)."""
    nb = P2.shape[0]
    nblk = (nb + LANES - 1) // LANES
    i_win = np.empty(nb, dtype=np.int64)
    for r in range(nb):
        if t_win[r] < t0:
            t_win[r] = t0
        k = int(math.floor((t_win[r] - t0) / h))
        if k < 0:
            k = 0
        if k > n_steps - 1:
            k = n_steps - 1
        i_win[r] = k
    for it in prange(nblk):
        # blocks are sorted by window start (so by cost); take them from both ends
        # alternately, so that each thread's share of a static schedule is a mix
        b = it // 2 if it % 2 == 0 else nblk - 1 - it // 2
        r0 = b * LANES
        r1 = min(nb, r0 + LANES)
        _block(P2[r0:r1], IX2[r0:r1], ng, bounds2[r0:r1], uforce2[r0:r1], y02[r0:r1],
               mode2[r0:r1], MC2[r0:r1], t0, h, n_steps, i_win[r0:r1], t_win[r0:r1],
               met2[r0:r1], counters2[r0:r1])
