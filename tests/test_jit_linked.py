"""``njit(linked=True)``: an inner kernel is IR its callers link in, compiled only if
Python calls it, and then with one of numba's two LLVM module pipelines.

The mark is the exact kernel's cold-start lever (issue 21): numba optimises every
library's module, its callees linked in, twice, so deep call chains were optimised
again at every level.  These tests pin down what the mark does and does not touch:
only marked libraries skip the second pipeline, a user's own numba function is compiled
exactly as numba does, a marked function computes the same bits as an unmarked copy of
it (called from Python and from another kernel), and it is cached and loaded like any
other.
"""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from inerter.engine import _jit

pytestmark = pytest.mark.skipif(not _jit.JIT_ENABLED, reason="no numba without the JIT")


def _pipelines_run(monkeypatch):
    """Count the module pipelines run per library name while the test compiles."""
    from numba.core import codegen

    runs = {}
    _current = {}  # the library being optimised
    make = codegen.CPUCodegen._module_pass_manager

    def counting(self, **kwargs):
        mpm, mpb = make(self, **kwargs)
        outer = _current.get("name")
        if outer is not None:
            runs.setdefault(outer, []).append(kwargs.get("cost", "full"))
        return mpm, mpb

    optimise = codegen.CPUCodeLibrary._optimize_final_module

    def tracking(self):
        _current["name"] = self.name
        try:
            return optimise(self)
        finally:
            _current.pop("name", None)

    monkeypatch.setattr(codegen.CPUCodegen, "_module_pass_manager", counting)
    monkeypatch.setattr(codegen.CPUCodeLibrary, "_optimize_final_module", tracking)
    return runs


def _kernels():
    import numba

    def body(x, out):
        acc = 0.0
        for i in range(x.shape[0]):
            acc = acc * 0.5 + np.sin(x[i]) * x[i]
            out[i] = acc
        return acc

    marked = _jit.njit(linked=True, cache=False)(body)
    plain = _jit.njit(cache=False)(body)
    users = numba.njit(cache=False)(body)

    @_jit.njit(cache=False)
    def caller(x, out):
        return 2.0 * marked(x, out)

    return marked, plain, users, caller


@pytest.mark.skipif(_jit._Compilers is None, reason="another numba: the mark is off")
def test_only_marked_libraries_skip_the_full_pipeline(monkeypatch):
    runs = _pipelines_run(monkeypatch)
    marked, plain, users, caller = _kernels()
    x = np.linspace(0.0, 3.0, 17)
    for f in (marked, plain, users, caller):
        f(x, np.empty_like(x))
    by_name = {}
    for f in (marked, plain, users, caller):
        lib = next(iter(f.overloads.values())).library
        by_name[f] = (lib.name, bool(getattr(lib, "_inerter_linked", False)))
    assert [flag for _, flag in by_name.values()] == [True, False, False, False]
    # (the libraries share the function's name: the marked one compiled first)
    name = by_name[marked][0]
    assert runs[name][0] == "cheap"
    assert runs[name].count("full") == 2  # the unmarked copy and the user's: both
    assert runs[by_name[caller][0]] == ["cheap", "full"]  # the entry as numba does it


@pytest.mark.skipif(not _jit._DEFERRED[0], reason="another numba: no deferred machine code")
def test_a_marked_kernel_has_no_machine_code_until_python_calls_it(monkeypatch):
    runs = _pipelines_run(monkeypatch)
    marked, plain, users, caller = _kernels()
    x = np.linspace(0.0, 3.0, 17)
    out = np.empty_like(x)
    got = caller(x, out)  # compiles the marked kernel as IR inside its caller
    lib = next(iter(marked.overloads.values())).library
    assert lib._inerter_ir and not getattr(lib, "_inerter_built", False)
    assert lib.name not in runs  # no module pipeline of its own
    # the caller's library holds the marked kernel's code, compiled with the caller's
    assert runs[next(iter(caller.overloads.values())).library.name] == ["cheap", "full"]
    first = out.tobytes()
    # Python calls it: now it gets its machine code (the cheap pipeline), same bits
    again = np.empty_like(x)
    assert 2.0 * marked(x, again) == got and again.tobytes() == first
    assert lib._inerter_built and runs[lib.name] == ["cheap"]
    assert marked(x, again) == got / 2.0  # (later calls: numba's own entry point)


@pytest.mark.skipif(not _jit._DEFERRED[0], reason="another numba: no deferred machine code")
def test_threads_calling_a_marked_kernel_first_at_once_get_one_build():
    from concurrent.futures import ThreadPoolExecutor

    marked, plain, *_ = _kernels()
    x = np.random.default_rng(5).normal(size=257)
    want = np.empty_like(x)
    expected = plain(x, want)
    outs = [np.empty_like(x) for _ in range(6)]
    with ThreadPoolExecutor(6) as pool:
        got = list(pool.map(lambda out: marked(x, out), outs))
    assert got == [expected] * 6 and all(o.tobytes() == want.tobytes() for o in outs)
    assert next(iter(marked.overloads.values())).library._inerter_built


