"""Shared set-up of the test suite.

- ``tests/`` is put on ``sys.path`` so that the shared closed-form oracles
  (:mod:`oracles`) import under plain ``pytest`` and ``python -m pytest`` alike, with any
  import mode;
- the independent reference solvers come from :mod:`inerter.testing` (importable, shared
  with ``benchmarks/``), exposed here as fixtures;
- on a cold numba cache, the Runge-Kutta kernel and the compiled laws' loop compile in
  another process while the first tests compile the exact kernel here (the suite's
  subprocesses, and this process later, load them from the shared cache): a cold suite
  spread over two cores, as ``inerter reproduce`` does.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)


_BACKGROUND = []


def pytest_sessionstart(session):
    from inerter.engine.warmup import compile_in_background

    _BACKGROUND.append(compile_in_background(["rk", "control"]))


def pytest_sessionfinish(session, exitstatus):
    from inerter.engine.warmup import finish_background

    for proc in _BACKGROUND:
        finish_background(proc)


@pytest.fixture(scope="session")
def scipy_reference():
    """The independent event-driven scipy solver (:mod:`inerter.testing.scipy_reference`)."""
    from inerter.testing import scipy_reference

    return scipy_reference
