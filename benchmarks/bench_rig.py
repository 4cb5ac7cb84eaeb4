"""Benchmark: the 10-s rig case (eq. 7; 1 Hz, 20 mm, f + F_MR = 1310 N).

Runs, in one process, this engine and scipy ``solve_ivp`` with events (the careful
event-driven solver a scipy user would write, ``scipy_reference.solve_rig_scipy``) at
several tolerances, and OpenSees where openseespy imports (``opensees_reference``:
Newmark, friction as a stiff ``ElasticPP`` stick), all checked against the same
high-accuracy reference (DOP853 at rtol 1e-13 with exact event handling), and prints
time ratios and errors.  The machine is
noisy: quote the ratios, not the seconds.  First-call compile time is measured in fresh
subprocesses, with an empty numba cache (cold) and with the cache filled (cached).

Usage: ``python benchmarks/bench_rig.py [--repeat N] [--no-compile]``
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

HERE = Path(__file__).resolve().parent
from inerter.testing import scipy_reference as ref_mod  # noqa: E402
from inerter.testing import opensees_reference as ops_mod  # noqa: E402
#: OpenSees settings compared (step [s], ElasticPP stick stiffness [N/m]): the usual
#: 1 ms with a stiff stick, and the most accurate this rig converges at in well under a
#: second (a stiffer stick needs a finer step for Newton to converge)
OPENSEES_SETTINGS = ((1e-3, 1e9), (1e-4, 1e11))

CASE = dict(amplitude=0.02, frequency=1.0, bound=1310.0, inertance=600.0, stiffness=5.5e6,
            damping=7000.0)
T_END = 10.0

_SNIPPET = (
    "import time; t=time.perf_counter(); "
    "from inerter import Network, Sine, simulate; "
    "n=Network(); n.add_node('x1'); n.add_node('x2'); "
    "n.add_inerter('b','x1','x2',600.0); n.add_friction('mr','x1','x2',1310.0); "
    "n.add_spring('ks','x2','ground',5.5e6); n.add_damper('cs','x2','ground',7000.0); "
    "n.prescribe('x1', Sine(amplitude=0.02, frequency=1.0)); t1=time.perf_counter(); "
    "simulate(n, duration=10.0); print(time.perf_counter()-t1)"
)


def rig_network(amplitude=CASE["amplitude"], frequency=CASE["frequency"], bound=CASE["bound"]):
    from inerter import Network, Sine

    n = Network()
    n.add_node("x1")
    n.add_node("x2")
    n.add_inerter("b", "x1", "x2", CASE["inertance"])
    n.add_friction("mr", "x1", "x2", float(bound))
    n.add_spring("ks", "x2", "ground", CASE["stiffness"])
    n.add_damper("cs", "x2", "ground", CASE["damping"])
    n.prescribe("x1", Sine(amplitude=float(amplitude), frequency=float(frequency)))
    return n


def compile_times():
    """(cold, cached) seconds of the first simulate() call in a fresh interpreter."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = []
        for _ in range(2):
            p = subprocess.run([sys.executable, "-c", _SNIPPET], env=env, capture_output=True,
                               text=True, check=True)
            out.append(float(p.stdout.strip().splitlines()[-1]))
    return out


def best_of(fn, repeat):
    best = np.inf
    res = None
    for _ in range(repeat):
        t = time.perf_counter()
        res = fn()
        best = min(best, time.perf_counter() - t)
    return best, res


