"""The Runge-Kutta method's worker: every right-hand side, whole steps, event location.

Between events every mode is a smooth ODE (linear but for the hysteretic elements, whose
states ride along in the state vector), integrated with a fixed-step explicit
Runge-Kutta tableau (DOP853's 8th-order one by default).  Events (a slipping group's
relative velocity reaching zero, a sticking group's force reaching its bound) are
located to round-off (and so are a backlash's contacts opening and closing) by a
safeguarded Illinois iteration on true partial steps; the
modes are then settled by the Coulomb rule (:mod:`inerter.engine._coulomb`) in
:mod:`inerter.engine._rk.run`.  Energy bookkeeping rides along as five quadrature states
integrated with the same tableau: work dissipated in dampers, dissipated in friction,
absorbed by controlled forces, the work put in by the sources, and the work absorbed by
the hysteretic elements.

Why :func:`_advance` is one long function
-----------------------------------------
The arithmetic is that of the straightforward formulation, operation by operation
(results are bitwise those of evaluating the dense formulas at every stage; this
matters: stick/slip decisions at an event can hinge on the last bit).  The speed comes
from the structure, and the structure needs the one function:

* ``_advance`` evaluates every right-hand side.  It runs whole steps and the event
  location itself and returns to ``run_segment`` only at events, so the hot loop calls
  no function and creates no array (in numba each array passed to a function, or bound
  to a new name inside an inlined one, costs an atomic reference count increment and
  decrement).  Its passes (sources, the dependency chain, the power terms, the event
  functions, the step decision, the root finder) are its sections, in that order;
* its work arrays are small multi-dimensional arrays indexed by loop variables (a
  computed signed index costs numba's negative-index wraparound on every access; the
  tableau's nonzero pattern is kept as uint64, which has none);
* the right-hand side at the current state (slot IW_SC) is kept: after a step without
  event it is the one at that step's end, which gives Runge-Kutta stage 0 of the next
  step, what is recorded, and the event function at the step start, so no evaluation is
  repeated; the sources of all stage times of a step are evaluated first, and stages at
  bitwise equal times share one evaluation;
* within a step the dependency chain from stage to stage (stage state, forces,
  accelerations) is computed apart from the power terms, which are only computed where
  they are used (stages with B != 0, the step end, a refilled start);
* ``_advance`` takes its scalar arguments in the work arrays, so that numba compiles it
  once rather than once per literal argument, and the batch
  (:func:`inerter.engine._laws.run_rk_batch`) calls the single run's loop with its very
  types.

Work arrays of one run
----------------------
Small multi-dimensional arrays, indexed by loop variables (no index arithmetic in the
hot loops); ``d = max(nf, npr, nfr, nu, nfs, 1)``, ``ns + 2`` slots: slots 0 .. ns-1 are
the Runge-Kutta stages, slots ns and ns + 1 hold the right-hand side at the current state
(IW_SC) and at the end of the step being taken (IW_SE)::

    MT (N_MATS + 1, d, d)   the matrices I_* (zero-padded), then the inverse Delassus
                            matrix of the sticking set (I_WS)
    SR (ns + 2, 4, d)       per slot the sources: xp, vp, ap, applied forces
    ZS (ns + 2, 3, dz)      per slot the state: x, v, the hysteretic states
                            (``dz = max(d, N_HSTATE nh)``)
    QS (ns + 2, 7, dz)      per slot accelerations, friction forces, generalised forces r,
                            sticking right-hand sides, hysteretic tensions, their
                            relative velocities and displacements
    KK (ns + 2, ny)         per slot the derivative
    YB (4, ny)              the state y, step end, trial end, bracket end
    TB (ns + 2, ns)         the tableau: A, then B, then C
    IU (ns, ns + 1) uint64  the nonzero columns of each row of A, their count last

``IW`` (int64): the header ``IW_*``, then the modes (nfr), the sticking set (nfr) and per
stage 1 when its power terms are used (B != 0) (ns).  ``W`` (float64): the header
``W_*``, then the bounds (nfr), the controlled forces (nu) and the state elements'
commands (nh; a controller may change them like the forces).  Header entries are named
constants; the sections after the headers start at the offsets of :func:`offsets`.
"""
from __future__ import annotations

import numpy as np

from .._jit import njit
from .._hysteresis import K_BACKLASH, N_HPAR, N_HSTATE, eta_of, gap_event, law
from .._layout import (H_NF, H_NFR, H_NFS, H_NH, H_NP, H_NU, H_NZ, H_OFSPAR, H_OHPAR,
                       H_OSPAR, H_OTAB, H_XFK, H_XHK, H_XKIN, H_XSK, I_CFF, I_CFP, I_CPF, I_CPP, I_FSF, I_GF, I_GP,
                       I_KFF, I_KFP, I_KPF, I_KPP, I_MFP, I_MINV, I_MINVG, I_MPF, I_MPP,
                       I_UF, I_UP, N_ENERGY, N_MATS, STATUS_NONFINITE)
from .._sources import N_SRC_PAR, SRC_MULTISINE, SRC_SPLINE, _src_eval, _src_simple

MAX_ROOT_ITER = 80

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


@njit(linked=True)
def offsets(IX, ns):
    """Offsets of the modes, sticking set and stage flags in IW, of the bounds and
    controlled inputs (forces, then the state elements' commands) in W, and the sizes of
    IW and W."""
    nfr = IX[H_NFR]
    iMODE = N_IWHEAD
    iS = iMODE + nfr
    iFULL = iS + nfr
    oBND = N_WHEAD
    oUF = oBND + nfr
    return iMODE, iS, iFULL, iFULL + ns, oBND, oUF, oUF + IX[H_NU] + IX[H_NH]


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


