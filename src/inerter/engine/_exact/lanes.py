"""The exact method's batch kernel for sweeps: lanes side by side, one window each.

:func:`sweep_batch` runs many runs of one network structure in blocks of ``LANES``,
over every core, and keeps no time series: per run it integrates a measured force ``F``
and a reference acceleration ``a`` (two linear probes of the state) over a window at
the run's end (peak |F|, ∫F², the dissipated energy, ∫F·a, ∫a²).  Inside a block
(:func:`_block`) every step is the scalar step with the lanes innermost (lane-minor
arrays, branch-free, vectorised); a lane whose step has an event, or whose window starts
inside the step, is redone from its step start on the event path of :mod:`.run`, so
every lane follows its single run's arithmetic exactly.

Cost notes (measured; see ``benchmarks/run_all.py``): the vectorised rig step is ~3 ns
per lane; in a random batch an event costs ~2-2.5 µs with its share of the slip modes'
slot builds and the lane reload, about half of the batch's time.  A single fused pass
over the lanes per step measured 5x slower (LLVM does not vectorise a loop over that
many arrays), so the step stays as separate lane loops.
"""
from __future__ import annotations

import math

import numpy as np

from .._jit import borrow, njit, prange
from .._layout import STATUS_NONFINITE
from .layout import LANES, M_AA, M_DISS, M_DUR, M_FA, M_PEAK, M_SQ, N_CH, borrowed, workspace
from .run import affine, interval, lane_init, probe_peak, refine_peak
from .slots import build_step_forms

__all__ = ["sweep_batch"]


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


#: the quadrature channels a window reads (:func:`_load_lane`): the dissipations 0 and 1,
#: and the probes' F^2, F a and a^2
WINDOW_CHANNELS = (1 << 0) | (1 << 1) | (1 << 4) | (1 << 5) | (1 << 6)


@njit(linked=True)
def _load_lane(l, s, z, lay, propagator, step_forms, rows, PS, BS, RS, GS, GC, PRS, PRC, WQ,
               WLQ, KQQ, B, GCl, WL, KQ, quad):
    """Lane ``l``'s propagator, offsets, rotations, event rows, probe row and (``quad``)
    window quadratic forms of slot ``s`` (built: :func:`~.slots.build_step_forms`) into the
    lane-minor arrays of the vectorised loop: the scalar loop's very numbers."""
    nd = lay.ndyn
    nx = 2 * lay.nf
    iT = lay.i_trig
    o = lay.nf + lay.ng + lay.npr
    PRC[0, l] = affine(l, s, z, lay, propagator, step_forms, rows, B, GCl, WL, KQ,
                       WINDOW_CHANNELS if quad else 0)
    for r in range(nx):
        for c in range(nd):
            PS[r, c, l] = propagator[l, s, r, c]
        BS[r, l] = B[r]
    for k in range(lay.nt):
        a = iT + 2 * k
        RS[k, 0, l] = propagator[l, s, a, a]
        RS[k, 1, l] = propagator[l, s, a, a + 1]
        RS[k, 2, l] = propagator[l, s, a + 1, a]
        RS[k, 3, l] = propagator[l, s, a + 1, a + 1]
    for j in range(2 * lay.ng):
        for c in range(nd):
            GS[j, c, l] = rows[l, s, o + j, c]
        GC[j, l] = GCl[j]
    for c in range(nd):
        PRS[0, c, l] = rows[l, s, o + 2 * lay.ng, c]
    if quad:
        # window channels: dissipation (damping + friction), F^2, F a, a^2
        W = step_forms[l, s]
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


