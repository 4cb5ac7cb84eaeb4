"""Cold start (issue 21): what a new user waits for, measured with an empty numba cache.

    python benchmarks/bench_startup.py            # about 5 minutes on a 2-core machine
    python benchmarks/bench_startup.py --quick    # without the two reproduce runs
    python benchmarks/bench_startup.py --json startup.json

Each figure is one fresh process with its own empty ``NUMBA_CACHE_DIR`` (so it compiles
exactly what it needs): ``import inerter``; the first rig ``simulate`` (the exact
kernel); the first ``steady_cycle`` (the batched lanes kernel); the first and the second
``inerter reproduce`` (cold, then warm on the cache the first filled).  The cold
reproduce also records every compilation numba does (``numba:compile`` events): the
function, its signature and the seconds it took by itself (its callees' own
compilations taken out), largest first, so that every later change to the compile cost
is judged by these numbers.

The machine is noisy: compare the ratios of runs made side by side.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

SNIPPETS = {
    "import inerter": "import inerter",
    "first simulate (rig, exact kernel)":
        "from inerter.systems import RigSetup, run_rig; run_rig(RigSetup(), duration=2.0)",
    "first steady_cycle (batched lanes kernel)":
        "from inerter.engine.core import steady_cycle; "
        "from inerter.systems import RigSetup, rig_network; "
        "steady_cycle(rig_network(RigSetup()), duration=2.0, window=1.0, reference='x1')",
}

#: run in the cold reproduce's process: every compilation, timed by itself
_RECORD = r"""
import json, sys, time
from numba.core import event

stack, rows = [], []


class Listener(event.Listener):
    def on_start(self, ev):
        stack.append([time.perf_counter(), 0.0])

    def on_end(self, ev):
        t0, inner = stack.pop()
        took = time.perf_counter() - t0
        if stack:
            stack[-1][1] += took
        d = ev.data["dispatcher"]
        name = f"{d.py_func.__module__}.{d.py_func.__qualname__}"
        rows.append({"function": name, "signature": str(ev.data["args"]),
                     "seconds": took - inner, "inclusive_seconds": took})


event.register("numba:compile", Listener())
from inerter.cli import cli

try:
    cli.main(args=["reproduce", "--output", sys.argv[1]], standalone_mode=False)
finally:
    with open(sys.argv[2], "w") as f:
        json.dump(rows, f)
"""


def _fresh(code_args, cache) -> float:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache)
    start = time.perf_counter()
    subprocess.run([sys.executable, *code_args], env=env, check=True, capture_output=True,
                   text=True)
    return time.perf_counter() - start


def measure(quick: bool = False) -> dict:
    out = {"seconds": {}, "compilations": []}
    for name, code in SNIPPETS.items():
        with tempfile.TemporaryDirectory() as cache:
            out["seconds"][name] = _fresh(["-c", code], cache)
            print(f"{name:45s} {out['seconds'][name]:7.1f} s", flush=True)
    if not quick:
        with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as work:
            log = os.path.join(work, "compilations.json")
            cold = _fresh(["-c", _RECORD, os.path.join(work, "r1"), log], cache)
            warm = _fresh(["-m", "inerter.cli", "reproduce", "--output",
                           os.path.join(work, "r2")], cache)
            with open(log) as f:
                rows = sorted(json.load(f), key=lambda r: -r["seconds"])
        out["seconds"]["first inerter reproduce (empty cache)"] = cold
        out["seconds"]["second inerter reproduce (cache filled)"] = warm
        out["compilations"] = rows
        print(f"{'first inerter reproduce (empty cache)':45s} {cold:7.1f} s")
        print(f"{'second inerter reproduce (cache filled)':45s} {warm:7.1f} s")
        total = sum(r["seconds"] for r in rows)
        print(f"\n{len(rows)} compilations, {total:.1f} s by themselves; the largest:")
        print(f"{'seconds':>8}  function  [signature]")
        for r in rows[:25]:
            sig = r["signature"] if len(r["signature"]) < 90 else r["signature"][:87] + "..."
            print(f"{r['seconds']:8.2f}  {r['function']}  {sig}")
        per = {}
        for r in rows:
            per.setdefault(r["function"], []).append(r)
        many = {k: v for k, v in per.items() if len(v) > 1}
        if many:
            print("\nfunctions compiled for more than one signature:")
            for k, v in sorted(many.items(), key=lambda kv: -sum(r["seconds"] for r in kv[1])):
                print(f"  {len(v)} x {k}: {sum(r['seconds'] for r in v):.2f} s")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="skip the two reproduce runs")
    ap.add_argument("--json", default=None, help="also write the figures to this JSON file")
    args = ap.parse_args(argv)
    out = measure(args.quick)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