@pytest.mark.skipif(not _jit._DEFERRED[0], reason="another numba: no deferred machine code")
def test_a_first_build_that_fails_is_tried_again_not_called_through_null(monkeypatch):
    from numba.core import codegen

    marked, plain, users, caller = _kernels()
    x = np.linspace(0.0, 3.0, 17)
    out = np.empty_like(x)
    got = caller(x, out)  # (the marked kernel: IR inside its caller, no build yet)
    optimise = codegen.CPUCodeLibrary._optimize_final_module

    def interrupted(self):
        raise KeyboardInterrupt("during the build")

    monkeypatch.setattr(codegen.CPUCodeLibrary, "_optimize_final_module", interrupted)
    with pytest.raises(KeyboardInterrupt):
        marked(x, np.empty_like(x))
    monkeypatch.setattr(codegen.CPUCodeLibrary, "_optimize_final_module", optimise)
    again = np.empty_like(x)
    # (built now; it used to call a null pointer)
    assert marked(x, again) == got / 2.0 and again.tobytes() == out.tobytes()


def test_marked_kernels_calling_each_other_recursively():
    @_jit.njit(linked=True, cache=False)
    def even(n):
        if n == 0:
            return True
        return odd(n - 1)

    @_jit.njit(linked=True, cache=False)
    def odd(n):
        if n == 0:
            return False
        return even(n - 1)

    @_jit.njit(cache=False)
    def outer(n):
        return even(n)

    assert (outer(10), outer(7), even(4), odd(4)) == (True, False, True, False)


def test_a_marked_kernel_with_an_explicit_signature_is_callable_from_python():
    f = _jit.njit("float64(float64)", linked=True, cache=False)(lambda x: 3.0 * x)
    assert f(2.0) == 6.0


def test_a_marked_kernel_computes_the_same_bits():
    marked, plain, users, caller = _kernels()
    x = np.random.default_rng(3).normal(size=1001)
    outs = []
    for f in (marked, plain, users):
        out = np.empty_like(x)
        outs.append((f(x, out), out.tobytes()))
    assert outs[0] == outs[1] == outs[2]
    out = np.empty_like(x)
    assert caller(x, out) == 2.0 * outs[0][0] and out.tobytes() == outs[0][1]


def test_a_marked_kernel_is_cached_and_loaded(tmp_path):
    (tmp_path / "marked_mod.py").write_text(textwrap.dedent("""\
        from inerter.engine._jit import njit

        @njit(linked=True)
        def inner(x):
            return x * x + 1.0

        @njit
        def outer(x):
            return inner(x) - 1.0

        @njit
        def later(x):
            return inner(x) + 1.0
    """))
    # the first process compiles outer (and inner inside it, not called from Python);
    # the second loads both, and a new caller links the cached inner; the third loads all
    first = ("import marked_mod as m; print(m.outer(3.0), "
             "len(m.outer.stats.cache_hits), len(m.inner.stats.cache_hits))")
    then = ("import marked_mod as m; print(m.outer(3.0), m.later(3.0), m.inner(2.0), "
            "len(m.outer.stats.cache_hits), len(m.later.stats.cache_hits), "
            "len(m.inner.stats.cache_hits))")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")]))
    runs = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                           text=True, check=True).stdout.split()
            for code in (first, then, then)]
    assert runs[0] == ["9.0", "0", "0"]  # compiled
    assert runs[1] == ["9.0", "11.0", "5.0", "1", "0", "1"]  # later: compiled on inner's IR
    assert runs[2] == ["9.0", "11.0", "5.0", "1", "1", "1"]  # all from the cache


@pytest.mark.skipif(_jit._Compilers is None, reason="another numba: the mark is off")
def test_a_parallel_kernels_loop_body_is_marked_only_where_asked(monkeypatch):
    import numba

    runs = _pipelines_run(monkeypatch)

    def body(x, out):
        for i in numba.prange(x.shape[0]):
            out[i] = np.sin(x[i]) * x[i]

    marked = _jit.njit(parallel=True, linked="body", cache=False)(body)
    users = numba.njit(parallel=True, cache=False)(body)
    x = np.linspace(0.0, 3.0, 64)
    seen, outs = [], []
    for f in (marked, users):
        before = set(runs)
        out = np.empty_like(x)
        f(x, out)
        outs.append(out.tobytes())
        seen.append({k: v for k, v in runs.items() if k not in before or k ==
                     "parallelgufuncwrapper"})
        runs.pop("parallelgufuncwrapper", None)
        lib = next(iter(f.overloads.values())).library
        assert not getattr(lib, "_inerter_linked", False)
    assert outs[0] == outs[1]
    marked_runs, users_runs = seen
    # the marked kernel's body and numba's wrappers around it are IR its own module links
    # in: no module pipeline and no machine code of their own
    assert not [k for k in marked_runs if k.startswith("__numba_parfor_gufunc_")]
    assert "parallelgufuncwrapper" not in marked_runs
    assert not [k for k in marked_runs if "_GufuncWrapper" in k]
    launchers = [x for x in next(iter(marked.overloads.values())).library._linking_libraries
                 if x.name == "parallelgufuncwrapper"]
    assert launchers and all(getattr(x, "_inerter_ir", False) for x in launchers)
    kernel = marked_runs[next(iter(marked.overloads.values())).library.name]
    assert kernel and kernel.count("full") == kernel.count("cheap")  # itself: as numba
    bodies = [k for k in users_runs if k.startswith("__numba_parfor_gufunc_")]
    assert bodies and all(users_runs[k] == ["cheap", "full"] for k in bodies)
    assert users_runs["parallelgufuncwrapper"] == ["cheap", "full"]
