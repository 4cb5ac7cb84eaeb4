"""Shared set-up of the test suite.

- ``tests/`` is put on ``sys.path`` so that the shared closed-form oracles
  (:mod:`oracles`) import under plain ``pytest`` and ``python -m pytest`` alike, with any
  import mode;
- the independent reference solvers come from :mod:`inerter.testing` (importable, shared
  with ``benchmarks/``), exposed here as fixtures.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)


@pytest.fixture(scope="session")
def scipy_reference():
    """The independent event-driven scipy solver (:mod:`inerter.testing.scipy_reference`)."""
    from inerter.testing import scipy_reference

    return scipy_reference