def compare(repeat=5, smoothed=True):
    """Rows ``(solver, seconds, error, events)``: inerter exact, inerter DOP853, scipy
    with events (DOP853, LSODA, RK45 at rtol 1e-8 and 1e-10), OpenSees where openseespy
    imports (``opensees_reference``, events None) and, with ``smoothed``, tanh-smoothed
    LSODA; errors are the last cycle's largest force error over the reference peak."""
    from inerter import simulate

    t_eval = np.round(np.arange(0, int(T_END * 1000) + 1) * 1e-3, 12)
    ref = ref_mod.solve_rig_scipy(**CASE, t_end=T_END, t_eval=t_eval, rtol=1e-13, atol=1e-16)
    last = t_eval >= T_END - 1.0 / CASE["frequency"] - 1e-12
    peak = np.max(np.abs(ref["force"][last]))

    def err(force):
        return float(np.max(np.abs(force[last] - ref["force"][last])) / peak)

    rows = []
    net = rig_network()
    simulate(net, duration=T_END, method="exact")  # warm (compiled or loaded from cache)
    simulate(net, duration=T_END, method="dop853")
    t_in, r = best_of(lambda: simulate(net, duration=T_END, method="exact"), repeat)
    rows.append(("inerter exact (matrix exponential, 1 ms, exact events)", t_in,
                 err(r.transmitted_force()), r.n_events))
    # (the method named: "auto", the default, is the exact propagator on this network)
    t_rk, r_rk = best_of(lambda: simulate(net, duration=T_END, method="dop853"), repeat)
    rows.append(("inerter DOP853 fixed 1 ms, exact events", t_rk, err(r_rk.transmitted_force()),
                 r_rk.n_events))
    for method in ("DOP853", "LSODA", "RK45"):
        for rtol, atol in ((1e-8, 1e-11), (1e-10, 1e-13)):
            t_s, s = best_of(
                lambda: ref_mod.solve_rig_scipy(**CASE, t_end=T_END, t_eval=t_eval, method=method,
                                                rtol=rtol, atol=atol),
                max(1, repeat // 2),
            )
            rows.append((f"scipy solve_ivp {method} + events, rtol {rtol:g}", t_s, err(s["force"]),
                         s["n_events"]))
    if ops_mod.unavailable() is None:
        for dt, k_stick in OPENSEES_SETTINGS:
            t_s, s = best_of(lambda: ops_mod.solve_rig_opensees(**CASE, t_end=T_END, dt=dt,
                                                                k_stick=k_stick),
                             max(1, repeat // 2))
            force = ops_mod.on_grid(s["t"], s["force"], t_eval)
            rows.append((f"OpenSees Newmark {dt * 1e3:g} ms, ElasticPP stick {k_stick:g} N/m",
                         t_s, err(force) if s["ok"] else float("nan"), None))
    for eps in ((1e-3, 1e-5) if smoothed else ()):
        t_s, s = best_of(lambda: ref_mod.solve_rig_smoothed(**{k: v for k, v in CASE.items()},
                                                            t_end=T_END, t_eval=t_eval, eps=eps,
                                                            method="LSODA", rtol=1e-8,
                                                            atol=1e-11), 1)
        rows.append((f"scipy LSODA, tanh-smoothed friction eps {eps:g} m/s", t_s, err(s["force"]),
                     None))
    return rows, peak, ref["n_events"], r.n_steps


def best_scipy(rows):
    """The fastest scipy-with-events row at <= 1e-6 (or inerter's own) error."""
    eligible = [r_ for r_ in rows[2:] if r_[2] <= max(1e-6, rows[0][2]) and r_[0].startswith("scipy")
                and "smoothed" not in r_[0]]
    return min(eligible, key=lambda r_: r_[1]) if eligible else None


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-compile", action="store_true", help="skip the compile-time subprocesses")
    args = ap.parse_args(argv)
    rows, peak, n_ref_events, n_steps = compare(args.repeat)
    t_in = rows[0][1]
    best = best_scipy(rows)
    print(f"10-s rig, 1 Hz, 20 mm, f + F_MR = {CASE['bound']:.0f} N; reference peak {peak:.3f} N, "
          f"{n_ref_events} events")
    print(f"{'solver':58s} {'time ratio':>11s} {'rel. error':>11s} {'events':>7s}")
    for name, t, e, nev in rows:
        ratio = t / t_in
        print(f"{name:58s} {ratio:10.1f}x {e:11.2e} {('' if nev is None else nev):>7}")
    if best:
        print(f"\nspeed-up over the best scipy option at <= 1e-6 error ({best[0]}): "
              f"{best[1] / t_in:.0f}x  (target >= 100x)")
    print(f"inerter: {t_in * 1e3:.2f} ms per 10-s run on this machine; {n_steps} steps")
    if not args.no_compile:
        cold, cached = compile_times()
        print(f"first call in a fresh process: {cold:.1f} s with an empty numba cache (compile), "
              f"{cached:.2f} s with the cache filled")


if __name__ == "__main__":
    main()
