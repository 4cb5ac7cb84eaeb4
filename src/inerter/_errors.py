"""Exception classes of the package.

Every error raised for bad input is an :class:`InerterValueError` (a
:class:`ValueError`) or an :class:`InerterTypeError` (a :class:`TypeError`), with a
one-line message naming the argument and the value, so the command line can print it
as it is and exit with status 2.
"""
from __future__ import annotations

__all__ = ["InerterError", "InerterValueError", "InerterTypeError", "SimulationError"]


class InerterError(Exception):
    """Base class of the package's own exceptions."""


class InerterValueError(InerterError, ValueError):
    """A value is out of its domain: the message names the argument and the value."""


class InerterTypeError(InerterError, TypeError):
    """An argument has the wrong type or an unknown keyword was given."""


class SimulationError(InerterError, RuntimeError):
    """A single simulation run failed (in a batch, failures are status codes instead)."""
