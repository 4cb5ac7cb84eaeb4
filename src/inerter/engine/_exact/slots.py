"""Mode slots of the exact method: everything that depends on the mode, built once.

A mode (stick or slip of each friction group) is a linear ODE ``z' = A z``.  Its *slot*
(one per mode met, up to ``3^MAX_CACHED_GROUPS`` per lane, indexed by the mode code)
holds what the method needs of it: the linear rows of the accelerations, the groups'
forces, the reactions, the event functions and the probes (:func:`mode_rows`,
:func:`_event_rows`); ``A`` itself, the one-step propagator ``expm(A h)`` and the
propagators to the Gauss-Legendre nodes of a step (one series,
:func:`~inerter.engine._linalg.expm_many`); the power of every quadrature channel as a
quadratic form (:func:`power_forms_of`), and on first use inside a measuring window
their whole-step integrals (:func:`build_step_forms`).  A mode whose mirror (every slip
reversed) is built is obtained from it by exact sign changes (:func:`_mirror`).
"""
from __future__ import annotations

import numpy as np

from .._jit import njit
from .._layout import (I_CFF, I_CFP, I_CPF, I_CPP, I_DEL, I_FSF, I_GF, I_GP, I_KFF, I_KFP,
                       I_KPF, I_KPP, I_MFP, I_MINV, I_MINVG, I_MPF, I_MPP, I_UF, I_UP)
from .._linalg import expm_many, small_inverse
from .layout import GL_W, N_CH, N_GL, TAUS

__all__ = ["build_step_forms", "cached_slot", "digits", "mode_code", "mode_rows", "slot"]


@njit(linked=True)
def digits(code, ng, modes):
    """The modes of mode code ``code`` (base 3: 0 stick, 1 slip +, 2 slip -)."""
    c = code
    for e in range(ng):
        d = c % 3
        c //= 3
        modes[e] = 0 if d == 0 else (1 if d == 1 else -1)


@njit(linked=True)
def mode_code(modes, ng):
    """The code of ``modes`` (see :func:`digits`): the slot of the mode when every mode
    has one."""
    code = 0
    mul = 1
    for e in range(ng):
        m = modes[e]
        code += mul * (0 if m == 0 else (1 if m > 0 else 2))
        mul *= 3
    return code


@njit(linked=True)
def mode_rows(modes, mats, lay, XP, VP, AP, FS, ACC, PHR):
    """Acceleration rows (nf) and friction-force rows (ng) of the mode ``modes`` on the
    augmented state: the Runge-Kutta kernel's right-hand side, as linear maps.  Returns
    False when the sticking set's Delassus matrix is singular."""
    nf = lay.nf
    npr = lay.npr
    ng = lay.ng
    nu = lay.nu
    nfs = lay.nfs
    na = lay.na
    iF = lay.i_bound
    iU = lay.i_force
    R = np.zeros((nf, na))
    for i in range(nf):
        for j in range(nf):
            R[i, nf + j] -= mats[I_CFF, i, j]
            R[i, j] -= mats[I_KFF, i, j]
        for p in range(npr):
            for c in range(na):
                R[i, c] -= (mats[I_MFP, i, p] * AP[p, c] + mats[I_CFP, i, p] * VP[p, c]
                            + mats[I_KFP, i, p] * XP[p, c])
        for j in range(nu):
            R[i, iU + j] -= mats[I_UF, i, j]
        for q in range(nfs):
            for c in range(na):
                R[i, c] += mats[I_FSF, i, q] * FS[q, c]
    S = np.empty(ng, dtype=np.int64)
    nS = ng - ng  # (0 as a variable: with a literal 0 numba also compiled small_inverse
    # for Literal[int](0) while it typed the loop below; one specialisation instead)
    for e in range(ng):
        for c in range(na):
            PHR[e, c] = 0.0
        me = modes[e]
        if me != 0:
            PHR[e, iF + e] = me
            for i in range(nf):
                R[i, iF + e] -= mats[I_GF, i, e] * me
        else:
            S[nS] = e
            nS += 1
    if nS > 0:
        DS = np.empty((nS, nS))
        WS = np.empty((nS, nS))
        for a in range(nS):
            for b in range(nS):
                DS[a, b] = mats[I_DEL, S[a], S[b]]
        if not small_inverse(DS, nS, WS):
            return False
        ZT = np.zeros((nS, na))
        for a in range(nS):
            e = S[a]
            for c in range(na):
                s = 0.0
                for i in range(nf):
                    s += mats[I_MINVG, i, e] * R[i, c]
                for p in range(npr):
                    s += mats[I_GP, p, e] * AP[p, c]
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
                g = mats[I_GF, i, e]
                if g != 0.0:
                    for c in range(na):
                        R[i, c] -= g * PHR[e, c]
    for i in range(nf):
        for c in range(na):
            s = 0.0
            for j in range(nf):
                s += mats[I_MINV, i, j] * R[j, c]
            ACC[i, c] = s
    return True


