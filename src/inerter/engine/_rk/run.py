"""The Runge-Kutta method's run driver: segments of steps, events, batches.

:func:`run_segment` takes whole steps with the worker :func:`~inerter.engine._rk.step._advance`
until a step has an event, settles the modes at the end of the located bracket by the
Coulomb rule (:mod:`inerter.engine._coulomb`, evaluating each candidate with a
right-hand side) and goes on with the rest of that step.  Every run, passive or
controlled, single or in a batch, runs :func:`segment` inside the loop of
:mod:`inerter.engine._laws`.
"""
from __future__ import annotations

import numpy as np

from .._coulomb import (CANDIDATE, assign, kinematic_mode, n_assignments, project, settle,
                        slip_violation, stick_violation)
from .._jit import borrow, njit
from .._hysteresis import K_BACKLASH, N_HPAR, N_HSTATE, gap_mode
from .._layout import (H_NF, H_NFR, H_NFS, H_NH, H_NP, H_NU, H_OHPAR, H_XHK, H_XKIN, I_DEL, I_GF, I_GP, I_MINVG,
                       MAX_EVENTS_PER_STEP, N_ENERGY, N_MATS, STATUS_LCP, STATUS_NONFINITE,
                       STATUS_OK, STATUS_ZENO, Trace, unpack)
from .._linalg import small_inverse
from .step import (FLAG_EVENT, I_WS, IW_HAVE, IW_IHI, IW_ILO, IW_JOB, IW_NS, IW_NSTICK,
                   IW_NSUB, IW_SC, IW_SE, IW_SFIRST, JOB_REFILL, JOB_RUN, JOB_STEP, N_IWHEAD,
                   W_H, W_HH, W_HI, W_TC, W_TCIN, W_TEND, W_TENDIN, W_THAVE, W_TSTART, _advance,
                   offsets)

__all__ = ["run_segment", "segment", "workspace"]


@njit(inline="always")
def _refill(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters):
    """The right-hand side at ``(t, y)`` into slot IW_SC (see ``_advance``; inlined: a
    library of its own would make numba optimise and compile ``_advance`` again)."""
    z2 = np.zeros((1, 1))
    z2i = np.zeros((1, 1), dtype=np.int64)
    IW[IW_JOB] = JOB_REFILL
    W[W_TCIN] = t
    _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, Trace(z2, z2, z2, z2, z2i, z2, z2),
             counters)


@njit(linked=True)
def _record(k, IX, IW, QS, YB, out):
    """Row ``k`` of the trace ``out`` from the state and the right-hand side in slot
    IW_SC."""
    nf = IX[H_NF]
    nh = IX[H_NH]
    sc = IW[IW_SC]
    iMODE = N_IWHEAD
    for j in range(nf):
        out.x[k, j] = YB[0, j]
        out.v[k, j] = YB[0, nf + j]
        out.a[k, j] = QS[sc, 0, j]
    for e in range(IX[H_NFR]):
        out.phi[k, e] = QS[sc, 1, e]
        out.mode[k, e] = IW[iMODE + e]
    for j in range(N_ENERGY):
        out.energy[k, j] = YB[0, 2 * nf + N_HSTATE * nh + j]
    for q in range(nh):
        out.hforce[k, q] = QS[sc, 4, q]


