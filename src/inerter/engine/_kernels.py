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

# indices into the matrix tuple
I_MINV, I_CFF, I_KFF, I_MFP, I_CFP, I_KFP, I_GF, I_GP, I_UF, I_UP = range(10)
I_MPF, I_MPP, I_CPF, I_CPP, I_KPF, I_KPP, I_MINVG, I_DEL, I_FSF = range(10, 19)
N_MATS = 19


@njit
def source_eval(kind, par, table, t):
    """Displacement, velocity and acceleration of one source at time ``t``."""
    if kind == SRC_CONSTANT:
        return par[0], 0.0, 0.0
    if kind == SRC_SINE:
        amp = par[0]
        om = par[1]
        arg = om * t + par[2]
        s = math.sin(arg)
        c = math.cos(arg)
        return par[3] + amp * s, amp * om * c, -amp * om * om * s
    if kind == SRC_RAMP:
        # x = x0 + v0 (t - t0) + a0 (t - t0)^2 / 2 for t >= t0 (x0 before)
        dt = t - par[3]
        if dt <= 0.0:
            return par[0], 0.0, 0.0
        return par[0] + par[1] * dt + 0.5 * par[2] * dt * dt, par[1] + par[2] * dt, par[2]
    if kind == SRC_MULTISINE:
        off = int(par[0])
        n = int(par[1])
        x = par[3]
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
    off = int(par[0])
    n = int(par[1])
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
def eval_sources(t, src_kind, src_par, table, xp, vp, ap):
    for p in range(src_kind.shape[0]):
        x, v, a = source_eval(src_kind[p], src_par[p], table, t)
        xp[p] = x
        vp[p] = v
        ap[p] = a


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


@njit
def rhs(t, y, dy, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce,
        kin, mode, S, nS, WS, phi, acc, xp, vp, ap, r, bS):
    """Right-hand side of the current mode; fills ``phi`` (all friction forces) and
    ``acc`` (free accelerations) as by-products."""
    Minv = mats[I_MINV]
    Cff = mats[I_CFF]
    Kff = mats[I_KFF]
    Mfp = mats[I_MFP]
    Cfp = mats[I_CFP]
    Kfp = mats[I_KFP]
    Gf = mats[I_GF]
    Gp = mats[I_GP]
    Uf = mats[I_UF]
    Up = mats[I_UP]
    MinvG = mats[I_MINVG]
    FsF = mats[I_FSF]
    nf = Minv.shape[0]
    npr = src_kind.shape[0]
    nfr = bounds.shape[0]
    nu = uforce.shape[0]
    eval_sources(t, src_kind, src_par, table, xp, vp, ap)
    for i in range(nf):
        s = 0.0
        for j in range(nf):
            s -= Cff[i, j] * y[nf + j] + Kff[i, j] * y[j]
        for p in range(npr):
            s -= Mfp[i, p] * ap[p] + Cfp[i, p] * vp[p] + Kfp[i, p] * xp[p]
        for j in range(nu):
            s -= Uf[i, j] * uforce[j]
        r[i] = s
    # applied forces
    pin_force = 0.0
    for q in range(fsrc_kind.shape[0]):
        fq, _, _ = source_eval(fsrc_kind[q], fsrc_par[q], table, t)
        for i in range(nf):
            if FsF[i, q] != 0.0:
                r[i] += FsF[i, q] * fq
                pin_force += FsF[i, q] * fq * y[nf + i]
    # slipping (and kinematic) friction forces
    for e in range(nfr):
        if mode[e] != 0:
            phi[e] = mode[e] * bounds[e]
        else:
            phi[e] = 0.0
        if mode[e] != 0 and kin[e] == 0:
            f = phi[e]
            for i in range(nf):
                r[i] -= Gf[i, e] * f
    # sticking forces from the constraints w_S' = 0
    if nS > 0:
        for k in range(nS):
            e = S[k]
            s = 0.0
            for i in range(nf):
                s += MinvG[i, e] * r[i]
            for p in range(npr):
                s += Gp[p, e] * ap[p]
            bS[k] = s
        for k in range(nS):
            s = 0.0
            for m in range(nS):
                s += WS[k, m] * bS[m]
            phi[S[k]] = s
        for k in range(nS):
            e = S[k]
            f = phi[e]
            for i in range(nf):
                r[i] -= Gf[i, e] * f
    for i in range(nf):
        s = 0.0
        for j in range(nf):
            s += Minv[i, j] * r[j]
        acc[i] = s
        dy[i] = y[nf + i]
        dy[nf + i] = s
    # --- power terms -----------------------------------------------------------
    Cpp = mats[I_CPP]
    pd = 0.0
    for i in range(nf):
        vi = y[nf + i]
        for j in range(nf):
            pd += vi * Cff[i, j] * y[nf + j]
        for p in range(npr):
            pd += 2.0 * vi * Cfp[i, p] * vp[p]
    for p in range(npr):
        for q in range(npr):
            pd += vp[p] * Cpp[p, q] * vp[q]
    pf = 0.0
    for e in range(nfr):
        w = 0.0
        for i in range(nf):
            w += Gf[i, e] * y[nf + i]
        for p in range(npr):
            w += Gp[p, e] * vp[p]
        pf += phi[e] * w
    pu = 0.0
    for j in range(nu):
        w = 0.0
        for i in range(nf):
            w += Uf[i, j] * y[nf + i]
        for p in range(npr):
            w += Up[p, j] * vp[p]
        pu += uforce[j] * w
    Mpf = mats[I_MPF]
    Mpp = mats[I_MPP]
    Cpf = mats[I_CPF]
    Kpf = mats[I_KPF]
    Kpp = mats[I_KPP]
    pin = pin_force
    for p in range(npr):
        fp = 0.0
        for i in range(nf):
            fp += Mpf[p, i] * acc[i] + Cpf[p, i] * y[nf + i] + Kpf[p, i] * y[i]
        for q in range(npr):
            fp += Mpp[p, q] * ap[q] + Cpp[p, q] * vp[q] + Kpp[p, q] * xp[q]
        for e in range(nfr):
            fp += Gp[p, e] * phi[e]
        for j in range(nu):
            fp += Up[p, j] * uforce[j]
        pin += fp * vp[p]
    b = 2 * nf
    dy[b] = pd
    dy[b + 1] = pf
    dy[b + 2] = pu
    dy[b + 3] = pin


