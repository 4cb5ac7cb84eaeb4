"""Work that cannot succeed is refused before it starts, with the estimate and the way on.

- :func:`check_steps`: more integration steps than an hour's work (``INERTER_MAX_STEPS``).

- :func:`check_memory`: the bytes a run's results will take against what the machine
  has free (``/proc/meminfo``'s MemAvailable, else the physical memory), refused beyond
  :func:`memory_limit` — half of it, or ``INERTER_MEMORY_LIMIT_GB`` when set.
- :func:`check_nyquist`: a sine excitation above the output step's Nyquist rate would
  come back aliased (a wrong number that looks right); refused, naming the signal.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ._errors import InerterValueError

__all__ = ["OVERFLOW", "available_memory", "check_memory", "check_nyquist", "check_series",
           "check_steps", "gib", "memory_limit"]

#: a result beyond this magnitude (SI units) is an overflow, not a number: no physical
#: quantity of a mechanical network comes near it, and its square is within a float's range
OVERFLOW = 1e100

#: fraction of the free memory one command's results may take
MEMORY_FRACTION = 0.5
_SMALL = 1 << 26  # 64 MiB: allowed without reading the machine's free memory


def available_memory() -> int:
    """Bytes of memory free for this process (MemAvailable; the physical memory where the
    system does not say)."""
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):  # pragma: no cover - exotic platforms
        return 8 << 30


def memory_limit() -> int:
    """The most bytes one command's results may take: ``INERTER_MEMORY_LIMIT_GB`` [GiB]
    when set, else half the free memory."""
    env = os.environ.get("INERTER_MEMORY_LIMIT_GB")
    if env:
        try:
            value = float(env)
        except ValueError:
            raise InerterValueError(f"INERTER_MEMORY_LIMIT_GB must be a number of GiB, got "
                                    f"{env!r}.") from None
        if math.isfinite(value) and value > 0:
            return int(value * (1 << 30))
        raise InerterValueError(f"INERTER_MEMORY_LIMIT_GB must be > 0, got {env!r}.")
    return int(MEMORY_FRACTION * available_memory())


def gib(n_bytes: float) -> str:
    """``n_bytes`` as a short human figure (``"74.5 GiB"``, ``"12 MiB"``)."""
    if n_bytes >= 1 << 50:
        return f"{n_bytes / (1 << 30):.3g} GiB"
    if n_bytes >= 1 << 30:
        return f"{n_bytes / (1 << 30):.1f} GiB"
    return f"{n_bytes / (1 << 20):.0f} MiB"


def check_memory(n_bytes: float, what: str, remedy: str) -> None:
    """Refuse ``what`` when its estimated ``n_bytes`` exceed :func:`memory_limit`; the
    message gives the estimate, the limit and ``remedy`` (how to go further)."""
    if n_bytes < _SMALL and not os.environ.get("INERTER_MEMORY_LIMIT_GB"):
        return  # (what any machine has: no need to ask it)
    limit = memory_limit()
    if not n_bytes <= limit:
        raise InerterValueError(f"{what} would take about {gib(n_bytes)} of memory, more than "
                                f"the {gib(limit)} allowed here (half the free memory, or "
                                f"INERTER_MEMORY_LIMIT_GB): {remedy}.")


def check_series(duration: float, dt: float, what: str) -> None:
    """:func:`check_memory` for a signal of ``duration`` [s] sampled every ``dt`` [s] (its
    time and values, 16 bytes a sample)."""
    n = duration / dt + 1
    check_memory(16.0 * n, f"{what} of {duration:g} s at {dt:g} s ({n:.3g} samples)",
                 "use a shorter duration or a coarser step")


#: the most integration steps one call may take unless INERTER_MAX_STEPS says otherwise
#: (about an hour of one core for the exact kernel)
MAX_STEPS = 1e10


def check_steps(n_steps: float, what: str, remedy: str) -> None:
    """Refuse ``what`` when it needs more than ``INERTER_MAX_STEPS`` (default
    :data:`MAX_STEPS`) integration steps: it would run for hours without a word."""
    env = os.environ.get("INERTER_MAX_STEPS")
    try:
        limit = float(env) if env else MAX_STEPS
    except ValueError:
        raise InerterValueError(f"INERTER_MAX_STEPS must be a number, got {env!r}.") from None
    if not n_steps <= limit:
        raise InerterValueError(f"{what} needs {n_steps:.3g} integration steps, more than the "
                                f"{limit:.3g} one call may take (INERTER_MAX_STEPS): {remedy}.")


def trace_bytes(n_rows: int, sys, n_runs: int = 1) -> float:
    """Estimated bytes of ``n_runs`` runs' time series of ``n_rows`` samples: the kernel's
    trace, bounds and inputs, the element forces derived from them, and one copy on the
    way out (a table or a CSV)."""
    nf, ng, nh = sys.n_free, sys.n_groups, sys.n_hysteretic
    cols = (3 * nf + 2 * ng + 5 + nh + len(sys.friction) + len(sys.actuators) + nh + 1
            + len(sys.network.elements))
    return 2.0 * 8.0 * cols * float(n_rows) * float(n_runs)


def check_trace(n_out: float, dt: float, duration: float, sys, n_runs: int = 1) -> None:
    """:func:`check_memory` for a simulation's time series."""
    need = trace_bytes(n_out + 1, sys, n_runs)
    runs = f"{n_runs} runs of " if n_runs > 1 else ""
    check_memory(need, f"{runs}{duration:g} s at an output step of {dt:g} s "
                 f"({n_out + 1:.3g} samples)",
                 "use a coarser output step (dt, --dt-out), a shorter duration, or steady "
                 "metrics without a time series (steady_cycle, inerter sweep)")


def _sines(signal):
    """The frequencies [Hz] of a signal's sine components (none for other signals)."""
    from .excitation import MultiSine, Sine

    if isinstance(signal, Sine):
        return [signal.frequency]
    if isinstance(signal, MultiSine):
        return [float(c[1]) for c in signal.components]
    return []


def check_nyquist(network, dt: float, vary=None) -> None:
    """Refuse a sine excitation of ``network`` (or a ``vary`` frequency) at or above the
    Nyquist rate ``1/(2 dt)`` of the output step ``dt`` [s]."""
    nyquist = 0.5 / dt
    found = []
    for kind, table in (("node", network.prescribed), ("force", network.forces)):
        for name, sig in table.items():
            found += [(f"{kind} {name!r}", f) for f in _sines(sig)]
    for key, values in (vary or {}).items():
        if str(key).endswith(".frequency"):
            found.append((f"`vary[{key!r}]`", float(np.max(np.asarray(values, dtype=float)))))
    for where, f in found:
        if not f < nyquist:
            raise InerterValueError(
                f"{where} is driven at {f:g} Hz, at or above the Nyquist rate {nyquist:g} Hz "
                f"of the output step {dt:g} s: its response would be aliased; use an output "
                f"step below {0.5 / f:.3g} s (dt, --dt-out) or a lower frequency.")