@njit(linked=True)
def slot(l, code, ws):
    """The cache slot of mode ``code`` in lane ``l``, built on first use.  Returns -1
    when the mode's sticking set is singular."""
    s = cached_slot(l, code, ws.layout, ws.slot_code)
    return s if s > -2 else _build_slot(l, code, code if ws.layout.n_slots > 1 else 0, ws)


@njit(linked=True)
def cached_slot(l, code, lay, slot_code):
    """The slot of mode ``code`` in lane ``l`` if built (-1: singular), else -2.  Hot
    paths test this before passing the workspace on: a tuple argument costs a
    reference count per array (a third of the batch kernel's time, once)."""
    s = code if lay.n_slots > 1 else 0
    return s if slot_code[l, s] == code else -2


@njit(linked=True)
def _build_slot(l, code, s, ws):
    """Builds slot ``s`` of lane ``l`` for mode ``code`` (see :func:`slot`)."""
    lay = ws.layout
    mats = ws.mats
    sines = ws.sines
    sources = ws.sources
    slot_code = ws.slot_code
    has_forms = ws.has_forms
    generator = ws.generator
    propagator = ws.propagator
    rows = ws.rows
    h = ws.h
    probes = ws.probes
    nmc = lay.n_slots
    nf = lay.nf
    npr = lay.npr
    ng = lay.ng
    nu = lay.nu
    nfs = lay.nfs
    na = lay.na
    nt = lay.nt
    iT = lay.i_trig
    iF = lay.i_bound
    iU = lay.i_force
    i1 = lay.i_one
    XP = sources[l, 0:npr]
    VP = sources[l, npr:2 * npr]
    AP = sources[l, 2 * npr:3 * npr]
    FS = sources[l, 3 * npr:3 * npr + nfs]
    WR = sources[l, 3 * npr + nfs:3 * npr + nfs + ng]
    modes = np.empty(ng, dtype=np.int64)
    digits(code, ng, modes)
    if nmc > 1:
        # the mode with every slip reversed, if built, gives this one by signs alone
        for e in range(ng):
            modes[e] = -modes[e]
        mirror = mode_code(modes, ng)
        for e in range(ng):
            modes[e] = -modes[e]
        if mirror != code and slot_code[l, mirror] == mirror:
            return _mirror(l, code, s, mirror, modes, ws)
    R = rows[l, s]
    ACC = R[0:nf]
    PHR = R[nf:nf + ng]
    FPR = R[nf + ng:nf + ng + npr]
    EV = R[nf + ng + npr:nf + ng + npr + 2 * ng]
    PR = R[nf + ng + npr + 2 * ng:nf + ng + npr + 2 * ng + 2]
    M = mats[l]
    if not mode_rows(modes, M, lay, XP, VP, AP, FS, ACC, PHR):
        return -1
    A = generator[l, s]
    for i in range(na):
        for c in range(na):
            A[i, c] = 0.0
    for j in range(nf):
        A[j, nf + j] = 1.0
        for c in range(na):
            A[nf + j, c] = ACC[j, c]
    for k in range(nt):
        om = sines[l, k, 0]
        A[iT + 2 * k, iT + 2 * k + 1] = om
        A[iT + 2 * k + 1, iT + 2 * k] = -om
    for k in range(lay.ns):  # a recorded signal's derivatives: a chain ending in 0
        j = lay.i_spl + 4 * k
        A[j, j + 1] = 1.0
        A[j + 1, j + 2] = 1.0
        A[j + 2, j + 3] = 1.0
    # reactions at the prescribed coordinates
    for p in range(npr):
        for c in range(na):
            s_ = 0.0
            for i in range(nf):
                s_ += M[I_MPF, p, i] * ACC[i, c]
            for m in range(npr):
                s_ += (M[I_MPP, p, m] * AP[m, c] + M[I_CPP, p, m] * VP[m, c]
                       + M[I_KPP, p, m] * XP[m, c])
            for e in range(ng):
                s_ += M[I_GP, p, e] * PHR[e, c]
            FPR[p, c] = s_
        for i in range(nf):
            FPR[p, nf + i] += M[I_CPF, p, i]
            FPR[p, i] += M[I_KPF, p, i]
        for j in range(nu):
            FPR[p, iU + j] += M[I_UP, p, j]
    _event_rows(EV, modes, WR, PHR, ng, na, i1, iF)
    # the two probes
    nc = nf + npr
    MC = probes[l]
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
    expm_many(A, na, h, TAUS, FN)
    # (copied element by element: an array assigned to a slice compiles numba's
    # shape-mismatch message, its string formatting and joins, about 4 s of the exact
    # chain's first compile for a check these shapes never fail)
    P = propagator[l, s]
    NP = ws.node_prop[l, s]
    for i in range(na):
        for c in range(na):
            P[i, c] = FN[N_GL, i, c]
            for q in range(N_GL):
                NP[q, i, c] = FN[q, i, c]
    power_forms_of(l, s, ws, s < 0)  # False, as a variable: one specialisation (numba
    # compiles a function again for each literal argument it is called with)
    has_forms[l, s] = 0
    slot_code[l, s] = code
    return s