@njit
def rel_velocity(e, y, nf, Gf, Gp, vp):
    w = 0.0
    for i in range(nf):
        w += Gf[i, e] * y[nf + i]
    for p in range(vp.shape[0]):
        w += Gp[p, e] * vp[p]
    return w


@njit
def event_fun(t, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce,
              kin, mode, S, nS, WS, phi, acc, xp, vp, ap, dy, rw, bw):
    """Smallest event function over the friction elements; an event is where it
    first becomes negative.  Slipping: ``s * w``; sticking: ``F - |phi|``;
    a kinematic element at rest: ``-|w|``."""
    rhs(t, y, dy, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce,
        kin, mode, S, nS, WS, phi, acc, xp, vp, ap, rw, bw)
    Gf = mats[I_GF]
    Gp = mats[I_GP]
    nf = mats[I_MINV].shape[0]
    g = np.inf
    for e in range(bounds.shape[0]):
        if bounds[e] <= 0.0:
            continue
        if mode[e] != 0:
            ge = mode[e] * rel_velocity(e, y, nf, Gf, Gp, vp)
        elif kin[e] != 0:
            ge = -abs(rel_velocity(e, y, nf, Gf, Gp, vp))
        else:
            ge = bounds[e] - abs(phi[e])
        if ge < g:
            g = ge
    return g


@njit
def rk_step(t, y, h, out, K, A, B, C, mats, src_kind, src_par, fsrc_kind, fsrc_par, table,
            bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, ytmp, rw, bw):
    """One explicit Runge-Kutta step of size ``h`` (tableau ``A, B, C``)."""
    ns = B.shape[0]
    ny = y.shape[0]
    for st in range(ns):
        for j in range(ny):
            s = y[j]
            for m in range(st):
                if A[st, m] != 0.0:
                    s += h * A[st, m] * K[m, j]
            ytmp[j] = s
        rhs(t + C[st] * h, ytmp, K[st], mats, src_kind, src_par, fsrc_kind, fsrc_par, table,
            bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, rw, bw)
    for j in range(ny):
        s = 0.0
        for st in range(ns):
            s += B[st] * K[st, j]
        out[j] = y[j] + h * s


