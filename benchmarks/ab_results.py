"""A/B of every system's results and of the hot paths' speed: this checkout against
another one, in one process.

The engine's rule is that a restructuring changes no result bit.  This loads the other
checkout's package under another name (``inerter_other``; its numba cache is its own),
runs the same scenarios on both (single exact and Runge-Kutta runs of the rig, the
isolator passive and under inertance tracking with the compensator, tracking through the
coil, the quarter car under skyhook on a road, a frame under a ground motion, batches,
``steady_cycle`` with every kind of ``vary``, a sweep chunk, the identification's
record simulation) and compares every output array byte for byte (so even the sign of a
zero counts).  With ``--pairs N`` it then times the single run, the batch, a sweep
chunk and a 60-s quarter car passive and under the compiled skyhook law alternately,
pair after pair, and prints the median of the pairs' ratios.

    git worktree add /tmp/base HEAD~1        # the version to compare with
    python benchmarks/ab_results.py /tmp/base/src/inerter [--pairs 9] [--only rig,track]

Exit status 1 when any scenario differs.
"""
from __future__ import annotations

import argparse
import importlib.util
import sys
import time
from pathlib import Path

import numpy as np


def _load_other(root: Path):
    spec = importlib.util.spec_from_file_location(
        "inerter_other", root / "__init__.py", submodule_search_locations=[str(root)])
    mod = importlib.util.module_from_spec(spec)
    sys.modules["inerter_other"] = mod
    spec.loader.exec_module(mod)
    return mod


def _sub(pkg, name):
    return importlib.import_module(f"{pkg.__name__}.{name}")


def _result_arrays(res, prefix=""):
    """Every array of a SimulationResult (and its counters) under flat names."""
    out = {f"{prefix}time": res.time, f"{prefix}x": res.x, f"{prefix}v": res.v,
           f"{prefix}a": res.a, f"{prefix}modes": res.modes, f"{prefix}bounds": res.bounds,
           f"{prefix}counters": np.array([res.n_events, res.n_steps, int(res.status)])}
    for k, f in res.forces.items():
        out[f"{prefix}force:{k}"] = f
    for k, e in res.energy.items():
        out[f"{prefix}energy:{k}"] = e
    return out


def _steady_arrays(out, prefix=""):
    keys = ("peak_force_N", "rms_force_N", "dissipated_energy_J", "equivalent_inertance_kg",
            "status", "n_events", "n_peak_refinements")
    return {f"{prefix}{k}": np.asarray(out[k]) for k in keys}


def _log_arrays(log, prefix="log:"):
    return {f"{prefix}{k}": np.asarray(v, dtype=float) for k, v in (log or {}).items()}


def _rig_net(m, amp=0.02, freq=1.0, bound=1310.0):
    n = m.Network()
    n.add_node("x1")
    n.add_node("x2")
    n.add_inerter("b", "x1", "x2", 600.0)
    n.add_friction("mr", "x1", "x2", bound)
    n.add_spring("ks", "x2", "ground", 5.5e6)
    n.add_damper("cs", "x2", "ground", 7000.0)
    n.prescribe("x1", m.Sine(amplitude=amp, frequency=freq))
    return n


# ------------------------------------------------------------------ scenarios
def sc_rig(m):
    s = _sub(m, "systems")
    out = {}
    for cur in (0.0, 0.5, 1.0):
        setup = s.RigSetup(sai=s.SAIModel.from_device(m.PROTOTYPE, current=cur))
        out.update(_result_arrays(s.run_rig(setup, duration=10.0).result, f"I{cur}:"))
    setup = s.RigSetup(amplitude=0.01, frequency=0.25,
                       sai=s.SAIModel(mr_force=1000.0, model="ideal"))
    out.update(_result_arrays(s.run_rig(setup, duration=8.0).result, "ideal:"))
    return out


def sc_rig_rk(m):
    s = _sub(m, "systems")
    core = _sub(m, "engine.core")
    net = s.rig_network(s.RigSetup(sai=s.SAIModel(mr_force=1000.0)))
    out = _result_arrays(core.simulate(net, duration=2.0, method="dop853"), "dop853:")
    out.update(_result_arrays(core.simulate(net, duration=1.0, dt=1e-3, substeps=4,
                                            method="rk4"), "rk4:"))
    return out