# ---------------------------------------------------------------------------
# events
@njit(inline="always")
def resolve_modes(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters):
    """Settle the modes at an event or segment start: the backlash elements' contact
    modes by their displacements, the friction groups' by the Coulomb rule
    (:mod:`inerter.engine._coulomb`), each candidate assignment evaluated by a
    right-hand side at ``t``.

    Inlined into its one call site in ``run_segment`` (a library of its own would make
    numba optimise and compile ``_advance`` again).  Works on the state, modes and
    sticking set held in the work arrays (slot IW_SC as scratch, left invalid).
    Returns the status.
    """
    nf = IX[H_NF]
    npr = IX[H_NP]
    nfr = IX[H_NFR]
    iMODE, iS, _, _, oBND, _, _ = offsets(IX, IW[IW_NS])
    xkin = IX[H_XKIN]
    modes = IW[iMODE:iMODE + nfr]
    S = IW[iS:iS + nfr]
    # the sources at t (a right-hand side of the old modes)
    _refill(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
    sc = IW[IW_SC]
    # a backlash's contact mode follows its relative displacement (its force is
    # continuous across the switch: no complementarity to solve)
    xhk = IX[H_XHK]
    for q in range(IX[H_NH]):
        if IX[xhk + 3 * q] == K_BACKLASH:
            YB[0, 2 * nf + N_HSTATE * q] = gap_mode(P, IX[H_OHPAR] + N_HPAR * q, QS[sc, 6, q])
            IW[IW_HAVE] = 0
    Z = np.empty(nfr, dtype=np.int64)
    wz = np.empty(nfr)
    nZ = nfr - nfr  # (0 as a variable: see _exact.slots.mode_rows)
    for e in range(nfr):
        w = 0.0
        for i in range(nf):
            w += MT[I_GF, i, e] * YB[0, nf + i]
        for p in range(npr):
            w += MT[I_GP, p, e] * SR[sc, 1, p]
        if IX[xkin + e] != 0:
            wd = 0.0
            for p in range(npr):
                wd += MT[I_GP, p, e] * SR[sc, 2, p]
            modes[e] = kinematic_mode(w, modes[e], wd)
            continue
        m = settle(w, modes[e], W[oBND + e])
        if m == CANDIDATE:
            Z[nZ] = e
            wz[nZ] = w
            nZ += 1
        else:
            modes[e] = m
    IW[IW_HAVE] = 0
    if nZ == 0:
        IW[IW_NSTICK] = 0
        return STATUS_OK
    project(MT[I_DEL], MT[I_MINVG], Z, nZ, wz, YB[0], nf, nf)
    WS = MT[I_WS]
    best_code = -1
    best_viol = np.inf
    AS = np.empty((nZ, nZ))
    for code in range(n_assignments(nZ)):
        nS = assign(code, Z, nZ, modes, S)
        for a in range(nS):
            for b in range(nS):
                AS[a, b] = MT[I_DEL, S[a], S[b]]
        if not small_inverse(AS, nS, WS):
            continue
        IW[IW_NSTICK] = nS
        _refill(t, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
        viol = 0.0
        for a in range(nZ):
            e = Z[a]
            me = modes[e]
            if me == 0:
                viol += stick_violation(QS[sc, 1, e], W[oBND + e])
            else:
                wd = 0.0
                for i in range(nf):
                    wd += MT[I_GF, i, e] * QS[sc, 0, i]
                for p in range(npr):
                    wd += MT[I_GP, p, e] * SR[sc, 2, p]
                viol += slip_violation(me, wd, MT[I_DEL, e, e], W[oBND + e])
        if viol == 0.0:
            IW[IW_HAVE] = 0
            return STATUS_OK
        if viol < best_viol:
            best_viol = viol
            best_code = code
    # no exactly consistent assignment: take the least violating one
    nS = assign(best_code if best_code >= 0 else 0, Z, nZ, modes, S)
    for a in range(nS):
        for b in range(nS):
            AS[a, b] = MT[I_DEL, S[a], S[b]]
    small_inverse(AS, nS, WS)
    IW[IW_NSTICK] = nS
    IW[IW_HAVE] = 0
    return STATUS_LCP


@njit
def workspace(P, IX, A, B, C):
    """The work arrays of one run of the packed system ``P, IX`` on the tableau ``A, B,
    C``: ``(IW, W, MT, SR, ZS, QS, KK, YB, TB, IU)``, the matrices unpacked into ``MT``
    and the tableau into ``TB, IU`` (what :func:`segment` reuses from one segment to the
    next; it resets the rest)."""
    ns = B.shape[0]
    nf = IX[H_NF]
    npr = IX[H_NP]
    nfr = IX[H_NFR]
    nu = IX[H_NU]
    nfs = IX[H_NFS]
    nh = IX[H_NH]
    ny = 2 * nf + N_HSTATE * nh + N_ENERGY
    d = max(max(max(nf, npr), max(nfr, nu)), max(nfs, 1))
    dz = max(d, N_HSTATE * nh)
    _, _, _, nIW, _, _, nW = offsets(IX, ns)
    IW = np.zeros(nIW, dtype=np.int64)
    W = np.zeros(nW)
    MT = np.zeros((N_MATS + 1, d, d))
    SR = np.zeros((ns + 2, 4, d))
    ZS = np.zeros((ns + 2, 3, dz))
    QS = np.zeros((ns + 2, 7, dz))
    KK = np.zeros((ns + 2, ny))
    YB = np.zeros((4, ny))
    TB = np.zeros((ns + 2, ns))
    IU = np.zeros((ns, ns + 1), dtype=np.uint64)
    unpack(P, IX, MT)
    for st in range(ns):
        TB[ns, st] = B[st]
        TB[ns + 1, st] = C[st]
        n = 0
        for m in range(ns):
            TB[st, m] = A[st, m]
            # the nonzero columns of row st of A (zero coefficients are skipped)
            if m < st and A[st, m] != 0.0:
                IU[st, n] = m
                n += 1
        IU[st, ns] = n
    return IW, W, MT, SR, ZS, QS, KK, YB, TB, IU


@njit(linked=True)
def run_segment(P, IX, bounds, uforce, A, B, C, t_start, h, i0, i1, n_sub, y, mode, out,
                counters, record_last, probe):
    """Integrate internal steps ``i0 .. i1-1`` (times ``t_start + i*h``) with constant
    bounds and controlled inputs ``uforce`` (the nu actuator forces, then the nh state
    elements' commands), recording every ``n_sub``-th step start.

    ``P, IX`` are the packed system (:func:`~inerter.engine._layout.pack`); ``A, B, C``
    the Runge-Kutta tableau; ``y`` and ``mode`` the state and modes, updated in place;
    ``out`` the :class:`~inerter.engine._layout.Trace` recorded.  ``counters`` =
    [n_events, n_rhs_steps, status, n_root_iterations].  The state at the segment end
    is written to the one-row trace ``probe`` (what a controller measures).
    """
    segment(workspace(P, IX, A, B, C), P, IX, bounds, uforce, t_start, h, i0, i1, n_sub, y,
            mode, out, counters, record_last, probe)


@njit
def segment(wk, P, IX, bounds, uforce, t_start, h, i0, i1, n_sub, y, mode, out, counters,
            record_last, probe):
    """:func:`run_segment` in the work arrays ``wk`` of :func:`workspace` (a loop of
    segments allocates and unpacks once): everything but the matrices and the tableau
    is reset first, so that each segment starts exactly as in fresh arrays."""
    # views that hold no reference: numba counts every array it passes with an atomic
    # increment and decrement, and each call below passes a dozen (the caller keeps the
    # owners alive); a controlled run takes a segment per sample
    IW, W, MT, SR, ZS, QS, KK, YB, TB, IU = wk
    IW, W, MT, SR, ZS, QS = borrow(IW), borrow(W), borrow(MT), borrow(SR), borrow(ZS), borrow(QS)
    KK, YB, TB, IU, P, IX = borrow(KK), borrow(YB), borrow(TB), borrow(IU), borrow(P), borrow(IX)
    out = Trace(borrow(out.x), borrow(out.v), borrow(out.a), borrow(out.phi),
                borrow(out.mode), borrow(out.energy), borrow(out.hforce))
    probe = Trace(borrow(probe.x), borrow(probe.v), borrow(probe.a), borrow(probe.phi),
                  borrow(probe.mode), borrow(probe.energy), borrow(probe.hforce))
    ns = TB.shape[1]
    nf = IX[H_NF]
    nfr = IX[H_NFR]
    nu = IX[H_NU]
    nh = IX[H_NH]
    ny = 2 * nf + N_HSTATE * nh + N_ENERGY
    iMODE, _, iFULL, _, oBND, oUF, _ = offsets(IX, ns)
    IW[:] = 0
    W[:] = 0.0
    MT[I_WS] = 0.0
    SR[:] = 0.0
    ZS[:] = 0.0
    QS[:] = 0.0
    KK[:] = 0.0
    YB[:] = 0.0
    IW[IW_NS] = ns
    IW[IW_NSUB] = n_sub
    W[W_TSTART] = t_start
    W[W_H] = h
    IW[IW_SC] = ns + 1
    IW[IW_SE] = ns
    # stage 0 is the right-hand side at the step start when C[0] == 0
    IW[IW_SFIRST] = 1 if TB[ns + 1, 0] == 0.0 else 0
    for j in range(ny):
        YB[0, j] = y[j]
    for e in range(nfr):
        W[oBND + e] = bounds[e]
        IW[iMODE + e] = mode[e]
    for j in range(nu):
        W[oUF + j] = uforce[j]
    for q in range(nh):  # the state elements' commands follow the forces
        W[oUF + nu + q] = uforce[nu + q]
    for st in range(ns):
        IW[iFULL + st] = 1 if TB[ns, st] != 0.0 else 0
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
                flag, _ = _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, out,
                                   counters)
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
        flag, i = _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, out, counters)
        if flag != FLAG_EVENT:
            break
        nev = 0
    t_fin = t_start + i1 * h
    if not (IW[IW_HAVE] == 1 and W[W_THAVE] == t_fin):
        _refill(t_fin, P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, counters)
    _record(i1 - i1, IX, IW, QS, YB, probe)
    for j in range(ny):
        y[j] = YB[0, j]
    for e in range(nfr):
        mode[e] = IW[iMODE + e]
    if counters[2] == STATUS_ZENO or counters[2] == STATUS_NONFINITE:
        return
    if record_last and i1 % n_sub == 0:
        _record(i1 // n_sub, IX, IW, QS, YB, out)
