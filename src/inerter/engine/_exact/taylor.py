"""The exact method's flow inside a step: its Taylor polynomial, event roots and peaks.

A step with an event is redone from its start on the Taylor polynomial of the flow,
``z(θH) = Σ_k (A H)^k z / k! θ^k``, summed until it has converged to round-off
(:func:`taylor`; the caller halves the interval where it would not).  A linear function
``R·z`` of the state (an event function, a probe) is then a polynomial in θ
(:func:`coeffs`), whose first sign change is located to round-off (:func:`scan8`,
:func:`root_in_scan`) and whose extrema give a probe's peaks (:func:`poly_peak`).
Quadratic functions of the state (the quadrature channels' powers) are evaluated at four
node states side by side (:func:`powers4`).

Cost notes (measured; see ``benchmarks/bench_events.py``): rewriting the Taylor terms,
Horner sums or dot products in registers, or as two interleaved recurrences (A²), or
inlining them, measured no faster on the event path: its cost is spread over many small
steps.  Four dynamic components (one free coordinate and one sine: the rig, the
isolator) run at a literal width, so that their loops unroll.
"""
from __future__ import annotations

import numpy as np

from .._jit import njit
from .layout import KMAX, M_PEAK, N_CH

__all__ = ["coeffs", "dot", "first_root", "horner", "poly", "poly_peak", "powers4",
           "root_in_scan", "scan8", "taylor"]


@njit(linked=True)
def powers4(l, s, ZQ, power_forms, na, out, q0, q1):
    """Channels ``q0 .. q1-1``: their powers at the four node states ``ZQ[i]`` (length
    ``na``) in the mode of slot ``s``, ``out[i·N_CH + q] = z_i' Q_q z_i`` with
    ``Q_q = power_forms[l, s, q]`` (:func:`~.slots.power_forms_of`).  The four states go
    side by side (independent sums, each over r and c in order).  (Hot helpers take the arrays they
    read, not the workspace: a tuple argument costs a reference count per member.)"""
    for q in range(q0, q1):
        t0 = t1 = t2 = t3 = 0.0
        for r in range(na):
            a0 = a1 = a2 = a3 = 0.0
            for c in range(na):
                w = power_forms[l, s, q, r, c]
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


@njit(linked=True)
def dot(row, z, n):
    """``Σ_c row[c] z[c]`` over ``c < n``, in order."""
    s = 0.0
    for c in range(n):
        s += row[c] * z[c]
    return s


@njit(linked=True)
def taylor(A, na, ndyn, z0, H, T):
    """``T[k] = (A H)^k z0 / k!``; returns the number of terms K (``z(θH) = Σ_{k<=K}
    T[k] θ^k`` to round-off for θ in [0, 1]) or -1 when not converged in KMAX terms.
    Row ``KMAX + 1`` of ``T`` is scratch (the largest term of each component).  The
    constant part of ``z`` (components ``ndyn ..``) is in ``T[0]`` only: its later rows
    are left unset, and the readers (:func:`horner`, :func:`coeffs`) skip them.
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


@njit(linked=True)
def horner(T, K, theta, na, nd, out):
    """``out[c] = Σ_k T[k, c] θ^k`` (Horner in each component).  The components go
    side by side, the terms outermost: the same operations per component as one Horner
    chain after another (bitwise), written as independent sums.  The constant part
    (components ``nd ..``, nonzero in ``T[0]`` only) is copied.  Four dynamic
    components run at a literal width (as :func:`taylor`)."""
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


@njit(linked=True)
def coeffs(rows, l, s, j, T, K, na, nd, cf):
    """``cf[k] = Σ_c R[c] T[k, c]`` for k = 0..K with ``R = rows[l, s, j]``: the Taylor
    coefficients of the linear function ``R·z`` on the flow.  Summed over c in order
    (as :func:`dot`), one term after another along the rows of ``T`` (the K + 1 sums
    are independent; no row view is made: a view costs a reference count).  The
    constant part of ``z`` (components ``nd ..``) is in ``T[0]`` only, so it adds to
    ``cf[0]`` only.  Four dynamic components run at a literal width (as :func:`taylor`;
    with the terms innermost instead, reading ``T`` down its columns, measured 5 %
    slower on an event step)."""
    if nd == 4:
        _coeffs_w(rows, l, s, j, T, K, na, cf, 4)
    else:
        _coeffs_w(rows, l, s, j, T, K, na, cf, nd)


@njit(inline="always")
def _coeffs_w(rows, l, s, j, T, K, na, cf, nd):
    for k in range(K + 1):
        acc = 0.0
        for c in range(nd):
            acc += rows[l, s, j, c] * T[k, c]
        cf[k] = acc
    for c in range(nd, na):
        cf[0] += rows[l, s, j, c] * T[0, c]


@njit(linked=True)
def poly(cf, K, theta):
    s = cf[K]
    for k in range(K - 1, -1, -1):
        s = s * theta + cf[k]
    return s


@njit(inline="always")
def scan8(cf, K, th_end, d):
    """``p(th_end·m/8)`` (``d`` 0) or ``p'(th_end·m/8)`` (``d`` 1) for m = 1..8: the
    scans of the root finder and of :func:`poly_peak`, as eight independent Horner
    sums in one pass (about one evaluation instead of eight).  Bitwise the scalar
    Horner from the top term (:func:`poly`, p' with coefficients ``k·cf[k]``)."""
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


@njit(linked=True)
def first_root(cf, K):
    """First θ in (0, 1] where the polynomial ``cf`` (nonnegative at 0 up to round-off)
    becomes negative: the smallest float found with a negative value just after the
    root (Newton from a bracket of an 8-point scan, safeguarded by bisection), or 2.0
    if the polynomial stays nonnegative on the scan (steps resolve the dynamics, so
    the flow is smooth on this scale).  Returns ``(θ, n)`` with ``n`` the number of
    polynomial evaluations after the scan (the cost, a regression guard in the tests)."""
    return root_in_scan(cf, K, scan8(cf, K, 1.0, 0))


@njit(linked=True)
def root_in_scan(cf, K, scan):
    """:func:`first_root` given the scan's values ``scan`` (:func:`scan8`)."""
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
            if poly(cf, K, mid) < 0.0:
                hi = mid
            else:
                lo = mid
        return hi, nit
    # the first float past the root with a negative value
    x = th
    if poly(cf, K, x) < 0.0:
        for _ in range(16):
            y = np.nextafter(x, -1.0)
            nit += 1
            if y <= 0.0 or poly(cf, K, y) >= 0.0:
                break
            x = y
    else:
        for _ in range(16):
            x = np.nextafter(x, 2.0)
            nit += 1
            if poly(cf, K, x) < 0.0:
                break
    return x, nit


@njit(linked=True)
def poly_peak(cf, K, th_end, met):
    """Largest |p(θ)| at the zeros of p' in [0, th_end] into ``met[M_PEAK]`` (a scan
    for sign changes of p' at nine points, evaluated in one pass, then Newton)."""
    n_scan = 8
    d0 = cf[1] if K >= 1 else 0.0  # p'(0)
    ds = scan8(cf, K, th_end, 1)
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
                v = abs(poly(cf, K, x))
                if v > met[M_PEAK]:
                    met[M_PEAK] = v
        dprev = d
