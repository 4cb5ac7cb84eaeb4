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
The kernels read the constant data of a network from two flat arrays, so that a hot
function takes few arrays (every array passed to a non-inlined numba function costs
a reference-count increment and decrement):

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

The kernels copy the header into a tuple (``_head``) once per segment.

Work of one run lives in per-slot arrays: slot ``st < ns`` holds Runge-Kutta stage
``st``, slot ``ns`` the right-hand side at the end of the step just taken (which gives
the event function there) and slot ``ns + 1`` the right-hand side at the current
state (what is recorded, the event function at the step start, and stage 0 of the
next step when ``C[0] == 0``).  The slot ``ns + 1`` is kept valid across steps: after a
step without event it is the end slot of that step, so no evaluation is repeated.
The time-dependent sources of a step are evaluated for all its stages up front
(``SRC``, ``FQ``); stages at bitwise equal times share one evaluation.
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
    mats = [np.ascontiguousarray(m, dtype=np.float64) for m in mats]
    nf = mats[I_MINV].shape[0]
    npr = int(np.asarray(src_kind).shape[0])
    nfr = int(np.asarray(kinematic).shape[0])
    nu = mats[I_UF].shape[1]
    nfs = int(np.asarray(fsrc_kind).shape[0])
    head = np.zeros(N_HEAD, dtype=np.int64)
    head[H_NF], head[H_NP], head[H_NFR], head[H_NU], head[H_NFS] = nf, npr, nfr, nu, nfs
    chunks = []
    off = 0
    for k, m in enumerate(mats):
        head[H_OMAT + k] = off
        head[H_NZ + k] = 1 if np.any(m != 0.0) else 0
        chunks.append(m.ravel())
        off += m.size
    head[H_OSPAR] = off
    chunks.append(np.asarray(src_par, dtype=np.float64).reshape(npr * N_SRC_PAR))
    off += npr * N_SRC_PAR
    head[H_OFSPAR] = off
    chunks.append(np.asarray(fsrc_par, dtype=np.float64).reshape(nfs * N_SRC_PAR))
    off += nfs * N_SRC_PAR
    head[H_OTAB] = off
    chunks.append(np.asarray(table, dtype=np.float64).ravel())
    head[H_XSK] = N_HEAD
    head[H_XFK] = N_HEAD + npr
    head[H_XKIN] = N_HEAD + npr + nfs
    P = np.ascontiguousarray(np.concatenate(chunks))
    IX = np.ascontiguousarray(np.concatenate([
        head,
        np.asarray(src_kind, dtype=np.int64).reshape(npr),
        np.asarray(fsrc_kind, dtype=np.int64).reshape(nfs),
        np.asarray(kinematic, dtype=np.int64).reshape(nfr),
    ]).astype(np.int64))
    return P, IX


@njit(inline="always")
def _head(IX):
    """The header of ``IX`` as a tuple (a value: free to pass around)."""
    return (IX[0], IX[1], IX[2], IX[3], IX[4], IX[5], IX[6], IX[7], IX[8], IX[9], IX[10],
            IX[11], IX[12], IX[13], IX[14], IX[15], IX[16], IX[17], IX[18], IX[19], IX[20],
            IX[21], IX[22], IX[23], IX[24], IX[25], IX[26], IX[27], IX[28], IX[29], IX[30],
            IX[31], IX[32], IX[33], IX[34], IX[35], IX[36], IX[37], IX[38], IX[39], IX[40],
            IX[41], IX[42], IX[43], IX[44], IX[45], IX[46], IX[47], IX[48])


# ---------------------------------------------------------------------------
# sources
@njit(inline="always")
def _src_eval(kind, par, po, table, to, t):
    """Displacement, velocity and acceleration of the source with parameters
    ``par[po: po + N_SRC_PAR]`` (table offsets relative to ``table[to:]``) at ``t``."""
    if kind == SRC_CONSTANT:
        return par[po], 0.0, 0.0
    if kind == SRC_SINE:
        amp = par[po]
        om = par[po + 1]
        arg = om * t + par[po + 2]
        s = math.sin(arg)
        c = math.cos(arg)
        return par[po + 3] + amp * s, amp * om * c, -amp * om * om * s
    if kind == SRC_RAMP:
        # x = x0 + v0 (t - t0) + a0 (t - t0)^2 / 2 for t >= t0 (x0 before)
        dt = t - par[po + 3]
        if dt <= 0.0:
            return par[po], 0.0, 0.0
        return (par[po] + par[po + 1] * dt + 0.5 * par[po + 2] * dt * dt,
                par[po + 1] + par[po + 2] * dt, par[po + 2])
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


