"""The cold start's machinery (issue 21): knowing whether a kernel is compiled, and
compiling a later one in another process."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest


def test_a_fresh_cache_is_cold_and_a_background_compile_fills_it(tmp_path):
    """With the MR-damper models' kernel (6 s to compile, where the Runge-Kutta kernel
    the report compiles this way takes 40-50 s: the same machinery; the suite's own
    warm-up compiles that one so on every fresh checkout)."""
    code = (
        "from inerter.engine._jit import cache_is_warm\n"
        "from inerter.engine.warmup import compile_in_background, finish_background\n"
        "print(cache_is_warm('models'), cache_is_warm('exact'))\n"
        "p = compile_in_background(['models'])\n"
        "finish_background(p, timeout=600)\n"
        "print(p is not None, p.returncode, cache_is_warm('models'), cache_is_warm('exact'))\n"
        "print(compile_in_background(['models']) is None)\n"
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.split("\n")
    assert lines[0] == "False False"  # nothing compiled yet
    assert lines[1] == "True 0 True False"  # the other process compiled that kernel only
    assert lines[2] == "True"  # nothing left to do


def test_warm_up_runs_every_kernel():
    """Every kernel the CLI and the suite's warm-up name has its tiny run (a name
    without one used to be skipped in silence, leaving that kernel to each worker)."""
    from inerter.engine._jit import KERNELS
    from inerter.engine.warmup import warm_up

    warm_up(list(KERNELS))
    with pytest.raises(ValueError, match="unknown kernel 'nope'; the kernels: exact, rk"):
        warm_up(["nope"])


def test_compile_progress_counts_the_seconds_of_a_compilation_and_ends_its_line():
    import io
    import time

    from inerter.engine import _jit
    from inerter.engine.warmup import compile_progress

    if not _jit.JIT_ENABLED:
        pytest.skip("no numba without the JIT")
    from numba.core import event

    def compiling(seconds):  # (numba's own event, as a dispatcher's compile sends it)
        with event.trigger_event("numba:compile", data={"dispatcher": None, "args": ()}):
            time.sleep(seconds)

    stream = io.StringIO()
    with compile_progress(stream, "compiling", tick=0.2):
        compiling(0.6)
        time.sleep(0.4)  # (idle: the line ends)
        compiling(0.05)  # (shorter than a tick: shows nothing)
        time.sleep(0.4)
    text = stream.getvalue()
    assert text.startswith("\rcompiling ... 0 s") and text.endswith(" s, done\n")
    assert text.count("\n") == 1 and text.count("\r") >= 2  # one line, updated
    quiet = io.StringIO()
    with compile_progress(quiet, "compiling"):  # nothing compiles: nothing shown
        time.sleep(0.3)
    assert quiet.getvalue() == ""
