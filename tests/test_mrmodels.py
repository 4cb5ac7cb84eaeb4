"""Motion-driven MR-damper models (Bingham, Bouc-Wen, Spencer) against an independent
scipy integration of the same equations, parameter recovery, and the real record."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

from inerter import InerterValueError
from inerter.io import Record, read_record
from inerter.mrmodels import MODELS, auto_substeps, fit_model, model_force, nrmse

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "mr-damper" / "ranran_50.csv"
REAL_MAP = "time_s=t,displacement_m=D*0.01,velocity_m_s=V*0.01,voltage_V=Y,force_N=F"


def _drive(fs=3000.0, T=1.0):
    """A two-tone motion (5 mm) and a voltage switched at 0.4 s, sampled at ``fs``."""
    t = np.arange(int(T * fs) + 1) / fs
    w1, w2 = 2 * np.pi * 2.0, 2 * np.pi * 7.0
    x = 0.004 * np.sin(w1 * t) + 0.001 * np.sin(w2 * t + 0.3)
    v = 0.004 * w1 * np.cos(w1 * t) + 0.001 * w2 * np.cos(w2 * t + 0.3)
    volt = np.where(t < 0.4, 0.0, 2.25)
    return t, x, v, volt


def _reference(model, p, t, x, v, volt):
    """The model's ODEs written out again and integrated by scipy (DOP853, tight), the
    drive interpolated linearly between samples as the engine does."""
    ip = lambda arr: (lambda s: np.interp(s, t, arr))  # noqa: E731
    X, Vv, C = ip(x), ip(v), ip(volt)
    name = dict(zip(MODELS[model].params, p))
    eta = name["eta"]
    if model == "spencer":
        def rhs(s, q):
            u, y, z = q
            xs, vs = X(s), Vv(s)
            c0, c1 = name["c0a"] + name["c0b"] * u, name["c1a"] + name["c1b"] * u
            al = name["alpha_a"] + name["alpha_b"] * u
            yd = (al * z + c0 * vs + name["k0"] * (xs - y)) / (c0 + c1)
            w = vs - yd
            zd = -name["gamma"] * abs(w) * z * abs(z) - name["beta"] * w * z**2 + name["A"] * w
            return [-eta * (u - C(s)), yd, zd]
        q0 = [volt[0], x[0], 0.0]
    elif model == "dahl":
        def rhs(s, q):
            u, _, z = q
            w = Vv(s)
            return [-eta * (u - C(s)), w, name["sigma"] * (w - abs(w) * z)]
        q0 = [volt[0], x[0], 0.0]
    elif model == "lugre":
        def g(w, u):
            fc, fs = name["fca"] + name["fcb"] * u, name["fsa"] + name["fsb"] * u
            return fc + (fs - fc) * np.exp(-(w / name["vs"]) ** 2)

        def rhs(s, q):
            u, _, z = q
            w = Vv(s)
            return [-eta * (u - C(s)), w, w - name["sigma0"] * abs(w) * z / g(w, u)]
        q0 = [volt[0], x[0], 0.0]
    else:
        def rhs(s, q):
            u, _, z = q
            w = Vv(s)
            zd = -name["gamma"] * abs(w) * z * abs(z) - name["beta"] * w * z**2 + name["A"] * w
            return [-eta * (u - C(s)), w, zd]
        q0 = [volt[0], x[0], 0.0]
    sol = solve_ivp(rhs, (t[0], t[-1]), q0, t_eval=t, method="DOP853", rtol=1e-11, atol=1e-13,
                    max_step=(t[1] - t[0]))
    u, y, z = sol.y
    if model == "spencer":
        c0, c1 = name["c0a"] + name["c0b"] * u, name["c1a"] + name["c1b"] * u
        al = name["alpha_a"] + name["alpha_b"] * u
        yd = (al * z + c0 * v + name["k0"] * (x - y)) / (c0 + c1)
        return c1 * yd + name["k1"] * (x - name["x0"])
    if model == "dahl":
        return (name["k0"] * (x - name["x0"]) + (name["c0a"] + name["c0b"] * u) * v
                + (name["fda"] + name["fdb"] * u) * z)
    if model == "lugre":
        zd = v - name["sigma0"] * np.abs(v) * z / g(v, u)
        return (name["k0"] * (x - name["x0"]) + (name["c0a"] + name["c0b"] * u) * v
                + name["sigma0"] * z + name["sigma1"] * zd)
    return ((name["c0a"] + name["c0b"] * u) * v + name["k0"] * (x - name["x0"])
            + (name["alpha_a"] + name["alpha_b"] * u) * z)


@pytest.mark.parametrize("model", ["bouc-wen", "spencer", "dahl", "lugre"])
def test_hysteretic_models_equal_an_independent_scipy_integration(model):
    t, x, v, volt = _drive()
    p = np.array(MODELS[model].start)
    if model == "lugre":  # a Stribeck peak and bristle damping (the start has neither)
        p[MODELS[model].params.index("fsa")] = 450.0
        p[MODELS[model].params.index("sigma1")] = 60.0
    ref = _reference(model, p, t, x, v, volt)

    def err(n_sub):
        f = model_force(model, p, t, x, v, volt, substeps=n_sub)
        return np.max(np.abs(f - ref)) / np.max(np.abs(ref))

    # measured: 2e-2, 6e-4, 2e-5, 2e-6 at 1, 2, 4, 8 substeps (3 kHz samples, a gentle
    # drive): fourth order until the kinks of |ẋ − ẏ| at the reversals take over
    assert err(4) < 5e-5 and err(8) < 5e-6
    if model == "spencer":  # (Dahl's and LuGre's z are slow on this drive)
        assert 16.0 < err(1) / err(2) < 64.0
    if model in ("bouc-wen", "dahl"):  # in closed form: at the reference's own accuracy
        # (1.4e-7 of the peak for Bouc-Wen, as RK4 at 2048 substeps is) from one step per
        # sample on
        assert err(1) < 3e-7 and abs(err(1) - err(8)) < 1e-9


@pytest.mark.parametrize("model", ["bouc-wen", "dahl"])
def test_the_closed_form_models_are_the_limit_of_runge_kutta(model):
    """The Bouc–Wen and Dahl loop (in ``∫ẋ dt``, Bouc-Wen's Riccati equation and Dahl's
    linear one in closed form between the sign changes of ``ẋ`` and ``z``) against the
    Runge–Kutta loop the other models use, run on the same law: RK4 converges to it at
    fourth order (Bouc-Wen, measured: 4.8e-8, 3.0e-10 of the peak at 64, 512 substeps),
    on the gentle drive and on stiff values at the real record's speeds (Bouc-Wen: its
    optimum's γ and β, z through its ceiling; Dahl: σ = 2e5 1/m, z settling within a few
    samples); and the closed form gives the same force at any number of substeps (to
    round-off)."""
    from inerter.mrmodels import _KIND, _hysteretic

    t, x, v, volt = _drive()
    p = np.array(MODELS[model].start)
    stiff = p.copy()
    if model == "bouc-wen":
        stiff[6], stiff[7] = 1.28e7, -1.21e7  # (gamma, beta of the real record's optimum)
    else:
        stiff[6] = 2e5  # (sigma: 1/sigma = 5 um, against 5 mm of motion)
    for q, scale in ((p, 1.0), (stiff, 1.0), (p, 60.0)):
        vv, xx = v * scale, x * scale
        exact = model_force(model, q, t, xx, vv, volt, substeps=1)
        peak = np.max(np.abs(exact))
        assert np.max(np.abs(model_force(model, q, t, xx, vv, volt, substeps=7)
                             - exact)) < 1e-12 * peak
        errs = []
        for n in (64, 512):
            out, st = np.empty(t.size), np.empty((t.size, 3))
            _hysteretic(_KIND[model], q, t, xx, vv, volt, n, out, st)
            errs.append(np.max(np.abs(out - exact)) / peak)
        assert errs[1] < 2e-8 and (errs[1] < errs[0] / 30.0 or errs[0] < 1e-12), errs


def test_bingham_filter_is_exact_for_a_linearly_interpolated_command():
    t, x, v, volt = _drive()
    p = np.array(MODELS["bingham"].start)
    f = model_force("bingham", p, t, x, v, volt)
    sol = solve_ivp(lambda s, u: -p[5] * (u - np.interp(s, t, volt)), (t[0], t[-1]), [volt[0]],
                    t_eval=t, rtol=1e-12, atol=1e-14, max_step=t[1] - t[0])
    u = sol.y[0]
    ref = (p[0] + p[1] * u) * np.sign(v) + (p[2] + p[3] * u) * v + p[4]
    assert np.max(np.abs(f - ref)) < 1e-6 * np.max(np.abs(ref))


@pytest.mark.parametrize("model", ["bingham", "bouc-wen", "dahl", "lugre"])
def test_fit_recovers_the_parameters_of_a_synthetic_record(model):
    t, x, v, volt = _drive(T=3.0)
    volt = np.where((t % 1.0) < 0.5, 0.0, 2.25)
    truth = {k: s * f for (k, s), f in zip(zip(MODELS[model].params, MODELS[model].start),
                                           np.linspace(0.8, 1.25, len(MODELS[model].params)))}
    if model == "bouc-wen":
        truth["x0"] = 0.002
        truth["A"] = MODELS[model].start[MODELS[model].params.index("A")]  # (held: redundant)
    F = model_force(model, truth, t, x, v, volt)
    rng = np.random.default_rng(2)
    rec = Record("syn", t, x, F + 0.002 * np.std(F) * rng.standard_normal(t.size), velocity=v,
                 voltage=volt)
    n = t.size
    fit = fit_model(model, rec, train=slice(0, 2 * n // 3), validate=slice(2 * n // 3, n),
                    starts=2)
    assert fit.nrmse_train < 0.01 and fit.nrmse_validation < 0.02
    extra = {"bingham": ("fca", "fcb"), "bouc-wen": ("alpha_b",), "dahl": ("fda", "fdb", "sigma"),
             "lugre": ("fca", "fcb")}
    for k in ("c0a", "c0b", "eta") + extra[model]:
        assert fit.values[k] == pytest.approx(truth[k], rel=0.05), k


@pytest.mark.parametrize("model", ["bouc-wen", "spencer"])
def test_fit_recovers_a_record_the_independent_solver_made(model):
    """A record made by scipy's integration of the same equations (not by the fit's own
    loop), with 0.2 % noise and a 20 N offset of the load cell: every free parameter
    within four of its standard errors of the truth, the offset taken up by the spring's
    ``x0`` (``-k x0``, the only constant force the models have), and the held-out error
    at the noise.  Measured: the largest miss 1.2 standard errors (Spencer's ``c1b``, 10 %
    off with an 8 % standard error), the constant force within 0.03 N."""
    t, x, v, volt = _drive(T=2.0)
    volt = np.where((t % 1.0) < 0.5, 0.0, 2.25)
    spec = MODELS[model]
    truth = {k: s * f for (k, s), f in zip(zip(spec.params, spec.start),
                                           np.linspace(0.8, 1.25, len(spec.params)))}
    truth["A"] = spec.start[spec.params.index("A")]  # (held: redundant with alpha)
    truth["x0"] = 0.002
    F = _reference(model, np.array([truth[k] for k in spec.params]), t, x, v, volt)
    rng = np.random.default_rng(2)
    rec = Record("syn", t, x, F + 20.0 + 0.002 * np.std(F) * rng.standard_normal(t.size),
                 velocity=v, voltage=volt)
    n = t.size
    fit = fit_model(model, rec, train=slice(0, 2 * n // 3), validate=slice(2 * n // 3, n),
                    starts=2)
    assert fit.nrmse_train < 0.003 and fit.nrmse_validation < 0.003
    for k in spec.params:
        if k in ("A", "x0"):
            continue
        assert abs(fit.values[k] - truth[k]) < 4.0 * fit.stderr[k], (k, fit.values[k], truth[k])
    spring = "k1" if model == "spencer" else "k0"
    const = -fit.values[spring] * fit.values["x0"]
    assert const == pytest.approx(-truth[spring] * truth["x0"] + 20.0, abs=1.0)


def test_a_fit_on_threads_is_the_fit_one_column_after_another(monkeypatch):
    """The Jacobian's columns evaluated side by side (a thread per core, where scipy takes
    ``workers``) are the same evaluations as one after another: the same fit, bit for
    bit."""
    import contextlib

    import inerter.mrmodels as mm

    t, x, v, volt = _drive(T=1.0)
    F = model_force("dahl", {"sigma": 2e3}, t, x, v, volt)
    rec = Record("syn", t, x, F + 5.0 * np.sin(40 * t), velocity=v, voltage=volt)
    used = []
    pool = mm._jacobian_workers

    @contextlib.contextmanager
    def counted():
        with pool() as kw:
            inner = kw.get("workers")
            yield {} if inner is None else {
                "workers": lambda f, it: used.append(1) or inner(f, it)}

    monkeypatch.setattr(mm, "_jacobian_workers", counted)
    # (32 substeps: integrations long enough that threads overlap, so a buffer two
    # evaluations shared would show)
    threaded = fit_model("dahl", rec, starts=1, substeps=32)
    monkeypatch.setattr(mm, "_jacobian_workers", lambda: contextlib.nullcontext({}))
    serial = fit_model("dahl", rec, starts=1, substeps=32)
    with pool() as kw:
        assert bool(used) == bool(kw)  # (threads used wherever they can be)
    assert threaded.values == serial.values
    assert threaded.nrmse_train == serial.nrmse_train


def test_model_argument_errors():
    t, x, v, volt = _drive(T=0.1)
    with pytest.raises(InerterValueError, match="unknown model"):
        model_force("maxwell", {}, t, x, v, volt)
    with pytest.raises(InerterValueError, match="no parameter"):
        model_force("bingham", {"c1a": 1.0}, t, x, v, volt)
    with pytest.raises(InerterValueError, match="takes 6 parameters"):
        model_force("bingham", [1.0, 2.0], t, x, v, volt)
    with pytest.raises(InerterValueError, match="needs a velocity"):
        fit_model("bingham", Record("r.csv", t, x, x), train=slice(0, 100))
    with pytest.raises(InerterValueError, match="too few"):
        fit_model("spencer", Record("r.csv", t, x, x, velocity=v), train=slice(0, 20))


def _real_fits(models):
    """``models`` fitted (one start) to the first 60 % of the real record, judged on
    the last 40 %."""
    r = read_record(DATA, columns=REAL_MAP)
    n = r.time.size
    tr, va = slice(0, int(0.6 * n)), slice(int(0.6 * n), n)
    return {m: fit_model(m, r, train=tr, validate=va, starts=1) for m in models}


@pytest.mark.slow
@pytest.mark.skipif(not DATA.exists(), reason="the shared data folder is not beside this checkout")
@pytest.mark.parametrize("model", ["dahl", "lugre", "bouc-wen", "spencer"])
def test_on_the_real_mr_damper_hysteretic_models_beat_bingham_on_held_out_data(model):
    """Fit on the first 60 % of the real record, judge on the last 40 % (measured held
    out: Bingham 0.321, Dahl 0.192, Bouc-Wen 0.185, Spencer 0.179, and LuGre — Dahl's
    pre-sliding plus a Stribeck curve and bristle damping, started where it is the Dahl
    model — 0.166).  One model a test, so that the workers share them."""
    fits = _real_fits(["bingham", model] + (["dahl"] if model == "lugre" else []))
    e = {m: f.nrmse_validation for m, f in fits.items()}
    assert e["bingham"] < 0.4  # (the fits explain the force at all)
    assert e[model] < 0.75 * e["bingham"], e
    if model == "lugre":
        assert e["lugre"] < e["dahl"], e  # (the Stribeck curve and bristle damping pay)
    for f in fits.values():  # held-out error close to the training error: no over-fit
        assert f.nrmse_validation < 1.2 * f.nrmse_train
    assert fits[model].bic < fits["bingham"].bic
    assert nrmse(np.arange(5.0), np.arange(5.0)) == 0.0


@pytest.mark.skipif(not DATA.exists(), reason="the shared data folder is not beside this checkout")
@pytest.mark.parametrize("model", ["bouc-wen", "spencer"])
def test_the_default_substeps_keep_the_stiff_bouc_wen_equation_stable(model):
    """At 0.6 m/s the Bouc-Wen rate is about 5e4 1/s: 4 substeps per 3-kHz sample are
    past RK4's stability limit (a finite but wrong force: Spencer's internal Bouc–Wen
    element); the default is not.  The Bouc–Wen model itself is integrated in closed form:
    one step per sample is its default, and as good as 96."""
    r = read_record(DATA, columns=REAL_MAP)
    k = 12000
    t, x, v, c = r.time[:k], r.x1[:k], r.velocity[:k], r.voltage[:k]
    p = MODELS[model].start
    ref = model_force(model, p, t, x, v, c, substeps=96)
    scale = np.max(np.abs(ref))
    if model == "bouc-wen":
        assert auto_substeps(model, p, t, v, c) == 1
        assert np.max(np.abs(model_force(model, p, t, x, v, c) - ref)) < 1e-12 * scale
        return
    assert np.max(np.abs(model_force(model, p, t, x, v, c, substeps=4) - ref)) > 0.05 * scale
    assert np.max(np.abs(model_force(model, p, t, x, v, c) - ref)) < 1e-4 * scale


def _run(*args, cwd=None):
    import subprocess
    import sys

    return subprocess.run([sys.executable, "-m", "inerter.cli", *args], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


@pytest.fixture(scope="module")
def real_slice(tmp_path_factory):
    """The first 2 s of the real record, in its own format (cm, cm/s, trailing commas);
    where the shared data is not beside the checkout, a Spencer-model record of the
    same kind written in that format (so the command-line tests run everywhere)."""
    p = tmp_path_factory.mktemp("real") / "slice.csv"
    if DATA.exists():
        p.write_text("".join(DATA.open().readlines()[:6011]))
        return p
    fs = 3004.8
    t = np.arange(6010) / fs
    rng = np.random.default_rng(4)
    x = np.convolve(rng.standard_normal(t.size + 200), np.ones(40) / 40, "same")[100:-100]
    x = 0.004 * x / np.std(x)
    v = np.gradient(x, t)
    volt = np.where((np.floor(t * 40) % 2) == 0, 0.0, 2.25)
    F = model_force("spencer", {}, t, x, v, volt) + rng.normal(0.0, 20.0, t.size)
    lines = ['"t","A","D","Y","fs","V","F",']
    for k in range(t.size):
        lines.append(f"{t[k]:.7g},0,{x[k] * 100:.7g},{volt[k]:.5g},"
                     f"{fs if k == 0 else ''},{v[k] * 100:.7g},{F[k]:.7g},")
    p.write_text("\n".join(lines) + "\n")
    return p


def test_identify_models_and_predict_from_the_command_line(real_slice, tmp_path):
    import json

    out, rep, png = tmp_path / "fits.json", tmp_path / "fits.md", tmp_path / "fits.png"
    p = _run("identify", str(real_slice), "--model", "bingham,bouc-wen", "--columns", REAL_MAP,
             "--output", str(out), "--report", str(rep), "--plot", str(png))
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    assert set(d["fits"]) == {"bingham", "bouc-wen"} and d["best_model"] == "bouc-wen"
    bw = d["fits"]["bouc-wen"]
    assert bw["parameters"]["A"]["held"] and bw["parameters"]["A"]["stderr"] is None
    assert bw["parameters"]["c0a"]["stderr"] > 0 and bw["parameters"]["c0a"]["unit"] == "N s/m"
    assert bw["nrmse_validation"] < d["fits"]["bingham"]["nrmse_validation"]
    assert "| bouc-wen |" in rep.read_text() and png.stat().st_size > 10_000
    # predict: the same model on the same record gives the fit's own validation error
    pred = tmp_path / "pred.csv"
    p = _run("predict", str(out), str(real_slice), "--columns", REAL_MAP, "--output", str(pred))
    assert p.returncode == 0, p.stderr
    df = pd.read_csv(pred)
    assert list(df.columns) == ["time_s", "force_N", "predicted_force_N"]
    k = d["validation_samples"][0]
    assert nrmse(df["force_N"][k:], df["predicted_force_N"][k:]) == pytest.approx(
        bw["nrmse_validation"], rel=1e-6)


@pytest.mark.parametrize("args, needle", [
    (["--model", "maxwell"], "unknown model"),
    (["--model", "bingham", "--friction", "300"], "--friction apply to --model eq7 only"),
    (["--validate", "x.csv"], "--validate, --train-fraction and --global-search are for"),
    (["--model", "bingham", "--train-fraction", "1.5"], "train_fraction"),
])
def test_identify_model_argument_errors(real_slice, tmp_path, args, needle):
    p = _run("identify", str(real_slice), "--columns", REAL_MAP, *args,
             "--output", str(tmp_path / "f.json"))
    assert p.returncode == 2 and needle in p.stderr, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and not (tmp_path / "f.json").exists()


def test_a_model_that_needs_a_voltage_says_so(real_slice, tmp_path):
    p = _run("identify", str(real_slice), "--model", "spencer", "--columns",
             "time_s=t,displacement_m=D*0.01,velocity_m_s=V*0.01,force_N=F",
             "--output", str(tmp_path / "f.json"))
    assert p.returncode == 2 and "needs a voltage_V column" in p.stderr
    assert "slice.csv" in p.stderr


def test_predict_without_a_measured_force_writes_the_prediction_only(real_slice, tmp_path):
    out = tmp_path / "fits.json"
    assert _run("identify", str(real_slice), "--model", "bingham", "--columns", REAL_MAP,
                "--output", str(out)).returncode == 0
    df = pd.read_csv(real_slice).drop(columns=["F"])
    df.to_csv(tmp_path / "noforce.csv", index=False)
    cols = "time_s=t,displacement_m=D*0.01,velocity_m_s=V*0.01,voltage_V=Y"
    p = _run("predict", str(out), str(tmp_path / "noforce.csv"), "--columns", cols,
             "--output", str(tmp_path / "p.csv"))
    assert p.returncode == 0, p.stderr
    assert list(pd.read_csv(tmp_path / "p.csv").columns) == ["time_s", "predicted_force_N"]
    assert "no measured force" in p.stdout
    p = _run("predict", str(out), str(tmp_path / "noforce.csv"), "--output", str(tmp_path / "q.csv"))
    assert p.returncode == 2 and "needs --columns" in p.stderr


def test_the_report_section_on_a_real_damper(real_slice, tmp_path):
    """The section's table, verdict and figure, on the record's first half second (its
    five fits take about 15 s there, a minute on a whole second: the suite's longest test
    was this one; the held-out claim on the whole record is tested above)."""
    from inerter.report import DYKE_COLUMNS, _real_damper_section

    lines = _real_damper_section(tmp_path, real_slice, DYKE_COLUMNS, None, seconds=0.5)
    text = "\n".join(lines)
    assert "| spencer |" in text and "| bingham |" in text and "| lugre |" in text
    assert "cuts Bingham's error by" in text
    assert (tmp_path / "mr_damper.png").stat().st_size > 10_000


def test_the_global_stage_finds_the_basin_from_far_away():
    """Bingham from a start a factor 5 off in every parameter: the differential evolution
    alone (before any least squares) lands near the truth, and the whole fit recovers it."""
    from inerter.mrmodels import _global_stage

    t, x, v, volt = _drive(T=2.0)
    volt = np.where((t % 1.0) < 0.5, 0.0, 2.25)
    spec = MODELS["bingham"]
    truth = np.array(spec.start)
    truth[4] = 25.0  # f0
    F = model_force("bingham", truth, t, x, v, volt)
    far = np.where(truth > 0, truth * 5.0, 0.0)
    far[4] = 0.0
    scale = np.where(far != 0, np.abs(far), 1.0)
    lo, hi = np.array(spec.lower), np.array(spec.upper)

    def resid(q):
        return (model_force("bingham", q * scale, t, x, v, volt) - F) / np.std(F)

    q = _global_stage(resid, far, scale, lo, hi, 60, 0)
    assert np.sum(resid(q) ** 2) < 1e-3 * np.sum(resid(far / scale) ** 2)
    np.testing.assert_allclose((q * scale)[[0, 1, 2, 3, 5]], truth[[0, 1, 2, 3, 5]], rtol=0.15)
    rec = Record("syn", t, x, F, velocity=v, voltage=volt)
    fit = fit_model("bingham", rec, start=dict(zip(spec.params, far)), starts=1,
                    global_stage=True, global_iterations=20)
    for k, tv in zip(spec.params, truth):
        if tv:
            assert fit.values[k] == pytest.approx(tv, rel=1e-3), k


def test_a_fit_never_integrates_with_more_substeps_than_its_bound(monkeypatch):
    """``max_substeps``: a candidate too stiff for the record's sampling is answered by a
    penalty, not integrated (a LuGre fit on the shipped sample took 464 s without it);
    the fit still ends, and a parameter that ends on its bound has no standard error."""
    import inerter.mrmodels as mm
    from inerter.report import DYKE_COLUMNS
    from inerter.samples import sample_path

    rec = read_record(sample_path("mr_damper_spencer.csv"), columns=DYKE_COLUMNS)
    k = int(1.0 * rec.sample_rate)
    rec = Record("first second", rec.time[:k], rec.x1[:k], rec.force[:k],
                 velocity=rec.velocity[:k], voltage=rec.voltage[:k])
    used = []
    real = mm._evaluate  # (every integration of a model, in a fit's every stage)

    def counting(spec, p, t, x, v, c, n_sub, states=None):
        used.append(n_sub)
        return real(spec, p, t, x, v, c, n_sub, states)

    monkeypatch.setattr(mm, "_evaluate", counting)
    fit = mm.fit_model("lugre", rec, train=slice(0, 600), validate=slice(600, k),
                       max_substeps=3, starts=1)
    calls = [u for u in used[:-2]]  # (the last two: the final train and validation runs)
    assert calls and max(calls) <= 3
    assert fit.nrmse_train < 0.5
    for name in fit.at_bound:
        assert fit.stderr[name] is None and fit.to_dict()["parameters"][name]["at_bound"]
    with pytest.raises(InerterValueError, match="max_substeps"):
        mm.fit_model("dahl", rec, max_substeps=0)
    for bad in (0, 2.5):  # (refused before any integration, not a division by zero)
        with pytest.raises(InerterValueError, match="`substeps` must be an integer >= 1"):
            mm.fit_model("dahl", rec, substeps=bad)


@pytest.mark.parametrize("model", list(MODELS))
def test_the_parameters_a_fit_solves_for_are_linear_and_drive_no_state(model):
    """Variable projection rests on two facts per model, checked here for the table it
    uses: the parameters it solves for exactly do not change the states (the same
    integration whatever their values), and the force is affine in them — the spring
    ``k (x − x0)`` affine in ``(k, k x0)`` — so force(θ) = f(0) + A θ for any θ."""
    import inerter.mrmodels as mm

    t, x, v, volt = _drive(T=0.5)
    spec = MODELS[model]
    names = list(spec.params)
    simple, pair = mm._LINEAR[model]
    lin = [names.index(n) for n in simple]
    p = np.array(spec.start, dtype=float)
    rng = np.random.default_rng(7)
    sa, sb = np.empty((t.size, 3)), np.empty((t.size, 3))
    q = p.copy()
    q[lin] = p[lin] * rng.uniform(0.2, 3.0, len(lin)) + rng.uniform(0.0, 50.0, len(lin))
    if pair:
        q[names.index(pair[0])] *= 2.5
        q[names.index(pair[1])] = 0.003
    n_sub = mm.auto_substeps(model, p, t, v, volt)
    mm._evaluate(spec, p, t, x, v, volt, n_sub, sa)
    mm._evaluate(spec, q, t, x, v, volt, n_sub, sb)
    np.testing.assert_array_equal(sa, sb)  # (the states do not see them)
    free = np.ones(len(names), dtype=bool)
    sep = mm._Separable(spec, free, np.array(spec.lower), np.array(spec.upper))
    assert sep.nonlinear.size + len(lin) + (2 if pair else 0) == len(names)

    def force(theta):  # (theta: the simple ones, then k and k x0)
        r = p.copy()
        r[lin] = theta[:len(lin)]
        if pair:
            k, kx0 = theta[len(lin):]
            r[names.index(pair[0])], r[names.index(pair[1])] = k, kx0 / k
        return sep._force(r, x, v, sa)

    m = len(lin) + (2 if pair else 0)
    if not m:
        return
    ref = np.abs(np.r_[p[lin], [1e4, 10.0] if pair else []]) + 1.0
    a, b = (ref * rng.uniform(0.1, 3.0, m) for _ in range(2))
    fa, fb = force(a), force(b)
    for lam in (0.25, 0.6, 1.5):  # (affine: the force of a blend is the blend of forces)
        np.testing.assert_allclose(force(lam * a + (1 - lam) * b), lam * fa + (1 - lam) * fb,
                                   rtol=1e-9, atol=1e-9 * np.max(np.abs(fa) + np.abs(fb)))


@pytest.mark.parametrize("model", ["bingham", "dahl"])
def test_the_separable_fit_is_at_least_as_good_as_least_squares_on_every_parameter(
        model, monkeypatch):
    """The fit that solves the linear parameters exactly (variable projection) ends at a
    train error no worse than ``least_squares`` over all the parameters from the same
    start (the fit with an empty table of linear parameters), on a record another model
    made (Spencer's, with noise: no parameter set fits it exactly)."""
    import inerter.mrmodels as mm

    t, x, v, volt = _drive(fs=1000.0, T=2.0)
    volt = np.where((t % 1.0) < 0.5, 0.0, 2.25)
    F = model_force("spencer", {}, t, x, v, volt)
    rng = np.random.default_rng(3)
    rec = Record("syn", t, x, F + 0.02 * np.std(F) * rng.standard_normal(t.size), velocity=v,
                 voltage=volt)
    n = t.size
    kw = dict(train=slice(0, 2 * n // 3), validate=slice(2 * n // 3, n), starts=1)
    sep = fit_model(model, rec, **kw)
    monkeypatch.setattr(mm, "_LINEAR", {m: ((), None) for m in MODELS})
    plain = fit_model(model, rec, **kw)
    assert sep.nrmse_train <= plain.nrmse_train * (1 + 1e-3), (sep.nrmse_train,
                                                                plain.nrmse_train)


def test_the_comparison_figure_shows_the_liveliest_second():
    """The figure's default window is the second of the largest force variance (the real
    record's last 3 s are the rig at rest: the last second showed nothing), within the
    samples asked for (``identify --plot``: those held out)."""
    from inerter.plotting import liveliest_window, model_comparison_figure

    t = np.arange(0.0, 10.0, 1e-3)
    f = np.where((t > 4.2) & (t < 5.6), 1e3 * np.sin(2 * np.pi * 5 * t), 1.0)
    f = f + np.where((t > 7.0) & (t < 7.8), 200.0 * np.sin(2 * np.pi * 3 * t), 0.0)
    lo, hi = liveliest_window(t, f)
    assert 4.2 <= lo and hi <= 5.6 and hi - lo == pytest.approx(1.0)
    k = int(np.searchsorted(t, 6.0))
    lo, hi = liveliest_window(t, f, within=(k, t.size))
    assert 6.0 <= lo < 7.05 and hi >= 7.8  # (the later burst, nearly all of it)
    assert liveliest_window(t[:500], f[:500]) == (t[0], t[499])  # (shorter: all of it)
    rec = Record("r.csv", t, 1e-3 * np.sin(t), f, velocity=1e-3 * np.cos(t))
    fig, axes = model_comparison_figure(rec, {"same": f}, within=(k, t.size))
    assert axes[0].get_title() == f"r.csv: {lo:.2f}-{hi:.2f} s"
    import matplotlib.pyplot as plt

    plt.close(fig)


def test_compare_models_reports_each_fit_as_it_starts():
    """``progress`` hears of each model before its fit and once at the end, in order."""
    from inerter.mrmodels import compare_models

    t, x, v, volt = _drive(fs=1000.0, T=2.0)
    F = model_force("bingham", {}, t, x, v, volt)
    rec = Record("syn", t, x, F + 0.01 * np.std(F) * np.sin(31 * t), velocity=v, voltage=volt)
    heard = []
    comp = compare_models(["bingham", "dahl"], rec, starts=1,
                          progress=lambda *a: heard.append(a))
    assert heard == [(0, 2, "bingham"), (1, 2, "dahl"), (2, 2, None)]
    assert comp.best == "bingham"