@njit(inline="always")
def _sources_into(t, P, IX, hd, SRC, FQ, sl):
    """All sources at ``t`` into slot ``sl``: ``SRC[sl, 3p:3p+3] = (xp, vp, ap)`` of
    prescribed coordinate ``p``, ``FQ[sl, q]`` the value of applied force ``q``."""
    ospar = hd[H_OSPAR]
    otab = hd[H_OTAB]
    xsk = hd[H_XSK]
    for p in range(hd[H_NP]):
        x, v, a = _src_eval(IX[xsk + p], P, ospar + N_SRC_PAR * p, P, otab, t)
        SRC[sl, 3 * p] = x
        SRC[sl, 3 * p + 1] = v
        SRC[sl, 3 * p + 2] = a
    ofspar = hd[H_OFSPAR]
    xfk = hd[H_XFK]
    for q in range(hd[H_NFS]):
        fq, _, _ = _src_eval(IX[xfk + q], P, ofspar + N_SRC_PAR * q, P, otab, t)
        FQ[sl, q] = fq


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
# right-hand side and event function
@njit(inline="always")
def _rhs_core(P, IX, hd, bounds, uforce, mode, S, nS, WS, Y, yr, sl, K, PH, AC, SRC, FQ,
              r, bS):
    """Right-hand side of the current mode at the state ``Y[yr, :2nf]`` with the
    sources of slot ``sl`` (``SRC[sl]``, ``FQ[sl]``): the derivative into ``K[sl]``, all
    friction forces into ``PH[sl]`` and the free accelerations into ``AC[sl]``.

    Terms of structurally zero matrices are skipped (they add exact zeros); the
    others are summed in the order of the dense formulas."""
    nf = hd[H_NF]
    npr = hd[H_NP]
    nfr = hd[H_NFR]
    nu = hd[H_NU]
    nfs = hd[H_NFS]
    oMinv = hd[H_OMAT + I_MINV]
    oCff = hd[H_OMAT + I_CFF]
    oKff = hd[H_OMAT + I_KFF]
    oMfp = hd[H_OMAT + I_MFP]
    oCfp = hd[H_OMAT + I_CFP]
    oKfp = hd[H_OMAT + I_KFP]
    oGf = hd[H_OMAT + I_GF]
    oGp = hd[H_OMAT + I_GP]
    oUf = hd[H_OMAT + I_UF]
    oUp = hd[H_OMAT + I_UP]
    oMpf = hd[H_OMAT + I_MPF]
    oMpp = hd[H_OMAT + I_MPP]
    oCpf = hd[H_OMAT + I_CPF]
    oCpp = hd[H_OMAT + I_CPP]
    oKpf = hd[H_OMAT + I_KPF]
    oKpp = hd[H_OMAT + I_KPP]
    oMinvG = hd[H_OMAT + I_MINVG]
    oFsF = hd[H_OMAT + I_FSF]
    zCff = hd[H_NZ + I_CFF] != 0
    zKff = hd[H_NZ + I_KFF] != 0
    zMfp = hd[H_NZ + I_MFP] != 0
    zCfp = hd[H_NZ + I_CFP] != 0
    zKfp = hd[H_NZ + I_KFP] != 0
    zMpf = hd[H_NZ + I_MPF] != 0
    zMpp = hd[H_NZ + I_MPP] != 0
    zCpf = hd[H_NZ + I_CPF] != 0
    zCpp = hd[H_NZ + I_CPP] != 0
    zKpf = hd[H_NZ + I_KPF] != 0
    zKpp = hd[H_NZ + I_KPP] != 0
    xkin = hd[H_XKIN]
    # r = -(Cff v + Kff x) - (Mfp ap + Cfp vp + Kfp xp) - Uf u
    for i in range(nf):
        s = 0.0
        if zCff or zKff:
            for j in range(nf):
                q = 0.0
                if zCff:
                    q = P[oCff + i * nf + j] * Y[yr, nf + j]
                if zKff:
                    q = q + P[oKff + i * nf + j] * Y[yr, j]
                s -= q
        if zMfp or zCfp or zKfp:
            for p in range(npr):
                q = 0.0
                if zMfp:
                    q = P[oMfp + i * npr + p] * SRC[sl, 3 * p + 2]
                if zCfp:
                    q = q + P[oCfp + i * npr + p] * SRC[sl, 3 * p + 1]
                if zKfp:
                    q = q + P[oKfp + i * npr + p] * SRC[sl, 3 * p]
                s -= q
        for j in range(nu):
            s -= P[oUf + i * nu + j] * uforce[j]
        r[i] = s
    # applied forces
    pin_force = 0.0
    for q in range(nfs):
        fq = FQ[sl, q]
        for i in range(nf):
            c = P[oFsF + i * nfs + q]
            if c != 0.0:
                r[i] += c * fq
                pin_force += c * fq * Y[yr, nf + i]
    # slipping (and kinematic) friction forces
    for e in range(nfr):
        me = mode[e]
        f = 0.0
        if me != 0:
            f = me * bounds[e]
        PH[sl, e] = f
        if me != 0 and IX[xkin + e] == 0:
            for i in range(nf):
                r[i] -= P[oGf + i * nfr + e] * f
    # sticking forces from the constraints w_S' = 0
    if nS > 0:
        for k in range(nS):
            e = S[k]
            s = 0.0
            for i in range(nf):
                s += P[oMinvG + i * nfr + e] * r[i]
            for p in range(npr):
                s += P[oGp + p * nfr + e] * SRC[sl, 3 * p + 2]
            bS[k] = s
        for k in range(nS):
            s = 0.0
            for m in range(nS):
                s += WS[k, m] * bS[m]
            PH[sl, S[k]] = s
        for k in range(nS):
            e = S[k]
            f = PH[sl, e]
            for i in range(nf):
                r[i] -= P[oGf + i * nfr + e] * f
    for i in range(nf):
        s = 0.0
        for j in range(nf):
            s += P[oMinv + i * nf + j] * r[j]
        AC[sl, i] = s
        K[sl, i] = Y[yr, nf + i]
        K[sl, nf + i] = s
    # --- power terms -----------------------------------------------------------
    pd = 0.0
    if zCff or zCfp:
        for i in range(nf):
            vi = Y[yr, nf + i]
            if zCff:
                for j in range(nf):
                    pd += vi * P[oCff + i * nf + j] * Y[yr, nf + j]
            if zCfp:
                for p in range(npr):
                    pd += 2.0 * vi * P[oCfp + i * npr + p] * SRC[sl, 3 * p + 1]
    if zCpp:
        for p in range(npr):
            for q in range(npr):
                pd += SRC[sl, 3 * p + 1] * P[oCpp + p * npr + q] * SRC[sl, 3 * q + 1]
    pf = 0.0
    for e in range(nfr):
        w = 0.0
        for i in range(nf):
            w += P[oGf + i * nfr + e] * Y[yr, nf + i]
        for p in range(npr):
            w += P[oGp + p * nfr + e] * SRC[sl, 3 * p + 1]
        pf += PH[sl, e] * w
    pu = 0.0
    for j in range(nu):
        w = 0.0
        for i in range(nf):
            w += P[oUf + i * nu + j] * Y[yr, nf + i]
        for p in range(npr):
            w += P[oUp + p * nu + j] * SRC[sl, 3 * p + 1]
        pu += uforce[j] * w
    pin = pin_force
    for p in range(npr):
        fp = 0.0
        if zMpf or zCpf or zKpf:
            for i in range(nf):
                q = 0.0
                if zMpf:
                    q = P[oMpf + p * nf + i] * AC[sl, i]
                if zCpf:
                    q = q + P[oCpf + p * nf + i] * Y[yr, nf + i]
                if zKpf:
                    q = q + P[oKpf + p * nf + i] * Y[yr, i]
                fp += q
        if zMpp or zCpp or zKpp:
            for m in range(npr):
                q = 0.0
                if zMpp:
                    q = P[oMpp + p * npr + m] * SRC[sl, 3 * m + 2]
                if zCpp:
                    q = q + P[oCpp + p * npr + m] * SRC[sl, 3 * m + 1]
                if zKpp:
                    q = q + P[oKpp + p * npr + m] * SRC[sl, 3 * m]
                fp += q
        for e in range(nfr):
            fp += P[oGp + p * nfr + e] * PH[sl, e]
        for j in range(nu):
            fp += P[oUp + p * nu + j] * uforce[j]
        pin += fp * SRC[sl, 3 * p + 1]
    b = 2 * nf
    K[sl, b] = pd
    K[sl, b + 1] = pf
    K[sl, b + 2] = pu
    K[sl, b + 3] = pin


