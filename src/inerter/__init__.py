"""inerter — design, simulate, identify and control semi-active (MR) inerters.

The public API in one place
---------------------------
Everything below is importable from ``inerter`` itself::

    from inerter import Network, Sine, simulate          # any mechanical network
    from inerter import PROTOTYPE, SAIModel, RigSetup, run_rig   # the paper's device and rig

- Networks: :class:`Network` (nodes, springs, dampers, inerters, friction/MR elements,
  force elements, hysteretic elements ``add_hysteretic`` — Bouc–Wen, Spencer, Dahl,
  LuGre — and backlash ``add_backlash``, driven nodes; the names-and-units table is in
  :mod:`inerter.network`),
  ``GROUND``; sources :class:`Constant`, :class:`Sine`, :class:`MultiSine`,
  :class:`Ramp`, :class:`Recorded`.
- Engine: :func:`simulate` (one run, optionally with a controller),
  :func:`simulate_batch` (many runs of one structure, optionally each under its own
  compiled control law), :func:`steady_cycle` (steady-state
  measures of many runs, ``vary``), :func:`compile_network`; solvers :class:`Exact`,
  :class:`RungeKutta`; results :class:`SimulationResult`, :class:`SteadyCycleResult`,
  :class:`Status`; :class:`Measurement` (what a controller sees).
- The device: :class:`SAIDevice` and :data:`PROTOTYPE` (geometry, fluid, coil → b,
  c_vis, F_MR(I)), fluids :class:`CarlsonFluid`, :class:`TabulatedFluid`,
  :data:`MRF_132DG`, :class:`Coil`.
- The rig: :class:`SAIModel` (with ``mr=`` a pre-yield MR law and ``backlash=`` a play),
  :class:`RigSetup`, :func:`rig_network`,
  :func:`sai_network`, :func:`run_rig`, :class:`RigResult`.
- Errors: :class:`InerterError` and its :class:`InerterValueError`,
  :class:`InerterTypeError`, :class:`SimulationError`.

The systems and workflows are in their modules: :mod:`inerter.systems` (tracking,
isolator), :mod:`inerter.controllers`, :mod:`inerter.identify`, :mod:`inerter.ride`
(``run_ride``, and ``run_rides`` batched), :mod:`inerter.structures` (``run_frame``,
``run_frames``), :mod:`inerter.comfort`, :mod:`inerter.analysis`, :mod:`inerter.sweep`
(``SweepSpec(system=...)``, ``run_sweep``; each system's options and metrics in
:mod:`inerter.sweep_systems`), :mod:`inerter.report`, :mod:`inerter.io`, :mod:`inerter.samples` (the sample data shipped
with the package: ``sample_path``, ``copy_samples``); the independent reference
solvers in :mod:`inerter.testing`.  The command line (``inerter --help``) is a thin layer
over these.

Set ``INERTER_NO_JIT=1`` before importing to run the engine without numba.
"""
from __future__ import annotations

from ._errors import InerterError, InerterTypeError, InerterValueError, SimulationError
from .excitation import Constant, MultiSine, Ramp, Recorded, Sine
from .network import GROUND, Network
from .engine.compile import CompiledSystem, compile_network
from .engine.core import (Exact, Measurement, RungeKutta, SimulationResult, Status,
                          SteadyCycleResult, simulate, simulate_batch, steady_cycle)
from .fluid import MRF_132DG, CarlsonFluid, TabulatedFluid
from .coil import Coil
from .device import PROTOTYPE, SAIDevice
from .systems import RigResult, RigSetup, SAIModel, rig_network, run_rig, sai_network

__version__ = "0.1.0"

__all__ = [
    "GROUND", "CarlsonFluid", "Coil", "CompiledSystem", "Constant", "InerterError",
    "InerterTypeError", "InerterValueError", "MRF_132DG", "Measurement", "MultiSine",
    "Network", "PROTOTYPE", "Ramp", "Recorded", "RigResult", "RigSetup", "SAIDevice",
    "SAIModel", "SimulationError", "SimulationResult", "Sine", "TabulatedFluid",
    "compile_network", "rig_network", "run_rig", "sai_network", "simulate", "simulate_batch",
    "steady_cycle", "Exact", "RungeKutta", "Status", "SteadyCycleResult",
]
