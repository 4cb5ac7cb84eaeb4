"""Self-checks of the independent SciPy reference solver (inerter.testing.scipy_reference)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq

from inerter.testing import scipy_reference as sr  # noqa: E402  (imports no other inerter module)

_PATH = Path(sr.__file__)

RIG = dict(amplitude=0.02, frequency=1.0, inertance=600.0, stiffness=5.5e6, damping=7000.0)
T_END = 10.0
T_LAST = np.linspace(T_END - 1.0, T_END, 4001)


@pytest.fixture(scope="module")
def default_runs():
    return {
        m: sr.solve_rig_scipy(**RIG, bound=1310.0, t_end=T_END, t_eval=T_LAST, method=m)
        for m in ("DOP853", "LSODA")
    }


def test_module_is_independent_of_inerter_package():
    src = _PATH.read_text()
    assert "import inerter" not in src and "from inerter" not in src


def test_returned_keys_and_modes(default_runs):
    r = default_runs["DOP853"]
    for key in ("t", "force", "x2", "v2", "mode", "n_events", "nfev", "wall_s"):
        assert key in r
    assert r["t"].shape == r["force"].shape == r["mode"].shape == T_LAST.shape
    assert set(np.unique(r["mode"])) <= {-1, 0, 1}
    np.testing.assert_allclose(r["force"], RIG["stiffness"] * r["x2"] + RIG["damping"] * r["v2"])
    v1 = RIG["amplitude"] * 2 * math.pi * np.cos(2 * math.pi * T_LAST)
    rel = v1 - r["v2"]
    slip = r["mode"] != 0
    assert np.all(np.sign(rel[slip]) * r["mode"][slip] >= 0)
    np.testing.assert_allclose(r["v2"][~slip], v1[~slip], rtol=0, atol=1e-12)
    assert r["n_zero_length"] == 0 and r["n_nudges"] == 0


def test_linear_rig_matches_closed_form():
    t = np.linspace(0.0, 3.0, 3001)
    r = sr.solve_rig_scipy(**RIG, bound=0.0, t_end=3.0, t_eval=t, rtol=1e-12, atol=1e-15)
    _, _, f_exact = sr.linear_rig_closed_form(t, **RIG)
    err = np.max(np.abs(r["force"] - f_exact)) / np.max(np.abs(f_exact))
    assert err < 1e-8


def test_huge_bound_sticks_after_first_event():
    fbig = 1e7
    t = np.linspace(0.0, 3.0, 3001)
    r = sr.solve_rig_scipy(**RIG, bound=fbig, t_end=3.0, t_eval=t)
    assert r["n_events"] == 1 and r["modes_after"].tolist() == [0]
    a, w, k, c = RIG["amplitude"], 2 * math.pi * RIG["frequency"], RIG["stiffness"], RIG["damping"]

    def gap(tt):
        v = sr.linear_rig_closed_form(tt, **RIG, const_force=fbig)[1]
        return a * w * math.cos(w * tt) - float(v)

    t_star = brentq(gap, 1e-9, 1e-3, xtol=1e-18)
    x_star = float(sr.linear_rig_closed_form(t_star, **RIG, const_force=fbig)[0])
    assert r["t_events"][0] == pytest.approx(t_star, rel=1e-8)
    after = t > r["t_events"][0]
    assert np.all(r["mode"][after] == 0)
    offset = a * math.sin(w * t_star) - x_star
    f_rigid = k * (a * np.sin(w * t) - offset) + c * a * w * np.cos(w * t)
    err = np.max(np.abs(r["force"][after] - f_rigid[after])) / np.max(np.abs(f_rigid))
    assert err < 1e-8


def test_dop853_and_lsoda_agree(default_runs):
    ref = default_runs["DOP853"]["force"]
    peak = np.max(np.abs(ref))
    assert np.max(np.abs(default_runs["LSODA"]["force"] - ref)) < 1e-6 * peak


@pytest.mark.slow
def test_radau_agrees():
    # Radau needs ~20x the work of DOP853 at rtol=1e-10 (low-order error estimate), so
    # over three cycles (each with its stick-slip events), not ten: the third against DOP853
    t_end = 3.0
    t = np.linspace(t_end - 1.0, t_end, 4001)
    r = sr.solve_rig_scipy(**RIG, bound=1310.0, t_end=t_end, t_eval=t, method="Radau")
    ref = sr.solve_rig_scipy(**RIG, bound=1310.0, t_end=t_end, t_eval=t, method="DOP853")
    assert r["n_events"] > 6 and r["n_events"] == ref["n_events"]
    assert np.max(np.abs(r["force"] - ref["force"])) < 1e-6 * np.max(np.abs(ref["force"]))


@pytest.mark.parametrize("method", ["DOP853", "LSODA"])
def test_events_per_steady_cycle_constant(default_runs, method):
    counts = sr.events_per_cycle(default_runs[method]["t_events"], RIG["frequency"], T_END, 3)
    assert len(set(counts)) == 1 and counts[0] > 0


def test_smoothed_model_error_shrinks_with_eps(default_runs):
    ref = default_runs["DOP853"]["force"]
    peak = np.max(np.abs(ref))
    errs = []
    for eps in (1e-3, 1e-4):
        r = sr.solve_rig_smoothed(**RIG, bound=1310.0, t_end=T_END, t_eval=T_LAST,
                                  eps=eps, method="LSODA", rtol=1e-8, atol=1e-10)
        for key in ("t", "force", "x2", "v2", "mode", "n_events", "nfev", "wall_s"):
            assert key in r
        errs.append(np.max(np.abs(r["force"] - ref)) / peak)
    assert errs[1] < errs[0] < 0.1