@njit(inline="always")
def _relv(P, hd, e, Y, yr, SRC, sl):
    """Relative velocity of friction element ``e`` at the state ``Y[yr]`` with the
    sources of slot ``sl``."""
    nf = hd[H_NF]
    nfr = hd[H_NFR]
    oGf = hd[H_OMAT + I_GF]
    oGp = hd[H_OMAT + I_GP]
    w = 0.0
    for i in range(nf):
        w += P[oGf + i * nfr + e] * Y[yr, nf + i]
    for p in range(hd[H_NP]):
        w += P[oGp + p * nfr + e] * SRC[sl, 3 * p + 1]
    return w


@njit(inline="always")
def _event_g(P, IX, hd, bounds, mode, Y, yr, sl, PH, SRC):
    """Smallest event function over the friction elements at the state ``Y[yr]``
    (forces ``PH[sl]`` and sources ``SRC[sl]`` of the right-hand side there); an event
    is where it first becomes negative.  Slipping: ``s * w``; sticking: ``F - |phi|``;
    a kinematic element at rest: ``-|w|``."""
    xkin = hd[H_XKIN]
    g = np.inf
    for e in range(hd[H_NFR]):
        if bounds[e] <= 0.0:
            continue
        if mode[e] != 0:
            ge = mode[e] * _relv(P, hd, e, Y, yr, SRC, sl)
        elif IX[xkin + e] != 0:
            ge = -abs(_relv(P, hd, e, Y, yr, SRC, sl))
        else:
            ge = bounds[e] - abs(PH[sl, e])
        if ge < g:
            g = ge
    return g


