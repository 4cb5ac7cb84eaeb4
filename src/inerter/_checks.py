"""Argument checks shared by the parameter classes (one-line errors naming the argument)."""
from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._errors import InerterTypeError, InerterValueError


def fmt(value: Any) -> str:
    """Format a value for an error message (floats as Python floats)."""
    if isinstance(value, Real) and not isinstance(value, bool):
        return repr(float(value))
    return repr(value)


def real(name: str, value: Any) -> float:
    """``value`` as a finite float, or an error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise InerterTypeError(f"`{name}` must be a real number, got {value!r}.")
    out = float(value)
    if not math.isfinite(out):
        raise InerterValueError(f"`{name}` must be finite, got {fmt(value)}.")
    return out


def positive(name: str, value: Any) -> float:
    """``value`` as a positive finite float, or an error naming ``name``."""
    out = real(name, value)
    if not out > 0.0:
        raise InerterValueError(f"`{name}` must be positive, got {fmt(value)}.")
    return out


def result(out: NDArray[np.float64]) -> float | NDArray[np.float64]:
    """A Python float for a 0-d result, the array otherwise."""
    return float(out) if out.ndim == 0 else out
