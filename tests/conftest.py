"""Shared set-up of the test suite.

- ``tests/`` is put on ``sys.path`` so that the shared closed-form oracles
  (:mod:`oracles`) import under plain ``pytest`` and ``python -m pytest`` alike, with any
  import mode;
- the independent reference solvers come from :mod:`inerter.testing` (importable, shared
  with ``benchmarks/``), exposed here as fixtures;
- on a cold numba cache the engine's kernels compile once, over two cores, before the
  tests need them (:func:`pytest_sessionstart`); the suite's workers (pytest-xdist) and
  subprocesses load them from the shared cache.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

_HERE = str(Path(__file__).resolve().parent)
if _HERE not in sys.path:
    sys.path.insert(0, _HERE)


_BACKGROUND = []


#: the engine's kernels in two groups of about equal compile time (the lanes and the
#: exact batch reuse the exact kernel's chain, compiled in the same process)
_GROUPS = (["exact", "lanes", "exact-batch"], ["rk", "batch", "models"])


def pytest_sessionstart(session):
    """On a cold cache, compile the engine once, over two cores, before the tests need it.

    Under pytest-xdist (the suite's default, ``-n auto``) the controller compiles both
    groups side by side and waits, so that the workers load every kernel from the cache
    instead of each compiling the same ones; in a single process the second group
    compiles in another process while the first tests compile the first here.
    """
    from inerter.engine.warmup import compile_in_background, finish_background

    cfg = session.config
    if hasattr(cfg, "workerinput"):  # a worker: the controller has compiled
        return
    if getattr(cfg.option, "numprocesses", None):
        procs = [compile_in_background(g) for g in _GROUPS]
        if any(procs):
            tr = cfg.pluginmanager.get_plugin("terminalreporter")
            if tr is not None:
                tr.write_line("compiling the simulation engine once, over two cores, before "
                              "the tests (about 2 minutes on a 2-core machine); later "
                              "runs load it")
        for proc in procs:
            finish_background(proc, timeout=900.0)
        return
    _BACKGROUND.append(compile_in_background(_GROUPS[1]))


def pytest_sessionfinish(session, exitstatus):
    from inerter.engine.warmup import finish_background

    for proc in _BACKGROUND:
        finish_background(proc)


@pytest.fixture(scope="session")
def scipy_reference():
    """The independent event-driven scipy solver (:mod:`inerter.testing.scipy_reference`)."""
    from inerter.testing import scipy_reference

    return scipy_reference


@pytest.fixture
def dask_scheduler():
    """The address of a two-worker Dask LocalCluster (one thread each, separate
    processes), closed after the test; skipped where dask.distributed is missing."""
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=":0")
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()
