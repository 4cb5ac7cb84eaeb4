"""The simulation engine: compile a mechanical network, integrate it with exact stick-slip.

Public entry points (also re-exported from :mod:`inerter`): :func:`simulate`,
:func:`simulate_batch`, :func:`steady_cycle`, :func:`compile_network`, the solvers
:class:`Exact` and :class:`RungeKutta`, the results :class:`SimulationResult` and
:class:`SteadyCycleResult` and the per-run :class:`Status`.

Map of the package (each layer imports only the layers below it)
-----------------------------------------------------------------
Python side, top to bottom:

- ``core``: the entry points; each packs, picks a solver, runs, wraps the result.
- ``control``: :class:`Controller`, :class:`Measurement` (with the run's ``memory`` and
  ``record``), how a command reaches a run, the sample segments.
- ``solvers``: :class:`Solver`, :class:`Exact`, :class:`RungeKutta`, the names
  ``"auto"``, ``"exact"``, ``"dop853"``, ``"rk4"``; each solver's single-run stepper and
  batch call into its kernels.
- ``packing``: :func:`pack`, the one path from single runs, sequences of networks and
  ``vary`` to the kernels' per-run arrays; initial states and modes.
- ``results``: :class:`SimulationResult`, :class:`SteadyCycleResult`, :class:`Status`.
- ``compile``: :class:`CompiledSystem` and :func:`compile_network` (the network's
  element stamps assembled into the structural matrices, the friction groups, the
  probes), cached on content without writing into the network.

Compiled kernels (numba, ``cache=True``; ``INERTER_NO_JIT=1`` runs them as Python):

- ``_layout``: status codes, matrix indices, the packed header, ``pack``/``unpack``,
  the output :class:`~._layout.Trace`.
- ``_sources``: the signal encoding (one encoder per excitation class) and evaluation.
- ``_linalg``: small dense linear algebra (inverse, balancing, batched ``expm``).
- ``_coulomb``: the one stick/slip rule (the Coulomb box-LCP at an event) both methods
  use.
- ``_rk/step.py``, ``_rk/run.py``: the Runge-Kutta step with event location, single
  runs and batches.
- ``_exact/layout.py`` (augmented state, :class:`Workspace`), ``slots.py`` (per mode:
  rows, propagators, quadratic forms), ``taylor.py`` (the flow inside a step: Taylor
  polynomial, roots, peaks), ``run.py`` (events, single runs, batches) and ``lanes.py``
  (the vectorised batch kernel of ``steady_cycle`` and sweeps).

How to add an element kind
--------------------------
1. :mod:`inerter.network`: its dataclass and ``Network.add_...``.
2. ``compile``: its entry in ``_FIELD`` (the parameter and the matrix it enters, M, C
   or K; ``_stamps`` then assembles it and ``vary`` can set it per run).
3. ``results.finish``: its force from the trace.
A kind with its own state or its own nonsmooth law adds that law to ``_coulomb`` (the
mode rule) and its rows to ``_exact/slots.py`` and ``_rk/step.py``; everything else
(packing, batches, sweeps) follows from the packed arrays.
"""
from __future__ import annotations

__all__ = [
    "STATUS_MESSAGES",
    "CompiledSystem",
    "Controller",
    "Exact",
    "Measurement",
    "RungeKutta",
    "SimulationResult",
    "Solver",
    "Status",
    "SteadyCycleResult",
    "compile_network",
    "simulate",
    "simulate_batch",
    "steady_cycle",
]


def __getattr__(name):  # lazy, so that the kernels can be imported without a cycle
    if name in ("CompiledSystem", "compile_network"):
        from . import compile as _c

        return getattr(_c, name)
    if name in __all__:
        from . import core as _core

        return getattr(_core, name)
    raise AttributeError(name)