def sc_multisine_and_forces(m):
    core = _sub(m, "engine.core")
    n = m.Network()
    n.add_node("base")
    n.add_node("p", mass=100.0)
    n.add_node("q", mass=20.0)
    n.add_spring("k1", "p", "base", 4e4)
    n.add_spring("k2", "q", "p", 1e4)
    n.add_damper("c1", "p", "base", 300.0)
    n.add_friction("f1", "q", "p", 150.0)
    n.add_friction("f2", "p", "base", 400.0)
    n.add_inerter("b1", "q", "base", 30.0)
    n.add_force_element("act", "q", "ground", 10.0)
    n.prescribe("base", m.MultiSine(components=((0.01, 1.3, 0.2), (0.004, 3.1, 1.0))))
    n.apply_force("q", m.Sine(amplitude=50.0, frequency=0.7))
    out = _result_arrays(core.simulate(n, duration=5.0, x0={"p": 0.002}, v0={"q": -0.05}),
                         "exact:")
    out.update(_result_arrays(core.simulate(n, duration=2.0, method="dop853"), "dop853:"))
    t = np.linspace(0.0, 3.0, 301)
    rec = m.Network()
    rec.add_node("x1")
    rec.add_node("x2")
    rec.add_inerter("b", "x1", "x2", 600.0)
    rec.add_friction("mr", "x1", "x2", 800.0)
    rec.add_spring("ks", "x2", "ground", 5.5e6)
    rec.add_damper("cs", "x2", "ground", 7000.0)
    rec.prescribe("x1", m.Recorded(t, 0.02 * np.sin(2 * np.pi * t)))
    out.update(_result_arrays(core.simulate(rec, duration=2.5), "recorded:"))
    ramp = m.Network()
    ramp.add_node("x1")
    ramp.add_node("x2", mass=5.0)
    ramp.add_friction("mr", "x1", "x2", 20.0)
    ramp.add_spring("ks", "x2", "ground", 1e4)
    ramp.prescribe("x1", m.Ramp(v0=0.05, t0=0.1))
    out.update(_result_arrays(core.simulate(ramp, duration=1.0), "ramp:"))
    return out


def sc_isolator(m):
    s = _sub(m, "systems")
    c = _sub(m, "controllers")
    out = {}
    for f in (310.0, 10.0):
        r = s.run_isolator(s.IsolatorSetup(sai=s.SAIModel(friction=f, model="ideal")),
                           duration=10.0)
        out.update(_result_arrays(r.result, f"f{f}:"))
    out.update(_result_arrays(s.run_isolator(s.IsolatorSetup(device="none"), duration=5.0)
                              .result, "none:"))
    r = s.run_isolator(s.IsolatorSetup(target=c.Target(1500.0), compensator=True, f_max=4000.0,
                                       sai=s.SAIModel(friction=110.0, model="ideal")),
                       duration=5.0)
    out.update(_result_arrays(r.result, "comp:"))
    out.update(_log_arrays(r.log, "comp:log:"))
    return out


def sc_track(m):
    s = _sub(m, "systems")
    c = _sub(m, "controllers")
    out = {}
    r = s.run_track(s.TrackSetup(f_max=4000.0), duration=4.0)
    out.update(_result_arrays(r.result, "plain:"))
    out.update(_log_arrays(r.log, "plain:log:"))
    r = s.run_track(s.TrackSetup(target=c.Target(0.0, 6000.0, 0.0, 4.0), compensator=True,
                                 f_max=4000.0),
                    duration=4.0)
    out.update(_result_arrays(r.result, "comp:"))
    out.update(_log_arrays(r.log, "comp:log:"))
    r = s.run_track(s.TrackSetup(current_drive=True, sample_period=2e-3), duration=3.0)
    out.update(_result_arrays(r.result, "coil:"))
    out.update(_log_arrays(r.log, "coil:log:"))
    return out


def sc_ride(m):
    ride = _sub(m, "ride")
    out = {}
    for ctrl in ("passive", "skyhook", "clipped-optimal", "none"):
        r = ride.run_ride(controller=ctrl, duration=6.0, seed=3)
        out.update(_result_arrays(r.result, f"{ctrl}:"))
    return out


