"""Small dense linear algebra of the kernels (sizes of a few friction groups or a
few dozen state components), written out so that numba compiles it into the callers:
the Gauss-Jordan inverse of the stick/slip resolution and the matrix exponential of the
exact method.
"""
from __future__ import annotations

import numpy as np

from ._jit import njit

__all__ = ["balance", "expm_many", "matmul_into", "small_inverse"]


@njit(linked=True)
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


@njit(linked=True)
def balance(A, n, Ab, d):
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
            if c == 0.0 or r == 0.0 or not c + r < np.inf:  # (inf or NaN: leave it)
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


@njit(linked=True)
def matmul_into(A, B, n, out, scale):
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


@njit(linked=True)
def expm_many(Am, n, h, taus, out):
    """``out[i] = expm(Am·taus[i]·h)`` (``taus`` in [0, 1]).  The matrix is balanced (exact
    power-of-two scaling, so that the mechanical modes' ``‖A h‖`` is near ``ω h``:
    without it the stiffness term ``k/m·h`` forces squarings that each double the
    propagator's round-off, which then accumulates over thousands of steps); where
    ``‖A h‖ <= 1/2`` one Taylor series ``T_k = (A h)^k / k!`` (summed to 1e-18) serves
    every ``tau`` by Horner, else each is scaled by 2^-s, summed and squared s times."""
    Ab = np.zeros((n, n))
    d = np.zeros(n)
    balance(Am, n, Ab, d)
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
            matmul_into(TT[k - 1], Ab, n, TT[k], h / k)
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
        while nq > 0.25 and sq < 1100:  # (an infinite norm: a NaN propagator, not a hang)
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
            matmul_into(T, Ab, n, T2, hs / k)
            for i in range(n):
                for j in range(n):
                    T[i, j] = T2[i, j]
                    X[i, j] += T2[i, j]
        for _ in range(sq):
            matmul_into(X, X, n, T2, 1.0)
            for i in range(n):
                for j in range(n):
                    X[i, j] = T2[i, j]
        for i in range(n):
            for j in range(n):
                out[q, i, j] = d[i] * X[i, j] / d[j]