@njit(linked=True)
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


@njit(linked=True)
def _mirror(l, code, s, s2, modes, ws):
    """Slot ``s`` of mode ``code`` from slot ``s2`` of its mirror, the same mode with
    every slip reversed.  The mirror is the same system with the slipping elements'
    bounds negated: with ``D`` the diagonal of -1 at those bounds' coordinates and 1
    elsewhere, ``A = D A₂ D``, so ``Φ = D Φ₂ D`` (and the node propagators), every
    linear row ``R = R₂ D`` and every quadratic form ``Q = D Q₂ D``.  Each is an exact
    sign change of what a build computes (the same sums, negated term by term); only
    the event rows (``s·w``) are built anew.  Half the slot builds of a one-element
    network, which a random batch makes per lane."""
    lay = ws.layout
    sources = ws.sources
    slot_code = ws.slot_code
    has_forms = ws.has_forms
    generator = ws.generator
    propagator = ws.propagator
    step_forms = ws.step_forms
    rows = ws.rows
    power_forms = ws.power_forms
    node_prop = ws.node_prop
    nf = lay.nf
    npr = lay.npr
    ng = lay.ng
    nfs = lay.nfs
    na = lay.na
    iF = lay.i_bound
    dd = np.ones(na)
    for e in range(ng):
        if modes[e] != 0:
            dd[iF + e] = -1.0
    nodes = has_forms[l, s2] != 0  # (the window's forms only where the mirror has them)
    for i in range(na):
        for c in range(na):
            g = dd[i] * dd[c]
            generator[l, s, i, c] = g * generator[l, s2, i, c]
            propagator[l, s, i, c] = g * propagator[l, s2, i, c]
            for k in range(N_GL):
                node_prop[l, s, k, i, c] = g * node_prop[l, s2, k, i, c]
            for q in range(N_CH):
                power_forms[l, s, q, i, c] = g * power_forms[l, s2, q, i, c]
                if nodes:
                    step_forms[l, s, q, i, c] = g * step_forms[l, s2, q, i, c]
    oev = nf + ng + npr
    for r in range(rows.shape[2]):
        if oev <= r < oev + 2 * ng:
            continue
        for c in range(na):
            rows[l, s, r, c] = rows[l, s2, r, c] * dd[c]
    WR = sources[l, 3 * npr + nfs:3 * npr + nfs + ng]
    _event_rows(rows[l, s, oev:oev + 2 * ng], modes, WR, rows[l, s, nf:nf + ng], ng, na,
                lay.i_one, iF)
    has_forms[l, s] = has_forms[l, s2]
    slot_code[l, s] = code
    return s


@njit(linked=True)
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


