"""The MR-damper models of ``inerter.mrmodels`` against the same models in plain scipy.

A scipy user evaluates a Spencer or Bouc-Wen model with ``solve_ivp`` on the record's
interpolated motion and fits it with ``least_squares``.  This runs both on the same
record (the first 4 s of the real damper record where ``../shared/data`` is beside the
checkout, else a synthetic one): the time of one model evaluation, the errors of each
against a tight reference, and the whole Spencer fit with the compiled loop beside the
same fit's cost with the scipy evaluation (its evaluations times their count: running
it would take the better part of an hour), and the fit searching every parameter (before
variable projection solved the linear ones exactly).  The first call's compile time is printed.

Quote the ratios, not the seconds.  Usage: ``python benchmarks/bench_mrmodels.py``.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

import inerter.mrmodels as mm
from inerter.io import Record, read_record
from inerter.mrmodels import MODELS, auto_substeps, fit_model, model_force

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "mr-damper" / "ranran_50.csv"
REAL_MAP = "time_s=t,displacement_m=D*0.01,velocity_m_s=V*0.01,voltage_V=Y,force_N=F"


def _record(seconds=4.0):
    if DATA.exists():
        r = read_record(DATA, columns=REAL_MAP)
        k = int(seconds * r.sample_rate)
        return Record(r.name, r.time[:k], r.x1[:k], r.force[:k], velocity=r.velocity[:k],
                      voltage=r.voltage[:k]), "real record (first 4 s)"
    fs = 3000.0
    t = np.arange(int(seconds * fs)) / fs
    rng = np.random.default_rng(0)
    x = np.convolve(rng.standard_normal(t.size), np.ones(60) / 60, "same") * 0.02
    v = np.gradient(x, t)
    volt = np.where((t % 0.5) < 0.25, 0.0, 2.25)
    return Record("synthetic", t, x, model_force("spencer", {}, t, x, v, volt), velocity=v,
                  voltage=volt), "synthetic record"


def scipy_spencer(p, t, x, v, volt, rtol=1e-6):
    """The Spencer model as a scipy user writes it: solve_ivp on the interpolated drive."""
    c0a, c0b, k0, c1a, c1b, k1, x0, aa, ab, gam, bet, A, eta = p

    def rhs(s, q):
        u, y, z = q
        xs, vs, cs = np.interp(s, t, x), np.interp(s, t, v), np.interp(s, t, volt)
        c0, c1, al = c0a + c0b * u, c1a + c1b * u, aa + ab * u
        yd = (al * z + c0 * vs + k0 * (xs - y)) / (c0 + c1)
        w = vs - yd
        return [-eta * (u - cs), yd, -gam * abs(w) * z * abs(z) - bet * w * z * z + A * w]

    sol = solve_ivp(rhs, (t[0], t[-1]), [volt[0], x[0], 0.0], t_eval=t, rtol=rtol,
                    atol=1e-9 * rtol, max_step=t[1] - t[0])
    u, y, z = sol.y
    c0, c1, al = c0a + c0b * u, c1a + c1b * u, aa + ab * u
    yd = (al * z + c0 * v + k0 * (x - y)) / (c0 + c1)
    return c1 * yd + k1 * (x - x0)


def main():
    rec, what = _record()
    t, x, v, c = rec.time, rec.x1, rec.velocity, rec.voltage
    p = np.array(MODELS["spencer"].start)
    t0 = time.perf_counter()
    model_force("spencer", p, t[:10], x[:10], v[:10], c[:10])
    compile_s = time.perf_counter() - t0
    ref = model_force("spencer", p, t, x, v, c, substeps=32)
    peak = np.max(np.abs(ref))
    print(f"Spencer model, {what}: {t.size} samples at {rec.sample_rate:.0f} Hz "
          f"(first call, compile or cache load: {compile_s:.1f} s)")
    rows = []
    for n_sub in (4, None):
        best = np.inf
        for _ in range(5):
            t1 = time.perf_counter()
            f = model_force("spencer", p, t, x, v, c, substeps=n_sub)
            best = min(best, time.perf_counter() - t1)
        label = n_sub or auto_substeps("spencer", p, t, v, c)
        rows.append((f"inerter compiled RK4, {label} substeps" + ("" if n_sub else " (auto)"), best,
                     np.max(np.abs(f - ref)) / peak))
    for rtol in (1e-4, 1e-6):
        t1 = time.perf_counter()
        f = scipy_spencer(p, t, x, v, c, rtol=rtol)
        rows.append((f"scipy solve_ivp RK45, rtol {rtol:g}", time.perf_counter() - t1,
                     np.max(np.abs(f - ref)) / peak))
    base = rows[1][1]
    print(f"  {'one evaluation':48s} {'time':>10s} {'ratio':>8s} {'error/peak':>11s}")
    for name, s, e in rows:
        print(f"  {name:48s} {s * 1e3:8.1f}ms {s / base:7.1f}x {e:11.1e}")
    n = t.size
    kw = dict(train=slice(0, int(0.6 * n)), validate=slice(int(0.6 * n), n), starts=1)
    real, count = mm._evaluate, []

    def counted(*a, **k):
        count.append(1)
        return real(*a, **k)

    mm._evaluate = counted
    try:
        fit = fit_model("spencer", rec, **kw)
        evals = len(count)
        linear, mm._LINEAR = mm._LINEAR, {m: ((), None) for m in MODELS}
        try:  # (the search over every parameter: the fit before variable projection)
            plain = fit_model("spencer", rec, **kw)
        finally:
            mm._LINEAR = linear
    finally:
        mm._evaluate = real
    print(f"  whole Spencer fit (60 % / 40 %), inerter: {fit.fit_time_s:.1f} s, {evals} "
          f"evaluations, NRMSE {fit.nrmse_train:.4f} train / {fit.nrmse_validation:.4f} "
          "validation")
    print(f"  the same fit searching every parameter (no variable projection): "
          f"{plain.fit_time_s:.1f} s, {plain.fit_time_s / fit.fit_time_s:.1f}x, NRMSE "
          f"{plain.nrmse_train:.4f} / {plain.nrmse_validation:.4f}")
    scipy_fit = evals * rows[-1][1] * 0.6
    print(f"  the same fit with the scipy evaluation (rtol 1e-6, {evals} evaluations of "
          f"60 % of the record): about {scipy_fit / 60:.0f} min, "
          f"{scipy_fit / fit.fit_time_s:.0f}x")

if __name__ == "__main__":
    main()
