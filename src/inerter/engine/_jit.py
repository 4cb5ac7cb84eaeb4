"""The numba switch.

Set the environment variable ``INERTER_NO_JIT=1`` (or numba's own
``NUMBA_DISABLE_JIT=1``) before importing :mod:`inerter` to run every kernel as plain
Python: slow, but steppable in a debugger and visible to coverage. The compiled and the
plain paths run the very same source.
"""
from __future__ import annotations

import os

__all__ = ["JIT_ENABLED", "njit", "prange"]

JIT_ENABLED = os.environ.get("INERTER_NO_JIT", "0") in ("", "0") and os.environ.get(
    "NUMBA_DISABLE_JIT", "0"
) in ("", "0")

if JIT_ENABLED:
    import numba as _numba

    prange = _numba.prange

    def njit(*args, **kwargs):
        """``numba.njit`` with ``cache=True`` and ``fastmath`` off (events need IEEE)."""
        kwargs.setdefault("cache", True)
        return _numba.njit(*args, **kwargs)

else:  # pragma: no cover - exercised in a subprocess test
    prange = range

    def njit(*args, **kwargs):
        """Identity decorator: the kernels run as plain Python."""
        if len(args) == 1 and callable(args[0]) and not kwargs:
            return args[0]

        def wrap(f):
            return f

        return wrap
