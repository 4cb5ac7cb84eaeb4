"""The docstring examples run (numpydoc ``>>>`` blocks of every public module)."""
from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "inerter.excitation", "inerter.network", "inerter.engine.core", "inerter.fluid",
    "inerter.coil", "inerter.device", "inerter.systems",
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