def sc_frame(m):
    st = _sub(m, "structures")
    s = _sub(m, "systems")
    motion = st.kanai_tajimi(duration=6.0, pga=3.0, seed=2)
    out = {}
    for dev in ("sai", "tid", "none"):
        fr = st.ShearFrame(device=dev, masses=(1e5,) * 3, stiffnesses=(1.5e8,) * 3,
                           sai=s.SAIModel(inertance=2e4, friction=2e4, model="ideal"),
                           tid=(2e4, 1e7, 5e4))
        out.update(_result_arrays(st.run_frame(fr, motion).result, f"{dev}:"))
    return out


def sc_batch(m):
    core = _sub(m, "engine.core")
    nets = [_rig_net(m, 0.01 + 0.005 * k, 0.5 + 0.4 * k, 300.0 + 700.0 * k) for k in range(5)]
    out = {}
    for meth in ("exact", "dop853"):
        for k, r in enumerate(core.simulate_batch(nets, duration=2.0, method=meth)):
            out.update(_result_arrays(r, f"{meth}{k}:"))
    return out


def sc_steady(m):
    core = _sub(m, "engine.core")
    rng = np.random.default_rng(7)
    n = 300
    amp, freq = rng.uniform(0.01, 0.03, n), rng.uniform(0.5, 2.0, n)
    bound = 310 + rng.uniform(0, 3000, n)
    out = {}
    o = core.steady_cycle(_rig_net(m), duration=6.0, window=1 / freq, reference="x1",
                          vary={"x1.amplitude": amp, "x1.frequency": freq, "mr.bound": bound})
    out.update(_steady_arrays(o, "drive:"))
    o = core.steady_cycle(_rig_net(m), duration=4.0, window=1.0, reference="x1",
                          vary={"b.b": rng.uniform(300, 900, n), "ks.k": rng.uniform(2e6, 8e6, n),
                                "cs.c": rng.uniform(1e3, 1e4, n)})
    out.update(_steady_arrays(o, "structural:"))
    nets = [_rig_net(m, 0.02, f, b) for f, b in zip(freq[:40], bound[:40])]
    o = core.steady_cycle(nets, duration=4.0, window=1 / freq[:40], reference="x1")
    out.update(_steady_arrays(o, "sequence:"))
    par = _rig_net(m)
    par.add_friction("mr2", "x1", "x2", 200.0)
    o = core.steady_cycle(par, duration=4.0, window=1.0, reference="x1",
                          vary={"mr.bound": rng.uniform(0, 900, 50), "ks.k": rng.uniform(2e6, 8e6, 50)})
    out.update(_steady_arrays(o, "parallel:"))
    return out


def sc_sweep(m):
    sw = _sub(m, "sweep")
    spec = sw.SweepSpec(ranges={"amplitude": "0.01:0.03", "frequency": "0.5:2",
                                "mr_force": "0:3000", "inertance": "400:800"},
                        samples=400, duration=6.0, seed=3)
    res = sw.run_chunk(spec, 0, 400, threads=1)
    out = {f"chunk:{k}": np.asarray(v) for k, v in res.items()}
    spec = sw.SweepSpec(ranges={"frequency": "0.5:2"}, samples=6, duration=3.0, model="ideal")
    out.update({f"ideal:{k}": np.asarray(v) for k, v in sw.run_chunk(spec, 0, 6).items()})
    return out


def sc_identify(m):
    idf = _sub(m, "identify")
    s = _sub(m, "systems")
    rec = idf.synthesize_record(s.SAIModel(mr_force=800.0), amplitude=0.02, frequency=1.0,
                                seed=4, noise=0.01, jitter=0.1, current=0.5)
    kin = idf.fit_kinematics(rec)
    F = idf._simulate_record(rec, kin, s.SAIModel(mr_force=700.0), 2.5e-4)
    return {"record:force": rec.force, "record:x": rec.x1, "simulated": F}


def sc_analysis(m):
    an = _sub(m, "analysis")
    s = _sub(m, "systems")

    def net_at(f):
        return s.isolator_network(s.IsolatorSetup(frequency=f, sai=s.SAIModel(friction=50.0,
                                                                              model="ideal")))

    f = np.array([0.5, 1.0, 2.0])
    H = an.stepped_sine(net_at, f, output="payload", input="base")
    return {"stepped": np.asarray(H)}


SCENARIOS = {k[3:]: v for k, v in dict(globals()).items() if k.startswith("sc_")}