@njit(linked=True)
def power_forms_of(l, s, ws, whole):
    """The power of every quadrature channel in slot ``s`` as a quadratic form of the
    state, ``p_q = z' Q_q z``: damping, friction, actuators, input (the Runge-Kutta
    kernel's power terms), then F^2, F a, a^2 of the probes, each a sum of products of
    two linear functions (:func:`_pair`).  The one definition of those powers: pieces
    of steps evaluate them at their Gauss-Legendre nodes (:func:`powers4`), and with
    ``whole`` their whole-step integrals ``W_q`` are built too (:func:`build_step_forms`)."""
    lay = ws.layout
    mats = ws.mats
    sources = ws.sources
    rows = ws.rows
    power_forms = ws.power_forms
    nf = lay.nf
    npr = lay.npr
    ng = lay.ng
    nu = lay.nu
    nfs = lay.nfs
    na = lay.na
    iU = lay.i_force
    M = mats[l]
    R = rows[l, s]
    VP = sources[l, npr:2 * npr]
    FS = sources[l, 3 * npr:3 * npr + nfs]
    WR = sources[l, 3 * npr + nfs:3 * npr + nfs + ng]
    Q = power_forms[l, s]
    Q[:] = 0.0
    a = np.zeros(na)
    b = np.zeros(na)
    u = np.zeros(na)
    v = np.zeros(na)
    W = ws.step_forms[l, s]
    FN = ws.node_prop[l, s]
    hw = ws.h if whole else 0.0
    if whole:
        W[:] = 0.0
    for i in range(nf):  # damping: v'Cff v + 2 v'Cfp vp + vp'Cpp vp
        a[:] = 0.0
        b[:] = 0.0
        a[nf + i] = 1.0
        for j in range(nf):
            b[nf + j] += M[I_CFF, i, j]
        for p in range(npr):
            for c in range(na):
                b[c] += 2.0 * M[I_CFP, i, p] * VP[p, c]
        _pair(Q[0], a, b, 1.0, W[0], FN, hw, u, v)
    for p in range(npr):
        b[:] = 0.0
        for q in range(npr):
            for c in range(na):
                b[c] += M[I_CPP, p, q] * VP[q, c]
        _pair(Q[0], VP[p], b, 1.0, W[0], FN, hw, u, v)
    for e in range(ng):  # friction: phi w
        _pair(Q[1], R[nf + e], WR[e], 1.0, W[1], FN, hw, u, v)
    for j in range(nu):  # actuators: u (Uf'v + Up'vp)
        a[:] = 0.0
        b[:] = 0.0
        a[iU + j] = 1.0
        for i in range(nf):
            b[nf + i] += M[I_UF, i, j]
        for p in range(npr):
            for c in range(na):
                b[c] += M[I_UP, p, j] * VP[p, c]
        _pair(Q[2], a, b, 1.0, W[2], FN, hw, u, v)
    for q in range(nfs):  # input: applied forces and the reactions at the prescribed nodes
        b[:] = 0.0
        for i in range(nf):
            b[nf + i] = M[I_FSF, i, q]
        _pair(Q[3], FS[q], b, 1.0, W[3], FN, hw, u, v)
    for p in range(npr):
        _pair(Q[3], R[nf + ng + p], VP[p], 1.0, W[3], FN, hw, u, v)
    o = nf + ng + npr + 2 * ng
    _pair(Q[4], R[o], R[o], 1.0, W[4], FN, hw, u, v)
    _pair(Q[5], R[o], R[o + 1], 1.0, W[5], FN, hw, u, v)
    _pair(Q[6], R[o + 1], R[o + 1], 1.0, W[6], FN, hw, u, v)


@njit(linked=True)
def build_step_forms(l, s, ws):
    """The per-step quadratic forms of slot ``s`` (built on first use): channel ``q``'s
    integral over a whole step from state ``z`` is ``z' W_q z``, with
    ``W_q = h Σ_i w_i Φ(c_i h)' Q_q Φ(c_i h)`` (4-point Gauss-Legendre on the exact
    flow) and ``Q_q`` the power of channel ``q`` (:func:`power_forms_of`)."""
    lay = ws.layout
    has_forms = ws.has_forms
    step_forms = ws.step_forms
    if has_forms[l, s] != 0:
        return
    na = lay.na
    power_forms_of(l, s, ws, s >= 0)  # True, as a variable (see _build_slot)
    W = step_forms[l, s]
    mask = 0
    for q in range(N_CH):
        nz = False
        for r in range(na):
            for c in range(na):
                if W[q, r, c] != 0.0:
                    nz = True
        if nz:
            mask |= 1 << q
    has_forms[l, s] = 1 + 2 * mask
