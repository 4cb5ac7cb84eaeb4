"""The simulation engine: compile a network, integrate it with exact stick-slip.

Public entry points (also re-exported from :mod:`inerter`): :func:`simulate`,
:func:`simulate_batch`, :func:`compile_network`, :class:`SimulationResult`.
"""
from __future__ import annotations

__all__ = [
    "CompiledSystem",
    "Controller",
    "Measurement",
    "METHODS",
    "STATUS_MESSAGES",
    "SimulationResult",
    "compile_network",
    "simulate",
    "simulate_batch",
]


def __getattr__(name):  # lazy, so that the kernels can be imported without a cycle
    if name in ("CompiledSystem", "compile_network"):
        from . import compile as _c

        return getattr(_c, name)
    if name in __all__:
        from . import core as _core

        return getattr(_core, name)
    raise AttributeError(name)