@njit
def resolve_modes(t, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce,
                  kin, mode, S, WS, phi, acc, xp, vp, ap, dy, rw, bw):
    """Settle the modes at an event or segment start (exact Coulomb complementarity).

    Elements that stick or whose relative velocity has reached zero form the set Z.
    Their relative velocities are projected to exactly zero (minimum-kinetic-energy
    correction of the free velocities), then every assignment stick/+/- of Z is tried
    until one is consistent: a sticking element's force strictly inside its bound, a
    slipping one accelerating in its own direction.  Returns ``(nS, status)``.
    """
    Gf = mats[I_GF]
    Gp = mats[I_GP]
    Dl = mats[I_DEL]
    MinvG = mats[I_MINVG]
    nf = mats[I_MINV].shape[0]
    nfr = bounds.shape[0]
    eval_sources(t, src_kind, src_par, table, xp, vp, ap)
    Z = np.empty(nfr, dtype=np.int64)
    nZ = 0
    for e in range(nfr):
        w = rel_velocity(e, y, nf, Gf, Gp, vp)
        if kin[e] != 0:
            if mode[e] == 0 or mode[e] * w <= 0.0:
                if w > 0.0:
                    mode[e] = 1
                elif w < 0.0:
                    mode[e] = -1
                else:
                    wd = 0.0
                    for p in range(ap.shape[0]):
                        wd += Gp[p, e] * ap[p]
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
            AZ[a, b] = Dl[Z[a], Z[b]]
    AZi = np.empty((nZ, nZ))
    if small_inverse(AZ, nZ, AZi):
        wz = np.empty(nZ)
        for a in range(nZ):
            wz[a] = rel_velocity(Z[a], y, nf, Gf, Gp, vp)
        for a in range(nZ):
            lam = 0.0
            for b in range(nZ):
                lam += AZi[a, b] * wz[b]
            for i in range(nf):
                y[nf + i] -= MinvG[i, Z[a]] * lam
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
                AS[a, b] = Dl[S[a], S[b]]
        if not small_inverse(AS, nS, WS):
            continue
        rhs(t, y, dy, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce,
            kin, mode, S, nS, WS, phi, acc, xp, vp, ap, rw, bw)
        viol = 0.0
        for a in range(nZ):
            e = Z[a]
            if mode[e] == 0:
                ex = abs(phi[e]) - bounds[e]
                if ex >= 0.0:
                    viol += ex / bounds[e] + 1e-300
            else:
                wd = 0.0
                for i in range(nf):
                    wd += Gf[i, e] * acc[i]
                for p in range(ap.shape[0]):
                    wd += Gp[p, e] * ap[p]
                if mode[e] * wd < 0.0:
                    viol += -mode[e] * wd / (Dl[e, e] * bounds[e]) if Dl[e, e] > 0 else 1.0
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
            AS[a, b] = Dl[S[a], S[b]]
    small_inverse(AS, nS, WS)
    return nS, STATUS_LCP


@njit
def record(k, t, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce, kin,
           mode, S, nS, WS, phi, acc, xp, vp, ap, dy, out_x, out_v, out_a, out_phi,
           out_mode, out_energy, rw, bw):
    rhs(t, y, dy, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce,
        kin, mode, S, nS, WS, phi, acc, xp, vp, ap, rw, bw)
    nf = acc.shape[0]
    for i in range(nf):
        out_x[k, i] = y[i]
        out_v[k, i] = y[nf + i]
        out_a[k, i] = acc[i]
    for e in range(bounds.shape[0]):
        out_phi[k, e] = phi[e]
        out_mode[k, e] = mode[e]
    for j in range(N_ENERGY):
        out_energy[k, j] = y[2 * nf + j]


