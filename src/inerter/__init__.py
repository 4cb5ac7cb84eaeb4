"""inerter — design, simulate, identify and control semi-active (MR) inerters.

The public API in one place::

    from inerter import Network, Sine, simulate          # any mechanical network
    from inerter import PROTOTYPE, SAIModel, RigSetup, run_rig   # the paper's device and rig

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