@njit
def rhs_at(t, y, sl, P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, K, PH, AC, SRC, FQ,
           r, bS):
    """Right-hand side of the current mode at ``(t, y)`` into slot ``sl`` (sources
    evaluated; ``YB[0]`` used as scratch).  The off-the-hot-path form."""
    _sources_into(t, P, IX, hd, SRC, FQ, sl)
    for j in range(2 * hd[H_NF]):
        YB[0, j] = y[j]
    _rhs_core(P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, 0, sl, K, PH, AC, SRC, FQ, r,
              bS)


# ---------------------------------------------------------------------------
# events
@njit
def resolve_modes(t, y, sl, P, IX, hd, bounds, uforce, mode, S, WS, YB, K, PH, AC, SRC, FQ,
                  r, bS):
    """Settle the modes at an event or segment start (exact Coulomb complementarity).

    Elements that stick or whose relative velocity has reached zero form the set Z.
    Their relative velocities are projected to exactly zero (minimum-kinetic-energy
    correction of the free velocities), then every assignment stick/+/- of Z is tried
    until one is consistent: a sticking element's force strictly inside its bound, a
    slipping one accelerating in its own direction.  Returns ``(nS, status)``; slot
    ``sl`` and ``YB[0]`` are used as scratch.
    """
    nf = hd[H_NF]
    npr = hd[H_NP]
    nfr = hd[H_NFR]
    oGf = hd[H_OMAT + I_GF]
    oGp = hd[H_OMAT + I_GP]
    oDel = hd[H_OMAT + I_DEL]
    oMinvG = hd[H_OMAT + I_MINVG]
    xkin = hd[H_XKIN]
    _sources_into(t, P, IX, hd, SRC, FQ, sl)
    for j in range(2 * nf):
        YB[0, j] = y[j]
    Z = np.empty(nfr, dtype=np.int64)
    nZ = 0
    for e in range(nfr):
        w = _relv(P, hd, e, YB, 0, SRC, sl)
        if IX[xkin + e] != 0:
            if mode[e] == 0 or mode[e] * w <= 0.0:
                if w > 0.0:
                    mode[e] = 1
                elif w < 0.0:
                    mode[e] = -1
                else:
                    wd = 0.0
                    for p in range(npr):
                        wd += P[oGp + p * nfr + e] * SRC[sl, 3 * p + 2]
                    mode[e] = 1 if wd > 0.0 else (-1 if wd < 0.0 else 0)
            continue
        if bounds[e] <= 0.0:
            mode[e] = 1 if w > 0.0 else (-1 if w < 0.0 else 0)
            # a zero bound carries no force whatever its mode: use slip, not stick
            if mode[e] == 0:
                mode[e] = 1
            continue
        if mode[e] == 0 or mode[e] * w <= 0.0:
            Z[nZ] = e
            nZ += 1
    if nZ == 0:
        return 0, STATUS_OK
    # project w_Z -> 0
    AZ = np.empty((nZ, nZ))
    for a in range(nZ):
        for b in range(nZ):
            AZ[a, b] = P[oDel + Z[a] * nfr + Z[b]]
    AZi = np.empty((nZ, nZ))
    if small_inverse(AZ, nZ, AZi):
        wz = np.empty(nZ)
        for a in range(nZ):
            wz[a] = _relv(P, hd, Z[a], YB, 0, SRC, sl)
        for a in range(nZ):
            lam = 0.0
            for b in range(nZ):
                lam += AZi[a, b] * wz[b]
            for i in range(nf):
                y[nf + i] -= P[oMinvG + i * nfr + Z[a]] * lam
    # enumerate assignments: digit 0 stick, 1 slip +, 2 slip -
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
                mode[e] = 0
                S[nS] = e
                nS += 1
            elif dgt == 1:
                mode[e] = 1
            else:
                mode[e] = -1
        for a in range(nS):
            for b in range(nS):
                AS[a, b] = P[oDel + S[a] * nfr + S[b]]
        if not small_inverse(AS, nS, WS):
            continue
        rhs_at(t, y, sl, P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, K, PH, AC, SRC, FQ,
               r, bS)
        viol = 0.0
        for a in range(nZ):
            e = Z[a]
            if mode[e] == 0:
                ex = abs(PH[sl, e]) - bounds[e]
                if ex >= 0.0:
                    viol += ex / bounds[e] + 1e-300
            else:
                wd = 0.0
                for i in range(nf):
                    wd += P[oGf + i * nfr + e] * AC[sl, i]
                for p in range(npr):
                    wd += P[oGp + p * nfr + e] * SRC[sl, 3 * p + 2]
                if mode[e] * wd < 0.0:
                    dee = P[oDel + e * nfr + e]
                    viol += -mode[e] * wd / (dee * bounds[e]) if dee > 0 else 1.0
        if viol == 0.0:
            return nS, STATUS_OK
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
            mode[e] = 0
            S[nS] = e
            nS += 1
        else:
            mode[e] = 1 if dgt == 1 else -1
    for a in range(nS):
        for b in range(nS):
            AS[a, b] = P[oDel + S[a] * nfr + S[b]]
    small_inverse(AS, nS, WS)
    return nS, STATUS_LCP