@njit
def run_segment(mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds, uforce, kin,
                A, B, C, t_start, h, i0, i1, n_sub, y, mode, out_x, out_v, out_a, out_phi,
                out_mode, out_energy, counters, record_last, px, pv, pa, pphi, pmode, pen):
    """Integrate internal steps ``i0 .. i1-1`` (times ``t_start + i*h``) with constant
    bounds and controlled forces, recording every ``n_sub``-th step start.

    ``counters`` = [n_events, n_rhs_steps, status, n_root_iterations].  The state at
    the segment end is written to the one-row probe arrays ``px .. pen`` (what a
    controller measures).
    """
    nf = mats[I_MINV].shape[0]
    nfr = bounds.shape[0]
    npr = src_kind.shape[0]
    ny = y.shape[0]
    phi = np.zeros(nfr)
    acc = np.zeros(nf)
    xp = np.zeros(npr)
    vp = np.zeros(npr)
    ap = np.zeros(npr)
    dy = np.zeros(ny)
    rw = np.zeros(nf)
    bw = np.zeros(nfr)
    S = np.zeros(nfr, dtype=np.int64)
    WS = np.zeros((nfr, nfr))
    K = np.zeros((B.shape[0], ny))
    ytmp = np.zeros(ny)
    ynew = np.zeros(ny)
    ylo = np.zeros(ny)
    yhi = np.zeros(ny)
    Dl = mats[I_DEL]
    # settle the modes at the segment start (bounds may have changed)
    t0 = t_start + i0 * h
    nS, st = resolve_modes(t0, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds,
                           uforce, kin, mode, S, WS, phi, acc, xp, vp, ap, dy, rw, bw)
    if st != STATUS_OK:
        counters[2] = st
    for i in range(i0, i1):
        t = t_start + i * h
        t_end = t_start + (i + 1) * h
        if i % n_sub == 0:
            record(i // n_sub, t, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table,
                   bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, dy, out_x,
                   out_v, out_a, out_phi, out_mode, out_energy, rw, bw)
        tc = t
        nev = 0
        while True:
            hh = t_end - tc
            rk_step(tc, y, hh, ynew, K, A, B, C, mats, src_kind, src_par, fsrc_kind, fsrc_par,
                    table, bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, ytmp, rw, bw)
            counters[1] += 1
            gnew = event_fun(t_end, ynew, mats, src_kind, src_par, fsrc_kind, fsrc_par, table,
                             bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, dy, rw, bw)
            if not (gnew < 0.0):
                if not np.isfinite(gnew) and gnew != np.inf:
                    counters[2] = STATUS_NONFINITE
                for j in range(ny):
                    y[j] = ynew[j]
                break
            # locate the first zero of the event function in (0, hh]
            glo = event_fun(tc, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds,
                            uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, dy, rw, bw)
            if glo < 0.0:
                glo = 0.0
            lo = 0.0
            hi = hh
            ghi = gnew
            for j in range(ny):
                yhi[j] = ynew[j]
            side = 0
            for it in range(MAX_ROOT_ITER):
                if hi - lo <= 4e-16 * (abs(tc) + hh) + 1e-300:
                    break
                denom = glo - ghi
                tau = lo + glo * (hi - lo) / denom if denom > 0.0 else 0.5 * (lo + hi)
                # keep the trial point well inside the bracket, else bisect
                width = hi - lo
                if not (tau > lo + 0.01 * width and tau < hi - 0.01 * width) or it % 4 == 3:
                    tau = 0.5 * (lo + hi)
                rk_step(tc, y, tau, ytmp, K, A, B, C, mats, src_kind, src_par, fsrc_kind,
                        fsrc_par, table, bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp,
                        vp, ap, ylo, rw, bw)
                counters[1] += 1
                counters[3] += 1
                gt = event_fun(tc + tau, ytmp, mats, src_kind, src_par, fsrc_kind, fsrc_par,
                               table, bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp,
                               ap, dy, rw, bw)
                if gt < 0.0:
                    hi = tau
                    ghi = gt
                    for j in range(ny):
                        yhi[j] = ytmp[j]
                    if side == -1:
                        glo *= 0.5
                    side = -1
                else:
                    lo = tau
                    glo = gt
                    if side == 1:
                        ghi *= 0.5
                    side = 1
            for j in range(ny):
                y[j] = yhi[j]
            tc = tc + hi
            if hi >= hh:
                tc = t_end
            nS, st = resolve_modes(tc, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table,
                                   bounds, uforce, kin, mode, S, WS, phi, acc, xp, vp, ap, dy, rw, bw)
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
    record(0, t_start + i1 * h, y, mats, src_kind, src_par, fsrc_kind, fsrc_par, table, bounds,
           uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, dy, px, pv, pa, pphi, pmode, pen,
           rw, bw)
    if counters[2] == STATUS_ZENO or counters[2] == STATUS_NONFINITE:
        return
    if record_last and i1 % n_sub == 0:
        record(i1 // n_sub, t_start + i1 * h, y, mats, src_kind, src_par, fsrc_kind, fsrc_par,
               table, bounds, uforce, kin, mode, S, nS, WS, phi, acc, xp, vp, ap, dy, out_x,
               out_v, out_a, out_phi, out_mode, out_energy, rw, bw)


@njit(parallel=True)
def run_batch(mats3, src_kind, src_par3, fsrc_kind, fsrc_par3, table2, bounds2, uforce2, kin,
              A, B, C, t_start, h, n_steps, n_sub, y2, mode2, out_x3, out_v3, out_a3,
              out_phi3, out_mode3, out_energy3, counters2, px3, pv3, pa3, pphi3, pmode3, pen3):
    """Many independent runs of one network structure, one per thread slot."""
    nb = y2.shape[0]
    for r in prange(nb):
        mats = (mats3[0][r], mats3[1][r], mats3[2][r], mats3[3][r], mats3[4][r], mats3[5][r],
                mats3[6][r], mats3[7][r], mats3[8][r], mats3[9][r], mats3[10][r], mats3[11][r],
                mats3[12][r], mats3[13][r], mats3[14][r], mats3[15][r], mats3[16][r],
                mats3[17][r], mats3[18][r])
        run_segment(mats, src_kind, src_par3[r], fsrc_kind, fsrc_par3[r], table2[r], bounds2[r],
                    uforce2[r], kin, A, B, C, t_start, h, 0, n_steps, n_sub, y2[r], mode2[r],
                    out_x3[r], out_v3[r], out_a3[r], out_phi3[r], out_mode3[r], out_energy3[r],
                    counters2[r], True, px3[r], pv3[r], pa3[r], pphi3[r], pmode3[r], pen3[r])
