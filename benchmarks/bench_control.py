"""Controlled runs at compiled speed (issue 19): the quarter car on a class C road under
each built-in law, compiled into the engine's loop, against the same law called in
Python at every sample (``controller_path="python"``), the passive car, the same runs on
the DOP853 kernel, and the closed loop a scipy user would write (``solve_ivp`` with
events, restarted at every 1-ms sample with the held force).

    python benchmarks/bench_control.py              # 60-s rides (about 2 minutes)
    python benchmarks/bench_control.py --duration 10

Each ride is timed after a first call (which compiles, or loads the cache: its time is
printed too, and a fresh process with an empty numba cache gives the first-call compile
time of the controlled driver).  Each compiled law is timed ``--repeats`` times in turn
with the passive car, and the least time of each is quoted, with the ratio of the
compiled loops alone (``SimulationResult.wall_time``: the run without its Python set-up
and results); a ratio of single calls moved by 1.5x between sittings on this shared
machine.  The Python paths run once.  solve_ivp runs 5 s of the ride and its time is
scaled to the duration (it is linear in it); every other figure is a whole run.  Both
paths of a law give the same run bit for bit (``tests/test_compiled_laws.py``); the
solve_ivp error is its final body displacement against the engine's.  Quote the ratios.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

COMPILE = ("from inerter.ride import run_ride; "
           "run_ride(controller='skyhook', duration=0.05, seed=1)")


def _time(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def _best_pair(fa, fb, repeats: int):
    """The least time of ``fa`` and of ``fb`` over ``repeats`` calls of each, taken in
    turn (a slow spell of a shared machine then falls on both), and the outputs of those
    fastest calls."""
    best = [(float("inf"), None), (float("inf"), None)]
    for _ in range(repeats):
        for k, f in enumerate((fa, fb)):
            best[k] = min(best[k], _time(f), key=lambda p: p[0])
    (ta, a), (tb, b) = best
    return ta, a, tb, b


def first_call_compile() -> float:
    """A fresh process, empty numba cache: the controlled ride's first call [s]."""
    with tempfile.TemporaryDirectory() as cache:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", COMPILE], check=True,
                       env=dict(os.environ, NUMBA_CACHE_DIR=cache))
        return time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=60.0, help="ride length [s]")
    ap.add_argument("--repeats", type=int, default=5,
                    help="calls of each compiled law and of the passive car, in turn; the "
                         "least time of each is quoted")
    ap.add_argument("--no-compile", action="store_true",
                    help="skip the fresh-process compile measurement")
    args = ap.parse_args(argv)
    import functools

    from bench_systems import _scipy_quarter_car

    import inerter.ride as ride
    from inerter.engine.core import simulate
    from inerter.excitation import iso8608_road

    T = args.duration
    car = ride.QuarterCar()
    sig = iso8608_road("C", length=max(1000.0, 20 * T), seed=1).signal(20.0, T, 1e-3)

    def run(controller, path="auto", solver="auto"):
        ride.simulate = functools.partial(simulate, controller_path=path, solver=solver)
        try:
            return ride.run_ride(car, controller=controller, duration=T, road=sig)
        finally:
            ride.simulate = simulate

    first, _ = _time(lambda: run("skyhook"))
    t_passive, _ = _time(lambda: run("passive"))
    t_passive = min(t_passive, _time(lambda: run("passive"))[0])
    rows = [("passive (no controller)", t_passive, "")]
    # the Runge-Kutta kernel (DOP853 at the 1-ms step: the default for roads before the
    # exact method took recorded signals)
    run("passive", solver="dop853")
    t_pd, _ = _time(lambda: run("passive", solver="dop853"))
    run("skyhook", solver="dop853")
    t_sd, _ = _time(lambda: run("skyhook", solver="dop853"))
    t_sx, _ = _time(lambda: run("skyhook"))
    rows.append(("passive, DOP853 kernel", t_pd, f"exact {t_pd / t_passive:.1f}x faster"))
    rows.append(("skyhook compiled, DOP853 kernel", t_sd,
                 f"{t_sd / t_pd:.2f}x its passive; exact {t_sd / t_sx:.1f}x faster"))
    for law in ("skyhook", "skyhook-onoff", "groundhook", "hybrid", "clipped-optimal"):
        run(law)
        # each law against the passive car timed in turn with it, best of `repeats`: the
        # ratio of one pair of single calls moved by 1.5x between sittings
        t_pp, rpp, t_c, rc = _best_pair(lambda: run("passive"), lambda law=law: run(law),
                                        args.repeats)
        t_passive = min(t_passive, t_pp)
        t_p, rp = _time(lambda law=law: run(law, "python"))
        same = np.array_equal(rc.result.x, rp.result.x)
        rows.append((f"{law}, compiled", t_c,
                     f"{t_c / t_pp:.2f}x the passive run timed with it; its compiled loop "
                     f"{rc.result.wall_time / rpp.result.wall_time:.2f}x the passive loop"))
        rows.append((f"{law}, Python per sample", t_p,
                     f"compiled {t_p / t_c:.0f}x faster; same run: {same}"))
    rows[0] = ("passive (no controller)", t_passive, "the least of every passive call")
    short = 5.0
    n = int(round(short / 1e-3))
    t_s, y = _time(lambda: _scipy_quarter_car(car, sig.time[:n + 1], sig.values[:n + 1],
                                              short, lambda t, y: 2500.0 * y[1]))
    sky = run("skyhook")
    k = int(round(short / 1e-3))
    zb = sky.result.node("body")[0]
    err = abs(zb[k] - y[0]) / np.max(np.abs(zb[:k + 1]))
    t_s *= T / short
    t_sky = rows[3][1]
    rows.append(("skyhook, solve_ivp + events per 1-ms sample (scaled from 5 s)", t_s,
                 f"compiled {t_s / t_sky:.0f}x faster; body error {err:.1e}"))
    print(f"\nquarter car, class C road at 20 m/s, {T:g} s, 1-ms samples "
          f"(first controlled call in this process, cache loaded or compiled: {first:.1f} s)")
    print(f"  {'run':62s} {'ratio to passive':>16s}  notes")
    for name, t, note in rows:
        print(f"  {name:62s} {t / t_passive:15.2f}x  {note}")
    if not args.no_compile:
        print(f"\nfirst-call compile of a controlled ride, fresh process, empty numba cache: "
              f"{first_call_compile():.1f} s (the exact kernel and the law's loop)")


if __name__ == "__main__":
    main()