# ------------------------------------------------------------------ timing
def _timers(m, n_batch=2000, n_sweep=20000):
    s = _sub(m, "systems")
    core = _sub(m, "engine.core")
    net = s.rig_network(s.RigSetup(sai=s.SAIModel(mr_force=1000.0)))
    rng = np.random.default_rng(7)
    amp, freq = rng.uniform(0.01, 0.03, n_batch), rng.uniform(0.5, 2.0, n_batch)
    vary = {"x1.amplitude": amp, "x1.frequency": freq, "mr.bound": 310 + rng.uniform(0, 3000, n_batch)}
    bnet = _rig_net(m)
    sw = _sub(m, "sweep")
    spec = sw.SweepSpec(ranges={"amplitude": "0.01:0.03", "frequency": "0.5:2",
                                "mr_force": "0:3000"}, samples=n_sweep, duration=10.0, seed=1,
                        chunk_size=n_sweep)

    def single():
        for _ in range(20):
            core.simulate(net, duration=10.0)

    def batch():
        core.steady_cycle(bnet, duration=10.0, window=1 / freq, reference="x1", vary=vary)

    def sweep():
        sw.run_chunk(spec, 0, n_sweep)

    ride = _sub(m, "ride")

    def passive_ride():
        ride.run_ride(controller="passive", duration=60.0, seed=3)

    def skyhook_ride():  # the compiled law's loop
        ride.run_ride(controller="skyhook", duration=60.0, seed=3)

    return {"single (20 x 10-s rig)": single, "batch (2000 runs)": batch,
            f"sweep chunk ({n_sweep} runs)": sweep, "60-s ride, passive": passive_ride,
            "60-s ride, skyhook": skyhook_ride}


def _bytes_equal(a, b) -> bool:
    a = np.ascontiguousarray(a)
    b = np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other checkout's package folder (src/inerter)")
    ap.add_argument("--pairs", type=int, default=0, help="timing pairs (0: results only)")
    ap.add_argument("--only", default="", help="comma-separated scenarios (default all)")
    ap.add_argument("--threads", type=int, default=0, help="numba threads for the timings")
    args = ap.parse_args(argv)
    if not (args.other / "__init__.py").is_file():
        ap.error(f"{args.other} is not a package folder (no __init__.py)")
    import inerter

    other = _load_other(args.other.resolve())
    names = [n for n in args.only.split(",") if n] or list(SCENARIOS)
    bad = 0
    for name in names:
        t = time.perf_counter()
        a, b = SCENARIOS[name](inerter), SCENARIOS[name](other)
        # outputs this checkout adds (a new result key) are listed, not counted as a
        # difference; one it lost is
        new = sorted(set(a) - set(b))
        keys = sorted(set(b))
        diff = [k for k in keys if k not in a or not _bytes_equal(a[k], b[k])]
        took = time.perf_counter() - t
        if diff:
            bad += 1
            worst = []
            for k in diff[:6]:
                if k in a and k in b and np.shape(a[k]) == np.shape(b[k]):
                    d = np.nanmax(np.abs(np.asarray(a[k], float) - np.asarray(b[k], float)))
                    worst.append(f"{k} (max |diff| {d:.2e})")
                else:
                    worst.append(f"{k} (missing or reshaped)")
            print(f"{name:24s} DIFFERS in {len(diff)}/{len(keys)} arrays: " + "; ".join(worst))
        else:
            extra = f"; {len(new)} new, e.g. {new[0]}" if new else ""
            print(f"{name:24s} bitwise the same ({len(keys)} arrays, {took:.1f} s{extra})")
    if args.pairs:
        import numba

        if args.threads:
            numba.set_num_threads(args.threads)
        ta, tb = _timers(inerter), _timers(other)
        for key in ta:
            ta[key]()
            tb[key]()
            times = np.zeros((args.pairs, 2))
            for p in range(args.pairs):
                for k in ((0, 1) if p % 2 == 0 else (1, 0)):
                    t = time.perf_counter()
                    (ta if k == 0 else tb)[key]()
                    times[p, k] = time.perf_counter() - t
            r = times[:, 0] / times[:, 1]
            print(f"{key:30s} this/other median {np.median(r):.3f} (pairs {args.pairs}, "
                  f"min {times[:, 0].min() * 1e3:.1f} / {times[:, 1].min() * 1e3:.1f} ms)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
