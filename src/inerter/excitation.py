"""Excitation signals: prescribed displacements and applied forces.

Every signal is a frozen, self-checking dataclass with

* ``evaluate(t)`` → ``(x, v, a)`` arrays: value and its first two time derivatives
  (for a force signal only ``x`` is used);
* ``_kernel()`` → ``(kind, params, table)``, the flat form the compiled engine reads.

Units: a displacement signal is in m (so ``v`` in m/s, ``a`` in m/s²); a force signal
in N.

Examples
--------
>>> s = Sine(amplitude=0.02, frequency=1.0)
>>> x, v, a = s.evaluate(0.25)
>>> round(float(x), 6), round(float(v), 6)
(0.02, 0.0)
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from ._errors import InerterValueError
from .engine import _kernels as _k

__all__ = ["Signal", "Constant", "Sine", "Ramp", "MultiSine", "Recorded"]


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise InerterValueError(f"`{name}` must be finite, got {value!r}.")
    return value


class Signal:
    """Abstract base of all excitation signals."""

    def evaluate(self, t):  # pragma: no cover - abstract
        raise NotImplementedError

    def _kernel(self):  # pragma: no cover - abstract
        raise NotImplementedError

    def _vectorised(self, t):
        kind, par, table = self._kernel()
        t = np.asarray(t, dtype=float)
        flat = t.ravel()
        out = np.empty((3, flat.size))
        for n, tt in enumerate(flat):
            out[:, n] = _k.source_eval(kind, par, table, float(tt))
        return tuple(o.reshape(t.shape) for o in out)


def _params(*values) -> np.ndarray:
    par = np.zeros(_k.N_SRC_PAR)
    par[: len(values)] = values
    return par


_EMPTY = np.zeros(0)


@dataclass(frozen=True)
class Constant(Signal):
    """A constant value (a fixed offset of a driven node, or a constant force)."""

    value: float = 0.0

    def __post_init__(self):
        _finite("value", self.value)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        return np.full(t.shape, float(self.value)), np.zeros(t.shape), np.zeros(t.shape)

    def _kernel(self):
        return _k.SRC_CONSTANT, _params(self.value), _EMPTY


@dataclass(frozen=True)
class Sine(Signal):
    """``x(t) = offset + amplitude·sin(2π·frequency·t + phase)``.

    Parameters
    ----------
    amplitude : float
        Amplitude [m or N], > 0.
    frequency : float
        Frequency [Hz], > 0.
    phase : float
        Phase at t = 0 [rad].
    offset : float
        Mean value [m or N].
    """

    amplitude: float
    frequency: float
    phase: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        for name in ("amplitude", "frequency", "phase", "offset"):
            _finite(name, getattr(self, name))
        if self.amplitude <= 0:
            raise InerterValueError(f"`amplitude` must be positive, got {self.amplitude!r}.")
        if self.frequency <= 0:
            raise InerterValueError(f"`frequency` must be positive, got {self.frequency!r}.")

    @property
    def omega(self) -> float:
        """Circular frequency [rad/s]."""
        return 2.0 * math.pi * self.frequency

    @property
    def period(self) -> float:
        """Period [s]."""
        return 1.0 / self.frequency

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        arg = self.omega * t + self.phase
        a, w = self.amplitude, self.omega
        return self.offset + a * np.sin(arg), a * w * np.cos(arg), -a * w * w * np.sin(arg)

    def _kernel(self):
        return _k.SRC_SINE, _params(self.amplitude, self.omega, self.phase, self.offset), _EMPTY


@dataclass(frozen=True)
class Ramp(Signal):
    """Held at ``x0`` until ``t0``, then ``x0 + v0·(t−t0) + a0·(t−t0)²/2``."""

    x0: float = 0.0
    v0: float = 0.0
    a0: float = 0.0
    t0: float = 0.0

    def __post_init__(self):
        for name in ("x0", "v0", "a0", "t0"):
            _finite(name, getattr(self, name))

    def evaluate(self, t):
        return self._vectorised(t)

    def _kernel(self):
        return _k.SRC_RAMP, _params(self.x0, self.v0, self.a0, self.t0), _EMPTY


@dataclass(frozen=True)
class MultiSine(Signal):
    """A sum of sines ``offset + Σ A_k sin(2π f_k t + φ_k)``.

    ``components`` is a sequence of ``(amplitude, frequency_Hz, phase_rad)``.
    """

    components: tuple
    offset: float = 0.0

    def __post_init__(self):
        comps = tuple(tuple(float(v) for v in c) for c in self.components)
        if not comps:
            raise InerterValueError("`components` must not be empty.")
        for c in comps:
            if len(c) != 3 or not all(math.isfinite(v) for v in c) or c[1] <= 0:
                raise InerterValueError(
                    f"each of `components` must be (amplitude, frequency>0, phase), got {c!r}."
                )
        object.__setattr__(self, "components", comps)
        _finite("offset", self.offset)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        x = np.full(t.shape, float(self.offset))
        v = np.zeros(t.shape)
        a = np.zeros(t.shape)
        for amp, f, ph in self.components:
            w = 2 * math.pi * f
            arg = w * t + ph
            x = x + amp * np.sin(arg)
            v = v + amp * w * np.cos(arg)
            a = a - amp * w * w * np.sin(arg)
        return x, v, a

    def _kernel(self):
        table = np.array([[a, 2 * math.pi * f, p] for a, f, p in self.components]).ravel()
        return _k.SRC_MULTISINE, _params(0.0, len(self.components), 0.0, self.offset), table


@dataclass(frozen=True)
class Recorded(Signal):
    """A recorded signal, interpolated by a C²-continuous cubic spline.

    Velocity and acceleration are the spline's derivatives, so a noisy record should
    be smoothed first.  Before the first and after the last sample the value is held
    (velocity and acceleration zero).

    Parameters
    ----------
    time : array_like
        Sample times [s], strictly increasing, at least 4 samples.
    values : array_like
        Samples [m or N], finite.
    """

    time: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)

    def __post_init__(self):
        t = np.asarray(self.time, dtype=float).ravel()
        x = np.asarray(self.values, dtype=float).ravel()
        if t.size != x.size:
            raise InerterValueError(
                f"`time` and `values` must have the same length, got {t.size} and {x.size}."
            )
        if t.size < 4:
            raise InerterValueError(f"a recorded signal needs at least 4 samples, got {t.size}.")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x))):
            raise InerterValueError("`time` and `values` must be finite.")
        if np.any(np.diff(t) <= 0):
            k = int(np.argmax(np.diff(t) <= 0)) + 1
            raise InerterValueError(f"`time` must be strictly increasing (sample {k}).")
        object.__setattr__(self, "time", t)
        object.__setattr__(self, "values", x)

    @property
    def start(self) -> float:
        return float(self.time[0])

    @property
    def end(self) -> float:
        return float(self.time[-1])

    def evaluate(self, t):
        return self._vectorised(t)

    def _kernel(self):
        sp = CubicSpline(self.time, self.values, bc_type="not-a-knot")
        n = self.time.size - 1
        table = np.concatenate([self.time, np.ascontiguousarray(sp.c).ravel()])
        return _k.SRC_SPLINE, _params(0.0, n), table
