"""Batched controlled runs and sweeps of random excitation (issue 19, items 2-4).

    python benchmarks/bench_sweeps.py              # about 8 minutes on a 2-core machine
    python benchmarks/bench_sweeps.py --quick      # about 2 minutes
    python benchmarks/bench_sweeps.py --repeats 5  # more rounds of the rides' three ways

Rows, side by side in this process (the numba cache warm: compile times are
``bench_control.py``'s and ``bench_startup.py``'s):

* controlled rides: ``inerter sweep --system ride --controller skyhook --seeds 1:N`` (60-s
  rides, all rides of a batch side by side on every core), as rides per second and the
  extrapolated time of 10^4 rides, against the same rides one ``run_ride`` after another
  in this process (the compiled law, one core) and against one ``inerter ride`` process
  per ride (what a shell loop over seeds costs: the interpreter, the imports, loading the
  compiled kernels, the run and its JSON);
* a 500-record structure sweep: the 5-storey frame with the SAI under 500 Kanai-Tajimi
  ground motions (``--system structure --seeds 1:500``) against one ``run_frame`` after
  another.

Each batched row is bitwise its single run (``tests/test_sweep_systems.py``), so only the
time differs.  Quote the ratios.
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_control import _time  # noqa: E402 (the same timer as the single-run benchmark)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer rides and records")
    ap.add_argument("--repeats", type=int, default=3,
                    help="rounds of the three ways of running the rides, taken in turn (each "
                         "way's best round is printed: a slow spell falls on all three)")
    args = ap.parse_args(argv)
    import numpy as np

    from inerter.ride import run_ride
    from inerter.structures import ShearFrame, kanai_tajimi, run_frame
    from inerter.sweep import SweepSpec, run_sweep
    from inerter.systems import SAIModel

    n_rides = 32 if args.quick else 128
    n_single = 4 if args.quick else 8
    n_frames = 100 if args.quick else 500
    T = 60.0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        # warm: the batch driver and the single path (cache loaded, not timed)
        run_sweep(SweepSpec(system="ride", fixed={"controller": "skyhook"}, seeds="1:2",
                            duration=3.0), tmp / "warm.csv")
        run_ride(controller="skyhook", duration=3.0)
        spec = SweepSpec(system="ride", fixed={"controller": "skyhook"},
                         seeds=f"1:{n_rides}", duration=T)
        per_batch = per_loop = per_proc = float("inf")
        same = True
        for r in range(max(1, args.repeats)):  # (the three ways in turn, each its best)
            t_batch, df = _time(lambda r=r: run_sweep(spec, tmp / f"rides{r}.csv"))
            per_batch = min(per_batch, t_batch / n_rides)
            t_loop, rides = _time(lambda: [run_ride(controller="skyhook", seed=s, duration=T)
                                           .metrics() for s in range(1, n_single + 1)])
            per_loop = min(per_loop, t_loop / n_single)
            same = same and all(df["weighted_body_acceleration_rms_m_s2"][k]
                                == rides[k]["weighted_body_acceleration_rms_m_s2"]
                                for k in range(n_single))
            s = 1 + r % 2
            out = tmp / f"r{s}.json"
            cmd = [sys.executable, "-m", "inerter.cli", "ride", "--controller", "skyhook",
                   "--seed", str(s), "--duration", str(T), "--output", str(out)]
            t, _ = _time(lambda c=cmd: subprocess.run(c, check=True, capture_output=True))
            per_proc = min(per_proc, t)
            got = json.loads(out.read_text())["weighted_body_acceleration_rms_m_s2"]
            same = same and got == df["weighted_body_acceleration_rms_m_s2"][s - 1]
        print(f"\ncontrolled rides (skyhook, class C at 20 m/s, {T:g} s, 1-ms samples), "
              f"{n_rides} in the sweep, each way's best of {max(1, args.repeats)} rounds:")
        print(f"  {'way':58s} {'s/ride':>8s} {'rides/s':>8s} {'10^4 rides':>11s}")
        for name, per in (("inerter sweep --system ride (batched, every core)", per_batch),
                          ("run_ride one after another, this process", per_loop),
                          ("one `inerter ride` process per seed", per_proc)):
            print(f"  {name:58s} {per:8.3f} {1 / per:8.2f} {1e4 * per / 60:9.1f} min")
        print(f"  the batch: {per_loop / per_batch:.1f}x cheaper per ride than the loop, "
              f"{per_proc / per_batch:.0f}x cheaper than a process per ride; rows equal "
              f"their single runs: {same}")

        frame = ShearFrame(device="sai", sai=SAIModel(inertance=2e4, friction=2e4,
                                                      model="ideal"))
        fspec = SweepSpec(system="structure", fixed={"device": "sai"},
                          seeds=f"1:{n_frames}", duration=20.0)
        # warm, as for the rides: a cold cache would put the frame batch's compile (about
        # half a minute) into its time
        run_sweep(SweepSpec(system="structure", fixed={"device": "sai"}, seeds="1:2",
                            duration=1.0), tmp / "warm_frames.csv")
        run_frame(frame, kanai_tajimi(duration=1.0, pga=3.0, seed=1))
        t_fb, fdf = _time(lambda: run_sweep(fspec, tmp / "frames.csv"))
        k_loop = max(4, n_frames // 25)
        t_fl, fr = _time(lambda: [run_frame(frame, kanai_tajimi(duration=20.0, pga=3.0, seed=s))
                                  .summary() for s in range(1, k_loop + 1)])
        same_f = all(fdf["peak_drift_m_1"][k] == fr[k]["peak_drift_m"][0]
                     for k in range(k_loop))
        print(f"\n{n_frames}-record structure sweep (5 storeys, SAI at storey 1, Kanai-Tajimi "
              "20 s, 3 m/s^2):")
        print(f"  sweep, batched: {t_fb:.1f} s ({t_fb / n_frames * 1e3:.0f} ms a record); "
              f"run_frame one after another: {t_fl / k_loop * 1e3:.0f} ms a record "
              f"({t_fl / k_loop * n_frames:.0f} s for all, scaled from {k_loop}); "
              f"batch {t_fl / k_loop / (t_fb / n_frames):.1f}x faster; rows equal: {same_f}; "
              f"median peak drift {np.median(fdf['peak_drift_m_1']) * 1e3:.2f} mm")


if __name__ == "__main__":
    main()
