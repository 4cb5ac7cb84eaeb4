"""Signals as the kernels read them: kinds, flat parameters and compiled evaluation.

A signal of :mod:`inerter.excitation` (a prescribed displacement [m] or an applied force
[N]) enters the packed network as a *kind*, ``N_SRC_PAR`` parameters and an optional
table shared by all sources of the network (:func:`encode`).  The kernels evaluate it
with :func:`_src_eval` (``x, v, a`` at a time; a force source uses ``x`` only).

Adding a signal kind is one place: a kind number and an encoder here (``_ENCODERS``),
its evaluation in :func:`_src_eval`, and, if the exact method is to take it (its forcing
must itself solve a linear ODE), its rows in :func:`inerter.engine._exact.layout.source_rows`
and its entry in ``EXACT_KINDS``.
"""
from __future__ import annotations

import math

import numpy as np

from ..excitation import Constant, MultiSine, Ramp, Recorded, Signal, Sine
from .._errors import InerterTypeError
from ._jit import njit

__all__ = ["EXACT_KINDS", "N_SRC_PAR", "encode", "source_eval"]

# source kinds (prescribed displacements and applied forces share them)
SRC_CONSTANT = 0
SRC_SINE = 1
SRC_SPLINE = 2
SRC_RAMP = 3
SRC_MULTISINE = 4
N_SRC_PAR = 8

#: the kinds whose forcing the exact method carries in its augmented state
EXACT_KINDS = (SRC_CONSTANT, SRC_SINE, SRC_MULTISINE, SRC_SPLINE)


def _params(*values) -> np.ndarray:
    par = np.zeros(N_SRC_PAR)
    par[: len(values)] = values
    return par


_EMPTY = np.zeros(0)

#: signal class -> ``(kind, parameters, table)`` (tables: offsets relative to the table)
_ENCODERS = {
    Constant: lambda s: (SRC_CONSTANT, _params(s.value), _EMPTY),
    Sine: lambda s: (SRC_SINE, _params(s.amplitude, s.omega, s.phase, s.offset), _EMPTY),
    Ramp: lambda s: (SRC_RAMP, _params(s.x0, s.v0, s.a0, s.t0), _EMPTY),
    MultiSine: lambda s: (
        SRC_MULTISINE, _params(0.0, len(s.components), 0.0, s.offset),
        np.array([[a, 2 * math.pi * f, p] for a, f, p in s.components]).ravel()),
    # breakpoints, then the spline's 4 x n coefficients (highest power first); the third
    # parameter, the breakpoints' mean rate [1/s], is where the lookup starts looking
    Recorded: lambda s: (
        SRC_SPLINE, _params(0.0, s.time.size - 1,
                            (s.time.size - 1) / float(s.time[-1] - s.time[0])),
        np.concatenate([s.time, s.coefficients.ravel()])),
}


def encode(signal: Signal):
    """``(kind, parameters, table)`` of ``signal``, the flat form the kernels read."""
    for cls in type(signal).__mro__:
        if cls in _ENCODERS:
            return _ENCODERS[cls](signal)
    raise InerterTypeError(f"the engine has no encoding for a {type(signal).__name__} signal.")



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


@njit(inline="always")
def _interval(table, off, n, tt, rate):
    """The interval of breakpoints ``table[off: off + n + 1]`` that holds ``tt`` (in
    ``[table[off], table[off + n]]``): the largest ``i < n`` with ``table[off + i] <= tt``,
    the very index a bisection finds.  The look starts where ``rate`` (breakpoints per
    second) puts it — on a uniform grid (a road, a record) the right interval or its
    neighbour, so the lookup is O(1) instead of a bisection over the whole record — and
    falls back to bisection when the guess is more than a few intervals off."""
    g = int((tt - table[off]) * rate) if rate > 0.0 else 0
    if g > n - 1:
        g = n - 1
    elif g < 0:
        g = 0
    for _ in range(4):
        if g < n - 1 and table[off + g + 1] <= tt:
            g += 1
        elif g > 0 and table[off + g] > tt:
            g -= 1
        else:
            return g
    lo = 0
    hi = n
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if table[off + mid] <= tt:
            lo = mid
        else:
            hi = mid
    return lo


@njit(inline="always")
def _spline_piece(table, off, n, lo):
    """The cubic's coefficients ``(c3, c2, c1, c0)`` on interval ``lo`` of the spline whose
    breakpoints are ``table[off: off + n + 1]`` (its ``4 x n`` coefficients follow them,
    highest power first)."""
    cb = off + n + 1
    return table[cb + lo], table[cb + n + lo], table[cb + 2 * n + lo], table[cb + 3 * n + lo]


@njit(linked=True)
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
    lo = _interval(table, off, n, tt, par[po + 2])
    d = tt - table[off + lo]
    c3, c2, c1, c0 = _spline_piece(table, off, n, lo)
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