@njit(inline="always")
def _record(k, y, sl, hd, mode, PH, AC, out_x, out_v, out_a, out_phi, out_mode, out_energy):
    """Row ``k`` of the outputs from the state ``y`` and the right-hand side in slot ``sl``."""
    nf = hd[H_NF]
    for i in range(nf):
        out_x[k, i] = y[i]
        out_v[k, i] = y[nf + i]
        out_a[k, i] = AC[sl, i]
    for e in range(hd[H_NFR]):
        out_phi[k, e] = PH[sl, e]
        out_mode[k, e] = mode[e]
    for j in range(N_ENERGY):
        out_energy[k, j] = y[2 * nf + j]


# ---------------------------------------------------------------------------
# integration
@njit
def run_segment(P, IX, bounds, uforce, A, B, C, t_start, h, i0, i1, n_sub, y, mode, out_x,
                out_v, out_a, out_phi, out_mode, out_energy, counters, record_last, px, pv, pa,
                pphi, pmode, pen):
    """Integrate internal steps ``i0 .. i1-1`` (times ``t_start + i*h``) with constant
    bounds and controlled forces, recording every ``n_sub``-th step start.

    ``P, IX`` are the packed system (:func:`pack`); ``A, B, C`` the Runge-Kutta tableau.
    ``counters`` = [n_events, n_rhs_steps, status, n_root_iterations].  The state at
    the segment end is written to the one-row probe arrays ``px .. pen`` (what a
    controller measures).
    """
    hd = _head(IX)
    nf = hd[H_NF]
    npr = hd[H_NP]
    nfr = hd[H_NFR]
    nfs = hd[H_NFS]
    ny = y.shape[0]
    ns = B.shape[0]
    se = ns  # slot of the right-hand side at the end of the step just taken
    sc = ns + 1  # slot of the right-hand side at the current state (tc, y)
    K = np.zeros((ns + 2, ny))
    PH = np.zeros((ns + 2, nfr))
    AC = np.zeros((ns + 2, nf))
    SRC = np.zeros((ns + 2, 3 * npr))
    FQ = np.zeros((ns + 2, nfs))
    TS = np.zeros(ns + 1)
    YB = np.zeros((4, ny))  # 0: stage state, 1: step end, 2: trial end, 3: bracket end
    r = np.zeros(nf)
    bS = np.zeros(nfr)
    S = np.zeros(nfr, dtype=np.int64)
    WS = np.zeros((nfr, nfr))
    # nonzero pattern of the tableau rows (zero coefficients are skipped)
    anz = np.zeros((ns, ns), dtype=np.int64)
    acnt = np.zeros(ns, dtype=np.int64)
    for st in range(ns):
        for m in range(st):
            if A[st, m] != 0.0:
                anz[st, acnt[st]] = m
                acnt[st] += 1
    # stage 0 is the right-hand side at the step start when C[0] == 0
    s_first = 1 if C[0] == 0.0 else 0
    # settle the modes at the segment start (bounds may have changed)
    t0 = t_start + i0 * h
    nS, st = resolve_modes(t0, y, sc, P, IX, hd, bounds, uforce, mode, S, WS, YB, K, PH, AC,
                           SRC, FQ, r, bS)
    if st != STATUS_OK:
        counters[2] = st
    have = False  # slot sc holds the right-hand side at (t_have, y)
    t_have = 0.0
    for i in range(i0, i1):
        t = t_start + i * h
        t_end = t_start + (i + 1) * h
        if i % n_sub == 0:
            if not (have and t_have == t):
                rhs_at(t, y, sc, P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, K, PH, AC,
                       SRC, FQ, r, bS)
                have = True
                t_have = t
            _record(i // n_sub, y, sc, hd, mode, PH, AC, out_x, out_v, out_a, out_phi,
                    out_mode, out_energy)
        tc = t
        nev = 0
        while True:
            hh = t_end - tc
            if not (have and t_have == tc):
                rhs_at(tc, y, sc, P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, K, PH, AC,
                       SRC, FQ, r, bS)
                have = True
                t_have = tc
            if s_first == 1:
                for j in range(ny):
                    K[0, j] = K[sc, j]
            # The full step (it == -1), then while it has an event the Illinois
            # iterations on true partial steps (it >= 0), all from (tc, y).
            it = -1
            lo = 0.0
            hi = hh
            glo = 0.0
            ghi = 0.0
            side = 0
            accepted = False
            while True:
                if it < 0:
                    tau = hh
                    te = t_end
                    orow = 1
                else:
                    if it >= MAX_ROOT_ITER or hi - lo <= 4e-16 * (abs(tc) + hh) + 1e-300:
                        break
                    denom = glo - ghi
                    tau = lo + glo * (hi - lo) / denom if denom > 0.0 else 0.5 * (lo + hi)
                    # keep the trial point well inside the bracket, else bisect
                    width = hi - lo
                    if not (tau > lo + 0.01 * width and tau < hi - 0.01 * width) or it % 4 == 3:
                        tau = 0.5 * (lo + hi)
                    te = tc + tau
                    orow = 2
                # --- one Runge-Kutta step of size tau from (tc, y) into YB[orow], and
                # the right-hand side at (te, YB[orow]) into slot se
                for sg in range(s_first, ns):
                    TS[sg] = tc + C[sg] * tau
                TS[ns] = te
                for sg in range(s_first, ns + 1):
                    if sg > s_first and TS[sg] == TS[sg - 1]:
                        for j in range(3 * npr):
                            SRC[sg, j] = SRC[sg - 1, j]
                        for j in range(nfs):
                            FQ[sg, j] = FQ[sg - 1, j]
                    else:
                        _sources_into(TS[sg], P, IX, hd, SRC, FQ, sg)
                for sg in range(s_first, ns + 1):
                    if sg < ns:
                        # stage state (the energy states are not read by the rhs)
                        for j in range(2 * nf):
                            s = y[j]
                            for k in range(acnt[sg]):
                                m = anz[sg, k]
                                s += tau * A[sg, m] * K[m, j]
                            YB[0, j] = s
                        yr = 0
                    else:
                        for j in range(ny):
                            s = 0.0
                            for m in range(ns):
                                s += B[m] * K[m, j]
                            YB[orow, j] = y[j] + tau * s
                        yr = orow
                    _rhs_core(P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, yr, sg, K, PH,
                              AC, SRC, FQ, r, bS)
                g = _event_g(P, IX, hd, bounds, mode, YB, orow, se, PH, SRC)
                counters[1] += 1
                if it < 0:
                    if not (g < 0.0):
                        if not np.isfinite(g) and g != np.inf:
                            counters[2] = STATUS_NONFINITE
                        for j in range(ny):
                            y[j] = YB[1, j]
                        # the end of this step is the state of the next
                        for j in range(ny):
                            K[sc, j] = K[se, j]
                        for e in range(nfr):
                            PH[sc, e] = PH[se, e]
                        for j in range(nf):
                            AC[sc, j] = AC[se, j]
                        for j in range(3 * npr):
                            SRC[sc, j] = SRC[se, j]
                        for j in range(nfs):
                            FQ[sc, j] = FQ[se, j]
                        have = True
                        t_have = t_end
                        accepted = True
                        break
                    # locate the first zero of the event function in (0, hh]
                    for j in range(2 * nf):
                        YB[0, j] = y[j]
                    glo = _event_g(P, IX, hd, bounds, mode, YB, 0, sc, PH, SRC)
                    if glo < 0.0:
                        glo = 0.0
                    lo = 0.0
                    hi = hh
                    ghi = g
                    for j in range(ny):
                        YB[3, j] = YB[1, j]
                    side = 0
                else:
                    counters[3] += 1
                    if g < 0.0:
                        hi = tau
                        ghi = g
                        for j in range(ny):
                            YB[3, j] = YB[2, j]
                        if side == -1:
                            glo *= 0.5
                        side = -1
                    else:
                        lo = tau
                        glo = g
                        if side == 1:
                            ghi *= 0.5
                        side = 1
                it += 1
            if accepted:
                break
            for j in range(ny):
                y[j] = YB[3, j]
            tc = tc + hi
            if hi >= hh:
                tc = t_end
            nS, st = resolve_modes(tc, y, sc, P, IX, hd, bounds, uforce, mode, S, WS, YB, K,
                                   PH, AC, SRC, FQ, r, bS)
            have = False
            if st != STATUS_OK:
                counters[2] = st
            counters[0] += 1
            nev += 1
            if nev > MAX_EVENTS_PER_STEP:
                counters[2] = STATUS_ZENO
                break
            if tc >= t_end:
                break
        if counters[2] == STATUS_ZENO:
            break
        for j in range(ny):
            if not np.isfinite(y[j]):
                counters[2] = STATUS_NONFINITE
        if counters[2] == STATUS_NONFINITE:
            break
    t_fin = t_start + i1 * h
    if not (have and t_have == t_fin):
        rhs_at(t_fin, y, sc, P, IX, hd, bounds, uforce, mode, S, nS, WS, YB, K, PH, AC, SRC,
               FQ, r, bS)
    _record(0, y, sc, hd, mode, PH, AC, px, pv, pa, pphi, pmode, pen)
    if counters[2] == STATUS_ZENO or counters[2] == STATUS_NONFINITE:
        return
    if record_last and i1 % n_sub == 0:
        _record(i1 // n_sub, y, sc, hd, mode, PH, AC, out_x, out_v, out_a, out_phi, out_mode,
                out_energy)


@njit(parallel=True)
def run_batch(P2, IX2, bounds2, uforce2, A, B, C, t_start, h, n_steps, n_sub, y2, mode2,
              out_x3, out_v3, out_a3, out_phi3, out_mode3, out_energy3, counters2, px3, pv3,
              pa3, pphi3, pmode3, pen3):
    """Many independent runs of one network structure, one per thread slot
    (row ``r`` of every argument is run ``r``; ``P2`` rows zero-padded at the end)."""
    nb = y2.shape[0]
    for r in prange(nb):
        run_segment(P2[r], IX2[r], bounds2[r], uforce2[r], A, B, C, t_start, h, 0, n_steps,
                    n_sub, y2[r], mode2[r], out_x3[r], out_v3[r], out_a3[r], out_phi3[r],
                    out_mode3[r], out_energy3[r], counters2[r], True, px3[r], pv3[r], pa3[r],
                    pphi3[r], pmode3[r], pen3[r])
