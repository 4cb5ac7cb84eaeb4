"""Compiling the engine's kernels ahead of need: a first run spread over the cores.

numba compiles a kernel the first time it runs and caches it (``cache=True``).  A command
that will need several kernels (``inerter reproduce``: the exact one, then the
Runge-Kutta one) can start compiling the later ones in another process while it compiles
the first itself; the other process writes numba's shared cache, and this one loads
from it when it gets there.
"""
from __future__ import annotations

import contextlib

from ._jit import JIT_ENABLED, cache_is_warm

__all__ = ["compile_in_background", "compile_progress", "finish_background", "warm_up"]


def warm_up(kernels=("rk",)) -> None:
    """Compile (or load) each of ``kernels`` (names of :data:`~._jit.KERNELS`) by running
    a tiny network through it."""
    from ..network import Network
    from .core import simulate

    net = Network()
    net.add_node("m", mass=1.0)
    net.add_spring("k", "m", "ground", 100.0)
    net.add_friction("f", "m", "ground", 0.1)
    for kernel in kernels:
        if kernel == "exact":
            simulate(net, duration=0.01, x0={"m": 0.01}, solver="exact")
        elif kernel == "rk":
            simulate(net, duration=0.01, x0={"m": 0.01}, solver="dop853")
        elif kernel == "exact-control":  # the compiled laws' loop on the exact kernel
            from ..controllers import Skyhook

            simulate(net, duration=0.01, x0={"m": 0.01}, solver="exact",
                     controller=Skyhook(ends=("m", "ground"), mr_element="f"))
        elif kernel == "control":  # the compiled laws' loop on the Runge-Kutta kernel
            from ..controllers import Skyhook

            simulate(net, duration=0.01, x0={"m": 0.01}, solver="dop853",
                     controller=Skyhook(ends=("m", "ground"), mr_element="f"))
        elif kernel in ("batch", "exact-batch"):  # runs side by side: passive, and under
            from ..controllers import Skyhook  # a compiled law
            from .core import simulate_batch

            solver = "dop853" if kernel == "batch" else "exact"
            simulate_batch([net, net], duration=0.01, solver=solver)
            simulate_batch([net, net], duration=0.01, solver=solver,
                           controller=Skyhook(ends=("m", "ground"), mr_element="f"))
        elif kernel == "models":  # the MR-damper models driven by a record
            import numpy as np

            from ..mrmodels import model_force

            t = np.linspace(0.0, 0.01, 11)
            for model in ("bingham", "bouc-wen", "spencer"):
                model_force(model, {}, t, 1e-3 * t, 0.1 + 0 * t, 0 * t)
        elif kernel == "lanes":
            from .core import steady_cycle

            steady_cycle(net, duration=0.02, window=0.01, force_at="m", reference="m")
        else:
            from ._jit import KERNELS

            raise ValueError(f"unknown kernel {kernel!r}; the kernels: {', '.join(KERNELS)}")


def compile_in_background(kernels=("rk",)):
    """Start compiling those of ``kernels`` that numba's cache lacks in another process
    (it writes the shared cache), so that this process, busy compiling another kernel,
    finds them ready later: a first run spread over two cores.  Returns the process (or
    None when there is nothing to do); :func:`finish_background` ends it."""
    todo = [k for k in kernels if not cache_is_warm(k)]
    if not todo or not JIT_ENABLED:
        return None
    import subprocess
    import sys

    code = f"from inerter.engine.warmup import warm_up; warm_up({todo!r})"
    try:
        return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
    except OSError:  # pragma: no cover - no second process: compile in this one
        return None


def finish_background(proc, timeout: float = 120.0) -> None:
    """Wait for a :func:`compile_in_background` process (killed past ``timeout`` s)."""
    if proc is None:
        return
    import subprocess

    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:  # pragma: no cover
        proc.kill()
        proc.wait()


@contextlib.contextmanager
def compile_progress(stream, text: str, *, tick: float = 1.0):
    """While numba compiles inside the block, keep the line ``text ... N s`` on ``stream``
    (a terminal) up to date, ``N`` the seconds since the block's first compilation began;
    the line ends (``, done`` and a newline) once no compilation has run for a fifth of a
    second.  A compilation shorter than ``tick`` seconds shows nothing.  Without the JIT:
    nothing.

    ``with compile_progress(sys.stderr, "compiling the engine once"): simulate(...)``
    """
    if not JIT_ENABLED:
        yield
        return
    import threading
    import time

    from numba.core import event

    state = {"depth": 0, "first": None, "began": None, "idle": 0, "shown": False}
    lock = threading.Lock()
    done = threading.Event()

    def show(end=""):
        stream.write(f"\r{text} ... {time.perf_counter() - state['first']:.0f} s{end}")
        stream.flush()

    class Listener(event.Listener):
        def on_start(self, ev):
            with lock:
                if state["depth"] == 0 and state["began"] is None:
                    state["began"] = time.perf_counter()
                    state["first"] = state["first"] or state["began"]
                state["depth"] += 1

        def on_end(self, ev):
            with lock:
                state["depth"] -= 1

    def ticker():
        last = 0.0
        while not done.wait(0.1):
            with lock:
                if state["began"] is None:
                    continue
                now = time.perf_counter()
                if state["depth"] > 0:
                    state["idle"] = 0
                    if now - state["began"] >= tick and now - last >= tick:
                        show()
                        state["shown"], last = True, now
                    continue
                state["idle"] += 1
                if state["idle"] >= 2:  # (idle for two polls: this compilation is over)
                    if state["shown"]:
                        show(", done\n")
                    state.update(began=None, idle=0, shown=False)

    listener = Listener()
    event.register("numba:compile", listener)
    thread = threading.Thread(target=ticker, name="inerter-compile-progress", daemon=True)
    thread.start()
    try:
        yield
    finally:
        done.set()
        thread.join()
        event.unregister("numba:compile", listener)
        if state["shown"]:
            show(", done\n")
