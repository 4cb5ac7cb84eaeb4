"""A/B of the batch kernel: this checkout against another one, in one process.

Timings on a shared machine drift by tens of per cent within minutes, so comparing two
versions of the kernel in two processes, one after the other, says little.  This loads
the other checkout's package under another name (``inerter_other``; its numba cache is
its own), then times the two ``steady_cycle`` batches alternately, pair after pair, and
reports the median of the pairs' ratios.  It also says whether the results are bitwise
the same.

    git worktree add /tmp/base HEAD~1        # the version to compare with
    python benchmarks/ab_batch.py /tmp/base/src/inerter --pairs 15 [--stuck]

(The first call of each version loads, or compiles, its kernel; it is not timed.)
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
    from inerter_other.engine.core import steady_cycle

    return mod, steady_cycle


def _rig(mod):
    n = mod.Network()
    n.add_node("x1")
    n.add_node("x2")
    n.add_inerter("b", "x1", "x2", 600.0)
    n.add_friction("mr", "x1", "x2", 1310.0)
    n.add_spring("ks", "x2", "ground", 5.5e6)
    n.add_damper("cs", "x2", "ground", 7000.0)
    n.prescribe("x1", mod.Sine(amplitude=0.02, frequency=1.0))
    return n


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("other", type=Path, help="the other checkout's package folder (src/inerter)")
    ap.add_argument("--runs", type=int, default=2000)
    ap.add_argument("--pairs", type=int, default=15)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--stuck", action="store_true", help="bounds so high that nothing slips")
    args = ap.parse_args(argv)
    if not (args.other / "__init__.py").is_file():
        ap.error(f"{args.other} is not a package folder (no __init__.py)")
    import numba

    import inerter
    from inerter.engine.core import steady_cycle

    other, steady_other = _load_other(args.other.resolve())
    numba.set_num_threads(args.threads)
    n = args.runs
    rng = np.random.default_rng(7)
    amp, freq = rng.uniform(0.01, 0.03, n), rng.uniform(0.5, 2.0, n)
    bound = np.full(n, 1e9) if args.stuck else 310 + rng.uniform(0, 3000, n)
    vary = {"x1.amplitude": amp, "x1.frequency": freq, "mr.bound": bound}
    nets = (_rig(inerter), _rig(other))
    fns = (steady_cycle, steady_other)

    def run(k):
        return fns[k](nets[k], duration=10.0, window=1 / freq, reference="x1", vary=vary)

    outs = [run(0), run(1)]
    times = np.zeros((args.pairs, 2))
    for p in range(args.pairs):
        for k in (0, 1) if p % 2 == 0 else (1, 0):
            t = time.perf_counter()
            run(k)
            times[p, k] = (time.perf_counter() - t) / n * 1e6
    same = all(np.array_equal(outs[0][key], outs[1][key], equal_nan=True) for key in outs[0])
    worst = max(float(np.nanmax(np.abs(outs[0][key] - outs[1][key])
                                / np.maximum(np.abs(outs[1][key]), 1e-300)))
                for key in ("peak_force_N", "rms_force_N", "dissipated_energy_J"))
    print(f"this checkout : min {times[:, 0].min():.1f}  median {np.median(times[:, 0]):.1f} us/run")
    print(f"other checkout: min {times[:, 1].min():.1f}  median {np.median(times[:, 1]):.1f} us/run")
    print(f"this / other, median of {args.pairs} pairs: {np.median(times[:, 0] / times[:, 1]):.3f}")
    print("results: bitwise the same" if same else f"results differ (worst relative {worst:.1e})")


if __name__ == "__main__":
    main()
