"""Benchmark: the cost of the exact kernel's event path, one step at a time.

The batch's "one event" figure (``run_all.py``) is a difference of two noisy batch
timings.  This measures the event path directly: the steps of the 10-s rig case (1 Hz,
20 mm, 1310 N) are taken once to collect the states at their starts, then the steps with
an event, and some without, are redone many times by ``_interval`` (the path a lane
takes when its step has an event).  Times per step, in ns; best of 15.  (The data is in
cache here.  Reading 256 KB of other memory before each step, as the batch's other lanes
do, added little beyond the noise of such a measurement, so it is not a row.)

Usage: ``python benchmarks/bench_events.py``
"""
from __future__ import annotations

import importlib.util
import time
from pathlib import Path

import numpy as np

_spec = importlib.util.spec_from_file_location("bench_rig", Path(__file__).resolve().parent
                                               / "bench_rig.py")
bench_rig = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bench_rig)


def _collect(n_steps=4000, h=1e-3):
    from inerter import compile_network
    from inerter.engine._exact import layout as exl
    from inerter.engine._exact import run as exr
    from inerter.engine.solvers import Exact

    sys_ = compile_network(bench_rig.rig_network())
    ws = Exact().workspace(sys_, h)
    na, ng = ws.layout.na, ws.layout.ng
    z = np.zeros(na)
    modes = np.zeros(ng, dtype=np.int64)
    counters = np.zeros(4, dtype=np.int64)
    s = exr.lane_init(0, z, modes, np.zeros(2 * sys_.n_free), sys_.kernel_bounds(sys_.bounds),
                      np.zeros(len(sys_.actuators)), 0.0, ws, counters)
    en, met = np.zeros(8), np.zeros(exl.N_MET)
    steps = {True: ([], [], [], []), False: ([], [], [], [])}
    for i in range(n_steps):
        z0, m0, s0, c0 = z.copy(), modes.copy(), s, counters[0]
        s = exr.interval(0, z, modes, s, i * h, (i + 1) * h, ws, en, False, met, False, counters)
        for lst, v in zip(steps[bool(counters[0] > c0)], (z0, m0, s0, i * h)):
            lst.append(v)
    return ws, {k: tuple(np.array(a) for a in v) for k, v in steps.items()}


def _driver():
    from numba import njit

    from inerter.engine._exact import layout as exl
    from inerter.engine._exact import run as exr

    @njit
    def drive(own, Z, M, S, T, h, reps, do_met, call):
        ws = exl.borrowed(own)  # (as the batch hands it out)
        z = np.empty(Z.shape[1])
        modes = np.empty(M.shape[1], dtype=np.int64)
        en = np.zeros(8)
        met = np.zeros(exl.N_MET)
        counters = np.zeros(4, dtype=np.int64)
        acc = 0.0
        for _ in range(reps):
            for j in range(Z.shape[0]):
                for c in range(Z.shape[1]):
                    z[c] = Z[j, c]
                for c in range(M.shape[1]):
                    modes[c] = M[j, c]
                if call:
                    acc += exr.interval(0, z, modes, S[j], T[j], T[j] + h, ws, en, False, met,
                                        do_met, counters)
        own.slot_code[0, 0] = ws.slot_code[0, 0]
        return acc

    return drive


def event_path_costs(h=1e-3):
    """{name: ns per step} for event-free steps, event steps and in-window event steps
    (window integrals and peaks too), and the number of event steps."""
    ws, steps = _collect(h=h)
    drive = _driver()

    def per_step(key, reps, do_met):
        Z, M, S, T = steps[key]
        if not key:
            Z, M, S, T = Z[:400], M[:400], S[:400], T[:400]
        out = []
        for call in (True, False):  # minus the loop alone
            drive(ws, Z[:2], M[:2], S[:2], T[:2], h, 1, do_met, call)
            best = np.inf
            for _ in range(15):
                t = time.perf_counter()
                drive(ws, Z, M, S, T, h, reps, do_met, call)
                best = min(best, time.perf_counter() - t)
            out.append(best / (reps * len(Z)) * 1e9)
        return out[0] - out[1]

    return {
        "event-free step": per_step(False, 50, False),
        "event step": per_step(True, 1000, False),
        "event step in the window": per_step(True, 1000, True),
        "n_event_steps": len(steps[True][0]),
    }


def main():
    t = time.perf_counter()
    costs = event_path_costs()
    print(f"exact event path, 10-s rig case ({costs.pop('n_event_steps')} event steps; "
          f"{time.perf_counter() - t:.0f} s with compile)")
    for k, v in costs.items():
        print(f"  {k:32s} {v:8.0f} ns")


if __name__ == "__main__":
    main()
