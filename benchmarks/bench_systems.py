"""Benchmarks of the systems built on the engine, side by side with scipy in one process.

* isolation: 20 s of the SDOF isolator with the SAI and 310 N friction (paper eq. 10),
  against ``solve_ivp`` with events (``scipy_reference.solve_sdof_scipy``), errors against
  a tight-tolerance reference; OpenSees (``opensees_reference``) where openseespy imports.
* tracking: a 10-s inertance-tracking run (nonlinear model + compensator, 1 kHz
  controller) against the same closed loop in ``solve_ivp``: one call per held sample,
  with events for the stick/slip switches inside it.
* identification: the joint fit of four 4-cycle records (a slow friction record and three
  at 0.5–1 Hz, 1 kHz sampling) with the engine, and the same fit with the model evaluated
  by ``solve_ivp`` with events.
* ride: the quarter car on a class C road, 60 s at 0 A and 5 s under skyhook, against the
  same car in ``solve_ivp`` with events (the skyhook loop held per 1 ms sample).

Quote the ratios, not the seconds.  Usage: ``python benchmarks/bench_systems.py``.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

HERE = Path(__file__).resolve().parent
from inerter.testing import scipy_reference as ref  # noqa: E402
from inerter.testing import opensees_reference as ops_ref  # noqa: E402


def timed(fn, repeat=3):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def bench_isolation():
    from inerter.systems import IsolatorSetup, SAIModel, run_isolator

    setup = IsolatorSetup(sai=SAIModel(inertance=600.0, friction=310.0, model="ideal"))
    run_isolator(setup, duration=20.0)
    t_in, r = timed(lambda: run_isolator(setup, duration=20.0))
    exact = ref.solve_sdof_scipy(t_end=20.0, t_eval=r.time, rtol=1e-13, atol=1e-15)
    scale = np.max(np.abs(exact["x"]))
    rows = [("inerter", t_in, np.max(np.abs(r.result.node("payload")[0] - exact["x"])) / scale)]
    for method, rtol in (("DOP853", 1e-8), ("DOP853", 1e-10), ("LSODA", 1e-8), ("RK45", 1e-8)):
        t_s, s = timed(lambda: ref.solve_sdof_scipy(t_end=20.0, t_eval=r.time, method=method,
                                                    rtol=rtol, atol=rtol * 1e-3), 2)
        rows.append((f"solve_ivp {method} + events, rtol {rtol:g}", t_s,
                     np.max(np.abs(s["x"] - exact["x"])) / scale))
    why = ops_ref.unavailable()
    if why is None:
        # friction as a stiff ElasticPP stick: the usual 1 ms, and a 10x finer step with a
        # 10x stiffer stick (the regularisation, not the step, sets the error)
        for dt, k_stick in ((1e-3, 1e8), (1e-4, 1e9)):
            t_s, s = timed(lambda: ops_ref.solve_sdof_opensees(t_end=20.0, dt=dt, k_stick=k_stick),
                           1)
            x = ops_ref.on_grid(s["t"], s["x"], r.time)
            rows.append((f"OpenSees Newmark {dt * 1e3:g} ms, ElasticPP stick {k_stick:g} N/m", t_s,
                         np.max(np.abs(x - exact["x"])) / scale if s["ok"] else float("nan")))
    else:
        print(f"  (OpenSees skipped: openseespy does not import here: {why})")
    return "SDOF isolator, 20 s, f = 310 N", rows


def _scipy_tracking(bstar=3000.0, friction=50.0, b=600.0, k=5.5e6, c=7000.0, A=0.02, f=1.0,
                    fmax=4000.0, cmax=4000.0, period=1e-3, t_end=10.0):
    """The tracking closed loop (nonlinear SAI + compensator) with solve_ivp, sample by sample."""
    w = 2 * math.pi * f
    v1 = lambda t: A * w * math.cos(w * t)  # noqa: E731
    a1 = lambda t: -A * w * w * math.sin(w * t)  # noqa: E731
    x1 = lambda t: A * math.sin(w * t)  # noqa: E731
    y = np.array([0.0, 0.0])
    mode = 1
    forces = []
    nfev = 0
    for kk in range(int(round(t_end / period))):
        t0 = kk * period
        da, dv = a1(t0), v1(t0)
        sgn = 1.0 if dv > 0 else (-1.0 if dv < 0 else 0.0)
        u = min(max(((bstar - b) * da) * sgn - friction, 0.0), fmax) if sgn else 0.0
        F = friction + u
        fcom = min(max(b * da + F * sgn - bstar * da, -cmax), cmax)
        forces.append(k * y[0] + c * y[1] - fcom)
        t = t0
        t1 = t0 + period
        while t < t1 - 1e-15:
            if mode != 0:
                def rhs(tt, yy, s=mode):
                    return [yy[1], (b * a1(tt) + s * F - k * yy[0] - c * yy[1]) / b]

                def ev(tt, yy, s=mode):
                    return v1(tt) - yy[1]
                ev.terminal, ev.direction = True, -mode
            else:
                off = x1(t) - y[0]

                def rhs(tt, yy):
                    return [v1(tt), a1(tt)]

                def ev(tt, yy, off=off):
                    return F - abs(k * (x1(tt) - off) + c * v1(tt))
                ev.terminal, ev.direction = True, -1
            sol = solve_ivp(rhs, (t, t1), y, events=ev, rtol=1e-10, atol=1e-13, method="DOP853")
            nfev += sol.nfev
            t, y = sol.t[-1], sol.y[:, -1].copy()
            if sol.status == 1:
                if mode != 0:
                    y[1] = v1(t)
                    phi = k * y[0] + c * v1(t)
                    mode = 0 if abs(phi) < F else -mode
                else:
                    mode = 1 if k * y[0] + c * y[1] > 0 else -1
    return np.array(forces), nfev


def bench_tracking():
    from inerter.controllers import Target
    from inerter.systems import SAIModel, TrackSetup, run_track

    setup = TrackSetup(target=Target(3000.0), sai=SAIModel(friction=50.0), compensator=True)
    run_track(setup, duration=10.0)
    t_in, r = timed(lambda: run_track(setup, duration=10.0))
    t_s, (F_s, _) = timed(lambda: _scipy_tracking(), 1)
    F = r.force[:-1]
    err = np.max(np.abs(F - F_s)) / np.max(np.abs(F_s))
    return "inertance tracking, 10 s, nonlinear + compensator", [
        ("inerter", t_in, 0.0), ("solve_ivp DOP853 + events per held sample", t_s, err)]


def bench_identification():
    from inerter.identify import fit_rig, identify_friction, synthesize_record
    from inerter.systems import SAIModel

    slow = synthesize_record(SAIModel(friction=310.0), amplitude=0.01, frequency=0.1, cycles=4,
                             start=0.0, current=0.0, name="slow.csv", seed=1)
    cases = [(0.5, 0.5, 2000.0), (0.5, 1.0, 2000.0), (1.0, 1.0, 3300.0)]
    recs = [synthesize_record(SAIModel(friction=310.0, mr_force=F), amplitude=0.02, frequency=f,
                              cycles=4, start=0.0, current=c, name=f"r{k}.csv", seed=5 + k)
            for k, (c, f, F) in enumerate(cases)]
    t0 = time.perf_counter()
    fe = identify_friction(slow)
    fit = fit_rig(recs, friction=fe.friction, initial={"screw_stiffness": 4e6, "screw_damping": 5e3})
    t_in = time.perf_counter() - t0

    # the same least-squares problem with the model evaluated by solve_ivp + events
    from scipy import optimize

    levels = sorted({r.current for r in recs})

    def resid(p):
        ks, cs, off = p[:3]
        out = []
        for rec, (c, f, _) in zip(recs, cases):
            F = p[3 + levels.index(c)]
            s = ref.solve_rig_scipy(frequency=f, bound=fe.friction + F, stiffness=ks, damping=cs,
                                    t_end=float(rec.time[-1]), t_eval=rec.time, rtol=1e-8,
                                    atol=1e-11)
            m = rec.time >= 1.0
            out.append((s["force"] + off - rec.force)[m])
        return np.concatenate(out)

    t0 = time.perf_counter()
    x0 = [4e6, 5e3, 0.0, 1500.0, 2500.0]
    sol = optimize.least_squares(resid, x0, x_scale="jac", diff_step=1e-6)
    t_s = time.perf_counter() - t0
    ks_err = abs(fit.values["screw_stiffness_N_per_m"] - 5.5e6) / 5.5e6
    ks_err_s = abs(sol.x[0] - 5.5e6) / 5.5e6
    return "joint fit, 4 records (k_s error vs truth)", [
        ("inerter (engine in the cost function)", t_in, ks_err),
        ("least_squares over solve_ivp + events", t_s, ks_err_s)]


def _scipy_quarter_car(car, road_t, road_z, t_end, law=None, period=1e-3):
    """The quarter car with the ideal SAI in solve_ivp with events; ``law(t, y) -> T_d``
    runs as a zero-order-held controller (per sample solve_ivp calls), None = 0 A."""
    from scipy.interpolate import CubicSpline

    sp = CubicSpline(road_t, road_z)
    spv = sp.derivative()
    mb, mw, k, c, kt = car.sprung_mass, car.unsprung_mass, car.stiffness, car.damping, car.tyre_stiffness
    b, f0 = car.sai.inertance, car.sai.friction
    M = np.array([[mb + b, -b], [-b, mw + b]])
    Mi = np.linalg.inv(M)

    def slip_rhs(t, y, s, F):
        zb, vb, zw, vw = y
        x1, dv = zb - zw, vb - vw
        fb = -k * x1 - c * dv - s * F
        fw = k * x1 + c * dv + s * F - kt * (zw - sp(t))
        ab, aw = Mi @ np.array([fb, fw])
        return [vb, ab, vw, aw]

    def stick_acc(t, y):
        zb, vb, zw, vw = y
        a = -kt * (zw - sp(t)) / (mb + mw)
        phi = -k * (zb - zw) - mb * a
        return a, phi

    y = np.zeros(4)
    mode = 0
    t = 0.0
    out_t, out_ab = [], []
    steps = [t_end] if law is None else list(np.arange(period, t_end + 0.5 * period, period))
    F = f0
    for t1 in steps:
        if law is not None:
            F = f0 + min(max(law(t, y) * np.sign(y[1] - y[3]) - f0, 0.0), car.f_max)
        while t < t1 - 1e-13:
            if mode == 0:
                a, phi = stick_acc(t, y)
                if abs(phi) >= F:
                    mode = 1 if phi > 0 else -1
                    continue

                def rhs(tt, yy):
                    a_, _ = stick_acc(tt, yy)
                    return [yy[1], a_, yy[3], a_]

                def ev(tt, yy):
                    return F - abs(stick_acc(tt, yy)[1])
                ev.terminal, ev.direction = True, -1
                sol = solve_ivp(rhs, (t, t1), y, events=ev, rtol=1e-9, atol=1e-12, method="DOP853",
                                dense_output=True)
            else:
                def ev(tt, yy, s_, F_):
                    return yy[1] - yy[3]
                ev.terminal, ev.direction = True, -mode
                sol = solve_ivp(slip_rhs, (t, t1), y, args=(mode, F), events=ev, rtol=1e-9,
                                atol=1e-12, method="DOP853", dense_output=True)
            t, y = sol.t[-1], sol.y[:, -1].copy()
            if sol.status == 1:
                if mode != 0:
                    v = ((mb + b) * y[1] + (mw + b) * y[3] - b * (y[1] + y[3])) / (mb + mw)
                    y[1] = y[3] = v
                    _, phi = stick_acc(t, y)
                    mode = 0 if abs(phi) < F else -mode
                else:
                    mode = 1 if stick_acc(t, y)[1] > 0 else -1
        out_t.append(t)
    return y


def bench_ride():
    from inerter.ride import QuarterCar, run_ride
    from inerter.excitation import iso8608_road

    car = QuarterCar()
    rows = []
    for controller, T in (("passive", 60.0), ("skyhook", 5.0)):
        prof = iso8608_road("C", length=max(1000.0, 20 * T), seed=1)
        sig = prof.signal(20.0, T, 1e-3)
        run_ride(car, controller=controller, duration=T, road=sig)
        t_in, r = timed(lambda: run_ride(car, controller=controller, duration=T, road=sig), 1)
        law = None if controller == "passive" else (lambda t, y: 2500.0 * y[1])
        t_s, y = timed(lambda: _scipy_quarter_car(car, sig.time, sig.values, T, law), 1)
        zb_in = r.result.node("body")[0][-1]
        err = abs(zb_in - y[0]) / np.max(np.abs(r.result.node("body")[0]))
        rows.append((f"inerter, {controller}, {T:g} s", t_in, 0.0))
        rows.append((f"solve_ivp DOP853 + events, {controller}, {T:g} s (final body error)", t_s, err))
    return "quarter car, class C, 20 m/s", rows


def main():
    for bench in (bench_isolation, bench_tracking, bench_identification, bench_ride):
        title, rows = bench()
        print(f"\n{title}")
        print(f"  {'solver':64s} {'time ratio':>11s} {'rel. error':>11s}")
        base = rows[0][1]
        for name, t, e in rows:
            if name.startswith("inerter"):
                base = t
            print(f"  {name:64s} {t / base:10.1f}x {e:11.2e}")


if __name__ == "__main__":
    main()
