"""Inlining ``inline="always"`` functions in linear time (``_jit._share_inlined_scopes``).

numba copies an inlined callee's IR block by block, each copy taking the function's
whole scope (every variable) along, so the copies grew as blocks times variables; the
exact kernel's inlined loop spent about 8.5 s of its first compile there.  The blocks
of one inlining now share one copy of the scope.  The oracle: the compiled module is
the same text, byte for byte, with and without that, while the variables copied fall
from quadratic to linear in the callee's size.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

from inerter.engine import _jit

pytestmark = pytest.mark.skipif(not _jit.JIT_ENABLED, reason="no numba without the JIT")

_PROGRAM = textwrap.dedent("""
    import copy, json, sys
    import numba
    import inerter.engine._jit  # (installs the shared scopes)
    from numba.core import inline_closurecall as ic, ir

    if sys.argv[1] == "numba":  # numba's own copies
        ic.copy = copy
        ic.InlineWorker.inline_ir = ic.InlineWorker.inline_ir._inerter_original
    copies = [0]
    var_copy = ir.Var.__deepcopy__

    def counted(self, memo):
        copies[0] += 1
        return var_copy(self, memo)

    ir.Var.__deepcopy__ = counted
    n = int(sys.argv[2])
    body = ["def helper(x):", "    a = x * 1.0"]
    for k in range(n):  # one block and a few variables per line
        body += [f"    b{k} = a * {1 + k / n!r} + 1.0",
                 f"    if b{k} > {k % 7!r}:", f"        a = b{k} - 1.0",
                 "    else:", f"        a = b{k} * 0.5"]
    body += ["    return a"]
    space = {}
    exec("\\n".join(body), space)
    helper = numba.njit(inline="always")(space["helper"])

    @numba.njit
    def outer(x):
        return helper(x) + helper(x + 1.0)

    value = outer(0.25)
    (cres,) = outer.overloads.values()
    print(json.dumps({"value": value, "copies": copies[0],
                      "llvm": cres.library.get_llvm_str()}))
""")


def _compile(tmp_path, how, n):
    script = tmp_path / "inline_program.py"
    script.write_text(_PROGRAM)
    env = dict(os.environ, PYTHONHASHSEED="0", NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    run = subprocess.run([sys.executable, str(script), how, str(n)], env=env,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    return json.loads(run.stdout.splitlines()[-1])


def test_an_inlined_function_compiles_to_the_same_module_with_variables_copied_linearly(
        tmp_path):
    """The same LLVM text and value as numba's own inlining; the variables it copies
    grow about linearly with the callee's size where numba's grow quadratically."""
    ours = {n: _compile(tmp_path, "shared", n) for n in (8, 16)}
    numba_own = {n: _compile(tmp_path, "numba", n) for n in (8, 16)}
    for n in (8, 16):
        assert ours[n]["llvm"] == numba_own[n]["llvm"]
        assert ours[n]["value"] == numba_own[n]["value"]
    # twice the callee: numba's copies about four times, ours about twice
    assert numba_own[16]["copies"] / numba_own[8]["copies"] > 3.0
    assert ours[16]["copies"] / ours[8]["copies"] < 2.6
    assert ours[16]["copies"] * 5 < numba_own[16]["copies"]


def test_the_shared_scopes_are_installed_once():
    from numba.core import inline_closurecall as ic

    assert getattr(ic.InlineWorker.inline_ir, "_inerter_original", None) is not None
    before = ic.InlineWorker.inline_ir
    _jit._share_inlined_scopes()  # (a second call, as a reload would: nothing changes)
    assert ic.InlineWorker.inline_ir is before
    assert type(ic.copy).__name__ == "SharedScopes"