@njit(linked=True)
def _block(P2, IX2, ng, bounds2, uforce2, y02, mode2, probes, t0, h, n_steps, i_win, t_win,
           met2, counters2):
    """One block of lanes, every step vectorised: the scalar step with the lanes
    innermost (lane-minor arrays, branch-free), including the window's quadratures and
    peak tracking.  A lane whose step ends with a negative event function, or whose
    window starts inside the step, is redone from its step start on the exact event
    path; so every lane follows its single run's arithmetic exactly."""
    nl = P2.shape[0]
    own = workspace(P2, IX2, ng, h, probes)
    ws = borrowed(own)  # (own stays in use to the end)
    lay = ws.layout
    has_forms = ws.has_forms
    generator = ws.generator
    propagator = ws.propagator
    step_forms = ws.step_forms
    rows = ws.rows
    scratch = ws.scratch
    na = lay.na
    nd = lay.ndyn
    nx = 2 * lay.nf
    nt = lay.nt
    iT = lay.i_trig
    nev = 2 * lay.ng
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
        s = lane_init(l, zl, mode2[l], y02[l], bounds2[l], uforce2[l], t0, ws, counters2[l])
        slots[l] = s
        for c in range(na):
            Z[c, l] = zl[c]
        if s < 0:
            dead[l] = True
        else:
            if i_first == 0 and has_forms[l, s] == 0:
                build_step_forms(l, s, ws)
            _load_lane(l, s, zl, lay, propagator, step_forms, rows, PS, BS, RS, GS, GC, PRS,
                       PRC, WQ, WLQ, KQQ, B, GCl, WL, KQ, i_first == 0)
    for i in range(n_steps):
        inwin = i >= i_first
        if i == i_first and i > 0:
            # the window's quadratic forms from here on
            for l in range(nl):
                if not dead[l]:
                    for c in range(na):
                        zl[c] = Z[c, l]
                    if has_forms[l, slots[l]] == 0:
                        build_step_forms(l, slots[l], ws)
                    _load_lane(l, slots[l], zl, lay, propagator, step_forms, rows, PS, BS, RS,
                               GS, GC, PRS, PRC, WQ, WLQ, KQQ, B, GCl, WL, KQ, True)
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
                    s = interval(l, zl, mode2[l], s, ta, t_win[l], ws, en, False, met, False,
                                  cnt)
                    if s >= 0:
                        probe_peak(l, s, zl, rows, lay, met)
                        s = interval(l, zl, mode2[l], s, t_win[l], ta + h, ws, en, False, met,
                                      True, cnt)
                else:
                    s = interval(l, zl, mode2[l], s, ta, ta + h, ws, en, False, met,
                                  i > i_win[l], cnt)
                if s < 0:
                    dead[l] = True
                    continue
                for c in range(nd):
                    ZN[c, l] = zl[c]
                slots[l] = s
                if inwin and has_forms[l, s] == 0:
                    build_step_forms(l, s, ws)
                _load_lane(l, s, zl, lay, propagator, step_forms, rows, PS, BS, RS, GS, GC, PRS,
                           PRC, WQ, WLQ, KQQ, B, GCl, WL, KQ, inwin)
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
                    refine_peak(l, sPP[l], zl, lay, generator, rows, h, scratch, met2[l])
                    for c in range(nd):
                        zl[c] = ZP[c, l]
                    refine_peak(l, sP[l], zl, lay, generator, rows, h, scratch, met2[l])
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
                counters2[l, 2] = STATUS_NONFINITE
            y02[l, c] = zl[c]
        # the last step: its maximum has no later sample to show it
        for c in range(nd):
            zl[c] = ZPP[c, l]
        refine_peak(l, sPP[l], zl, lay, generator, rows, h, scratch, met)
    own.mats[0, 0, 0, 0] = ws.mats[0, 0, 0, 0]  # (own and keep in use to here: the views
    # are valid while they live)
    keep[0][0, 0, 0] = PS[0, 0, 0]


@njit(parallel=True, linked="body")
def sweep_batch(P2, IX2, ng, bounds2, uforce2, y02, mode2, probes, t0, h, n_steps, t_win, met2,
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
               mode2[r0:r1], probes[r0:r1], t0, h, n_steps, i_win[r0:r1], t_win[r0:r1],
               met2[r0:r1], counters2[r0:r1])