@njit(linked=True)
def _advance(P, IX, IW, W, MT, SR, ZS, QS, KK, YB, TB, IU, out, counters):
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
    element at rest), and over the backlash elements of ``g/2 - |d|`` (open) and
    ``m d - g/2`` (in contact on side ``m``).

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
    nh = IX[H_NH]
    nzs = N_HSTATE * nh
    ny = 2 * nf + nzs + N_ENERGY
    ohpar = IX[H_OHPAR]
    xhk = IX[H_XHK]
    iMODE, iS, iFULL, _, oBND, oUF, _ = offsets(IX, ns)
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
                # stage 0 is the right-hand side at the step start (its power terms are
                # copied in the power pass, once slot sc has them)
                for j in range(2 * nf + nzs):
                    KK[0, j] = KK[sc, j]
            if sg < 0:
                sl = sc
                for j in range(nf):
                    ZS[sl, 0, j] = YB[0, j]
                    ZS[sl, 1, j] = YB[0, nf + j]
                for j in range(nzs):
                    ZS[sl, 2, j] = YB[0, 2 * nf + j]
            elif sg < ns:
                # stage state (the energy states are not read by the right-hand side)
                sl = sg
                cnt = IU[sg, wA]
                for j in range(2 * nf + nzs):
                    s = YB[0, j]
                    for k in range(cnt):
                        m = IU[sg, k]
                        s += hs * TB[sg, m] * KK[m, j]
                    if j < nf:
                        ZS[sl, 0, j] = s
                    elif j < 2 * nf:
                        ZS[sl, 1, j - nf] = s
                    else:
                        ZS[sl, 2, j - 2 * nf] = s
            else:
                sl = se
                for j in range(2 * nf + nzs):
                    s = 0.0
                    for m in range(ns):
                        s += TB[rB, m] * KK[m, j]
                    zj = YB[0, j] + hs * s
                    YB[yr1, j] = zj
                    if j < nf:
                        ZS[sl, 0, j] = zj
                    elif j < 2 * nf:
                        ZS[sl, 1, j - nf] = zj
                    else:
                        ZS[sl, 2, j - 2 * nf] = zj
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
            # hysteretic elements: their tensions (QS row 4; relative velocities row 5,
            # displacements row 6) and the rates of their states (u, y, z)
            for q in range(nh):
                kq = IX[xhk + 3 * q]
                ci = IX[xhk + 3 * q + 1]
                cj = IX[xhk + 3 * q + 2]
                dq = 0.0
                wq = 0.0
                if ci >= 0:
                    if ci < nf:
                        dq = ZS[sl, 0, ci]
                        wq = ZS[sl, 1, ci]
                    else:
                        dq = SR[sl, 0, ci - nf]
                        wq = SR[sl, 1, ci - nf]
                if cj >= 0:
                    if cj < nf:
                        dq -= ZS[sl, 0, cj]
                        wq -= ZS[sl, 1, cj]
                    else:
                        dq -= SR[sl, 0, cj - nf]
                        wq -= SR[sl, 1, cj - nf]
                po = ohpar + N_HPAR * q
                oz = N_HSTATE * q
                uq = ZS[sl, 2, oz]
                yd, zd, fq = law(kq, P, po, dq, wq, uq, ZS[sl, 2, oz + 1], ZS[sl, 2, oz + 2])
                KK[sl, 2 * nf + oz] = -eta_of(kq, P, po) * (uq - W[oUF + nu + q])
                KK[sl, 2 * nf + oz + 1] = yd
                KK[sl, 2 * nf + oz + 2] = zd
                QS[sl, 4, q] = fq
                QS[sl, 5, q] = wq
                QS[sl, 6, q] = dq
                if 0 <= ci < nf:
                    QS[sl, 2, ci] -= fq
                if 0 <= cj < nf:
                    QS[sl, 2, cj] += fq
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
        b = 2 * nf + nzs
        sg = sg0
        while sg <= sg1:
            if sg == 1 and s_first == 1:
                for j in range(N_ENERGY):
                    KK[0, b + j] = KK[sc, b + j]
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
                    for q in range(nh):
                        if IX[xhk + 3 * q + 1] == nf + p:
                            fp += QS[sl, 4, q]
                        if IX[xhk + 3 * q + 2] == nf + p:
                            fp -= QS[sl, 4, q]
                    pin += fp * SR[sl, 1, p]
                ph = 0.0
                for q in range(nh):
                    ph += QS[sl, 4, q] * QS[sl, 5, q]
                KK[sl, b] = pd
                KK[sl, b + 1] = pf
                KK[sl, b + 2] = pu
                KK[sl, b + 3] = pin
                KK[sl, b + 4] = ph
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
            for q in range(nh):
                if IX[xhk + 3 * q] == K_BACKLASH:
                    ge = gap_event(P, ohpar + N_HPAR * q, QS[sl, 6, q], ZS[sl, 2, N_HSTATE * q])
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
                    out.x[k, j] = YB[0, j]
                    out.v[k, j] = YB[0, nf + j]
                    out.a[k, j] = QS[sc, 0, j]
                for e in range(nfr):
                    out.phi[k, e] = QS[sc, 1, e]
                    out.mode[k, e] = IW[iMODE + e]
                for j in range(N_ENERGY):
                    out.energy[k, j] = YB[0, b + j]
                for q in range(nh):
                    out.hforce[k, q] = QS[sc, 4, q]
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
