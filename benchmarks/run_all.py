"""All performance benchmarks in one table (issue 7): ratios measured side by side.

    python benchmarks/run_all.py            # about 5 minutes on a 2-core machine
    python benchmarks/run_all.py --quick    # smaller batches, about 2 minutes
    python benchmarks/run_all.py --million  # also run the 10^6-run sweep in full

Rows:

* single 10-s rig run: inerter (exact propagator, and DOP853) against scipy
  ``solve_ivp`` with events (RK45, DOP853, LSODA at two tolerances), every error
  against the same tight reference; OpenSees (Newmark, friction as a stiff ElasticPP
  stick) where openseespy imports;
* batch (``steady_cycle``, the vectorised exact kernel, last-cycle measures) against a
  numpy-vectorised fixed-step RK4 over the same runs (tanh-regularised friction, as a
  user would write it), against the single-run compiled loop (one ``simulate`` per
  run) and against scipy with events per run (including this process's start: the
  interpreter, imports and loading the compiled kernels from numba's cache);
* system-steps per second per core against this machine's assumed peak, overall and for
  the step loop alone (event-free steps), and the cost of one event, in the batch and on
  the event path by itself (``bench_events.py``);
* a sweep of 10^5 runs in process against a Dask LocalCluster, and Dask's per-task
  overhead;
* the state elements (``bench_state_elements.py``): a frame with a Spencer MR damper under
  El Centro and the rig with a Dahl MR force and play, against ``solve_ivp`` (with events
  and restarts for the rig);
* the MR-damper models (``bench_mrmodels.py``): one Spencer evaluation and a whole fit,
  compiled, against the same model in ``solve_ivp``;
* controlled runs (``bench_control.py``): the quarter car under each built-in law
  compiled into the engine's loop, against the same law called in Python per sample,
  the passive car and a ``solve_ivp`` closed loop;
* batched controlled rides and random-excitation sweeps (``bench_sweeps.py``): 60-s
  skyhook rides per second in ``inerter sweep --system ride`` against ``run_ride`` one
  after another and against one ``inerter ride`` process per seed, and a 500-record
  structure sweep against ``run_frame`` one after another;
* compile time of the first call, with an empty numba cache and with it filled, and the
  cold start a new user meets (``bench_startup.py``: import, first simulate, first
  steady_cycle, first and second ``inerter reproduce``, every compilation listed).

The machine is noisy: quote the ratios, not the seconds.
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _load(name):
    """The benchmark script ``benchmarks/NAME.py`` as a module."""
    spec = importlib.util.spec_from_file_location(name, HERE / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


bench_rig = _load("bench_rig")
CASE, T_END, best_of, rig_network = (bench_rig.CASE, bench_rig.T_END, bench_rig.best_of,
                                     bench_rig.rig_network)
bench_events = _load("bench_events")
#: assumed peak of one core here: 2.1 GHz x 2 AVX-512 FMA units x 8 doubles
PEAK_FMA_PER_S = 2.1e9 * 2 * 8
#: multiply-adds of one vectorised rig step (4x4 propagator rows + offsets, the sine
#: rotation, two event rows): what the peak in system-steps/s is counted with
FMA_PER_RIG_STEP = 8 + 2 + 4 + 2 + 8 + 2

rows = []


def row(name, value, unit="", note=""):
    rows.append((name, value, unit, note))
    print(f"  {name:64s} {value:>12} {unit:10s} {note}", flush=True)


# ---------------------------------------------------------------------------- single run
def bench_single(repeat):
    print("single 10-s rig run (1 Hz, 20 mm, 1310 N); time ratio = other / inerter exact")
    found, _, _, _ = bench_rig.compare(repeat, smoothed=False)
    (_, t_ex, e_ex, _), (_, t_rk, e_rk, _) = found[:2]
    row("inerter exact: time per run", f"{t_ex * 1e3:.2f}", "ms", f"error {e_ex:.1e}")
    row("inerter DOP853 1 ms / exact", f"{t_rk / t_ex:.1f}x", "", f"error {e_rk:.1e}")
    for name, t_s, e, _ in found[2:]:
        row(f"{name} / exact", f"{t_s / t_ex:.0f}x", "", f"error {e:.1e}")
    best = bench_rig.best_scipy(found)
    row("SPEED-UP over the best scipy option at <= 1e-6 (target >= 100x)",
        f"{best[1] / t_ex:.0f}x", "", best[0])
    why = bench_rig.ops_mod.unavailable()
    if why is not None:
        row("OpenSees", "n/a", "", f"openseespy does not import here ({why[:60]})")
    return best[1]


# ------------------------------------------------------------------------------ batch
def numpy_rk4(amp, freq, bound, dt, t_end, eps):
    """What a numpy user writes: all runs as vectors, fixed-step RK4, friction
    regularised as bound·tanh(w/eps) (a sign() would chatter).  Returns the last-cycle
    peak |F| per run."""
    b, k, c = CASE["inertance"], CASE["stiffness"], CASE["damping"]
    om = 2 * np.pi * freq
    n = int(round(t_end / dt))
    xm = np.zeros_like(amp)
    vm = np.zeros_like(amp)
    peak = np.zeros_like(amp)
    t_last = t_end - 1.0 / freq

    def acc(t, xm, vm):
        v1 = amp * om * np.cos(om * t)
        a1 = -amp * om * om * np.sin(om * t)
        fr = bound * np.tanh((v1 - vm) / eps)
        # b (a1 - am) + fr = k xm + c vm  (the nut between inerter/friction and screw)
        return a1 + (fr - k * xm - c * vm) / b

    for i in range(n):
        t = i * dt
        k1x, k1v = vm, acc(t, xm, vm)
        k2x, k2v = vm + 0.5 * dt * k1v, acc(t + 0.5 * dt, xm + 0.5 * dt * k1x, vm + 0.5 * dt * k1v)
        k3x, k3v = vm + 0.5 * dt * k2v, acc(t + 0.5 * dt, xm + 0.5 * dt * k2x, vm + 0.5 * dt * k2v)
        k4x, k4v = vm + dt * k3v, acc(t + dt, xm + dt * k3x, vm + dt * k3v)
        xm = xm + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vm = vm + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        F = np.abs(k * xm + c * vm)
        peak = np.where(t + dt >= t_last, np.maximum(peak, F), peak)
    return peak


def bench_batch(n_batch, t_scipy_run, quick=False):
    from inerter.engine.core import simulate, steady_cycle

    print(f"batch of {n_batch} 10-s rig runs (random amplitude, frequency, bound)")
    rng = np.random.default_rng(7)
    amp = rng.uniform(0.01, 0.03, n_batch)
    freq = rng.uniform(0.5, 2.0, n_batch)
    bound = 310.0 + rng.uniform(0.0, 3000.0, n_batch)
    net = rig_network()
    vary = {"x1.amplitude": amp, "x1.frequency": freq, "mr.bound": bound}

    def batch(sl=slice(None)):
        return steady_cycle(net, duration=T_END, window=1 / freq[sl], reference="x1",
                            vary={k: v[sl] for k, v in vary.items()})

    batch(slice(0, 64))
    t_b, out = best_of(batch, 1)
    per = t_b / n_batch
    row("inerter batch (steady_cycle): time per run", f"{per * 1e6:.0f}", "us",
        f"{out['n_events'].mean():.0f} events/run, status 0: {np.mean(out['status'] == 0):.0%}")
    steps = n_batch * T_END / 1e-3
    cores = os.cpu_count() or 1
    sps = steps / t_b / cores
    row("system-steps per second per core", f"{sps:.2e}", "1/s",
        f"target >= 3e8; {cores} cores")
    peak_sps = PEAK_FMA_PER_S / FMA_PER_RIG_STEP
    row("  assumed peak (2.1 GHz x 16 DP FMA/cycle / 26 FMA per step)", f"{peak_sps:.2e}", "1/s",
        f"measured = {sps / peak_sps:.1%} of it (events, windows and set-up included)")
    # the step loop alone, on one thread: a device that never slips (one event, at the
    # start), a 10 ms window; a 20-s batch minus a 2-s one is whole vectorised steps only
    import numba

    m = min(n_batch, 2000)

    def stuck(t_end, window):
        return steady_cycle(net, duration=t_end, window=window, reference="x1",
                            vary={"x1.amplitude": amp[:m], "x1.frequency": freq[:m],
                                  "mr.bound": np.full(m, 1e9)})

    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        stuck(2.0, 0.01)
        t_2 = best_of(lambda: stuck(2.0, 0.01), 10)[0]
        t_20 = best_of(lambda: stuck(20.0, 0.01), 5)[0]
    finally:
        numba.set_num_threads(threads)
    loop_sps = m * 18.0 / 1e-3 / max(t_20 - t_2, 1e-9)
    row("  step loop alone (event-free whole steps), one core", f"{loop_sps:.2e}", "1/s",
        f"target >= 3e8; {loop_sps / peak_sps:.1%} of the peak")
    # what the events add: the random batch against the same runs stuck (same windows)
    t_w = best_of(lambda: stuck(T_END, 1 / freq[:m]), 3)[0]
    n_ev = out["n_events"].mean() - 1
    # (the difference also holds what only slipping runs do: a second mode slot, events
    # inside the window and their quadratures; the path alone is timed just below)
    row("  one event, all in (located, resolved, lane reloaded, mode slots), per core",
        f"{(per - t_w / m) / max(n_ev, 1) * cores * 1e6:.2f}", "us",
        f"(random - stuck batch) / {n_ev:.0f} events per run; "
        f"events are {1 - t_w / m / per:.0%} of the batch time")
    # the event path by itself (bench_events.py): the same steps redone one at a time
    costs = bench_events.event_path_costs()
    n_ev_steps = costs.pop("n_event_steps")
    for k, v in costs.items():
        row(f"  exact path, {k}", f"{v / 1e3:.2f}", "us", f"{n_ev_steps} event steps of the rig case"
            if k == "event step" else "")
    row("10^6 runs of the 10-s rig (extrapolated from this batch)", f"{per * 1e6:.0f}", "s",
        "target < 120 s")
    # peaks against the exact single runs
    idx = np.arange(0, n_batch, max(1, n_batch // 8))[:8]
    worst = 0.0
    t_single = []
    for i in idx:
        n1 = rig_network(amp[i], freq[i], bound[i])
        t = time.perf_counter()
        r = simulate(n1, duration=T_END, dt=1e-3, method="exact")
        t_single.append(time.perf_counter() - t)
        fine = simulate(n1, duration=T_END, dt=1e-5, method="exact")
        m = fine.time >= T_END - 1 / freq[i] - 1e-12
        pk = np.abs(fine.transmitted_force()[m]).max()
        worst = max(worst, abs(out["peak_force_N"][i] / pk - 1))
    row("  peak |F| vs a 100x finer exact run (worst of 8)", f"{worst:.1e}", "", "target <= 1e-3")
    row("single-run compiled loop (simulate per run) / batch", f"{np.median(t_single) / per:.0f}x", "",
        "full time series kept per run")
    # numpy-vectorised RK4 on the same runs (fewer: it is slow), two step sizes
    m = min(n_batch, 1000)
    for dt, eps in ((1e-3, 1e-3), (2e-4, 1e-4))[: 1 if quick else 2]:
        t_np, pk_np = best_of(lambda: numpy_rk4(amp[:m], freq[:m], bound[:m], dt, T_END, eps), 1)
        e = np.max(np.abs(pk_np / out["peak_force_N"][:m] - 1))
        row(f"numpy-vectorised RK4 dt {dt:g}, tanh eps {eps:g} / batch", f"{t_np / m / per:.0f}x", "",
            f"worst peak error {e:.1e}")
    # scipy with events per run, including process start
    # (the script a user would write: inerter only, the rig network built in place)
    code = ("import time, numpy as np; t=time.perf_counter(); "
            "from inerter import Network, Sine, steady_cycle; "
            "net=Network(); net.add_node('x1'); net.add_node('x2'); "
            "net.add_inerter('b','x1','x2',%r); net.add_friction('mr','x1','x2',%r); "
            "net.add_spring('ks','x2','ground',%r); net.add_damper('cs','x2','ground',%r); "
            "net.prescribe('x1', Sine(amplitude=%r, frequency=%r)); "
            "n=%d; rng=np.random.default_rng(7); f=rng.uniform(0.5,2,n); "
            "steady_cycle(net, duration=10.0, window=1/f, reference='x1', "
            "vary={'x1.frequency': f}); print(time.perf_counter()-t)"
            % (CASE["inertance"], CASE["bound"], CASE["stiffness"], CASE["damping"],
               CASE["amplitude"], CASE["frequency"], n_batch))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    total = time.perf_counter() - t0
    row("scipy + events per run / batch per run incl. process start",
        f"{t_scipy_run / (total / n_batch):.0f}x", "", f"target >= 1000x; {total:.1f} s for the whole process")


# ------------------------------------------------------------------------------ dask
def bench_dask(n_sweep):
    from inerter.sweep import SweepSpec, run_sweep

    print(f"sweep of {n_sweep} runs in process vs a Dask LocalCluster (2 workers, 1 thread each)")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        row("Dask", "n/a", "", "dask.distributed not installed")
        return
    spec = SweepSpec(ranges={"amplitude": "0.01:0.03", "frequency": "0.5:2", "mr_force": "0:3000"},
                     samples=n_sweep, duration=T_END, seed=1, chunk_size=max(1, n_sweep // 8))
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        run_sweep(spec, Path(tmp) / "a.csv")
        t_in = time.perf_counter() - t
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.run(lambda: __import__("inerter.engine._exact.lanes"))  # workers import and load
            t = time.perf_counter()
            futs = client.map(lambda i: i, range(1000))
            client.gather(futs)
            per_task = (time.perf_counter() - t) / 1000
            t = time.perf_counter()
            run_sweep(spec, Path(tmp) / "b.csv", scheduler=cluster.scheduler_address)
            t_dask = time.perf_counter() - t
    row("in process: time for the sweep", f"{t_in:.1f}", "s", f"{spec.chunk_size} runs per chunk")
    row("Dask LocalCluster / in process", f"{t_dask / t_in:.2f}x", "", "target <= 1.2x")
    row("Dask per-task overhead", f"{per_task * 1e3:.2f}", "ms", "1000 empty tasks")


# ---------------------------------------------------------------------------- compile
_SNIPPET = (
    "import time, sys; sys.path.insert(0, %r); import run_all as ra; t=time.perf_counter(); "
    "from inerter import simulate; from inerter.engine.core import steady_cycle; "
    "n=ra.rig_network(); t1=time.perf_counter(); simulate(n, duration=1.0, method='exact'); "
    "t2=time.perf_counter(); steady_cycle(n, duration=1.0, window=1.0, reference='x1'); "
    "t3=time.perf_counter(); print(t2-t1, t3-t2)" % str(HERE)
)


def bench_compile():
    print("first call in a fresh process")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = []
        for _ in range(2):
            p = subprocess.run([sys.executable, "-c", _SNIPPET], env=env, capture_output=True,
                               text=True, check=True)
            out.append([float(v) for v in p.stdout.split()])
    row("simulate(method='exact'): empty cache / cached", f"{out[0][0]:.1f} / {out[1][0]:.2f}", "s")
    row("steady_cycle (batch kernel): empty cache / cached", f"{out[0][1]:.1f} / {out[1][1]:.2f}", "s")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller batches")
    ap.add_argument("--million", action="store_true", help="also run 10^6 runs in full")
    ap.add_argument("--no-compile", action="store_true", help="skip the compile-time processes")
    args = ap.parse_args(argv)
    n_batch = 4000 if args.quick else 20000
    t_scipy = bench_single(3 if args.quick else 5)
    bench_batch(n_batch, t_scipy, args.quick)
    bench_dask(10_000 if args.quick else 100_000)
    if args.million:
        from inerter.engine.core import steady_cycle

        rng = np.random.default_rng(11)
        f = rng.uniform(0.5, 2.0, 1_000_000)
        t = time.perf_counter()
        steady_cycle(rig_network(), duration=T_END, window=1 / f, reference="x1",
                     vary={"x1.frequency": f, "x1.amplitude": rng.uniform(0.01, 0.03, f.size),
                           "mr.bound": 310 + rng.uniform(0, 3000, f.size)})
        row("10^6 runs of the 10-s rig, measured", f"{time.perf_counter() - t:.0f}", "s",
            "target < 120 s")
    print("MR-damper models (inerter.mrmodels) against the same Spencer model in solve_ivp")
    _load("bench_mrmodels").main()
    print("State elements (hysteretic MR damper in a frame, Dahl + play in the rig) against "
          "solve_ivp")
    _load("bench_state_elements").main()
    print("Controlled runs (bench_control.py): built-in laws compiled, in Python, solve_ivp")
    _load("bench_control").main(["--duration", "10" if args.quick else "60", "--no-compile"])
    print("Batched controlled runs and sweeps (bench_sweeps.py): rides, frames")
    _load("bench_sweeps").main(["--quick"] if args.quick else [])
    if not args.no_compile:
        bench_compile()
        print("Cold start (bench_startup.py): fresh processes, each with an empty numba cache")
        _load("bench_startup").main(["--quick"] if args.quick else [])


if __name__ == "__main__":
    main()
