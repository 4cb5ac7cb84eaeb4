"""The docstring examples run (numpydoc ``>>>`` blocks of every public module)."""
from __future__ import annotations

import doctest
import importlib
import re
from pathlib import Path

import pytest

MODULES = [
    "inerter.excitation", "inerter.network", "inerter.engine.core", "inerter.fluid",
    "inerter.coil", "inerter.device", "inerter.systems", "inerter.engine.solvers",
    "inerter.engine.results", "inerter.engine.control", "inerter.engine.packing",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    mod = importlib.import_module(name)
    res = doctest.testmod(mod, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert res.failed == 0


def test_public_api_is_explicit():
    import inerter

    for name in inerter.__all__:
        assert hasattr(inerter, name), name


@pytest.mark.slow
def test_readme_python_examples_run_as_written(tmp_path, monkeypatch):
    """Every ```python block of the README, in order and in one namespace (as a reader
    pastes them), from an empty folder."""
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) >= 4
    monkeypatch.chdir(tmp_path)
    ns: dict = {}
    for k, code in enumerate(blocks):
        exec(compile(code, f"README block {k}", "exec"), ns)
    assert (tmp_path / "rig.csv").exists()
    assert ns["out"].n_runs == 100_000 and not ns["out"].failed.any()
    assert set(ns["r"].controller_log) == {"time_s", "body_velocity_m_s"}
