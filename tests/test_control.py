"""Inertance tracking and the compensator (paper Figs. 9-12)."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from inerter import InerterValueError, PROTOTYPE, SAIModel
from inerter.analysis import analytic_reachable_fraction, cycle_inertance, equivalent_inertance
from inerter.controllers import Target
from inerter.systems import TrackSetup, run_track


def _run(target=3000.0, model="ideal", friction=50.0, compensator=False, duration=4.0, **kw):
    setup = TrackSetup(target=Target(target) if not isinstance(target, Target) else target,
                       sai=SAIModel(friction=friction, model=model), compensator=compensator, **kw)
    return run_track(setup, duration=duration)


@pytest.mark.parametrize("bstar,viscous", [(0.0, 0.0), (300.0, 0.0), (1500.0, 0.0),
                                            (3000.0, 0.0), (5000.0, 0.0), (3000.0, 760.0)])
def test_ideal_with_compensator_tracks_exactly_within_bounds(bstar, viscous):
    """Also with the device's off-state c_vis, which the law knows (SAIModel.viscous)."""
    setup = TrackSetup(target=Target(bstar), compensator=True,
                       sai=SAIModel(friction=50.0, model="ideal", viscous=viscous))
    r = run_track(setup, duration=4.0)
    F, da = r.force, r.relative_acceleration
    comp = r.compensator_force
    inside = np.abs(comp) < r.setup.compensator_max - 1e-9
    inside[-1] = False  # the end point is after the last controller sample
    # at the controller's sample instants (the output grid) the force is b*·Δa exactly
    err = np.abs(F - bstar * da)[inside]
    assert err.max() < 1e-8 * max(1.0, np.abs(F).max())
    b_cyc = cycle_inertance(r.time, F, da, 1.0)[1:]
    assert np.all(np.abs(b_cyc - bstar) <= 0.01 * max(bstar, 100.0))


def test_without_compensator_the_mr_element_never_pushes_and_reach_is_the_quadrant_law():
    for bstar, friction in ((3000.0, 0.0), (3000.0, 50.0), (6000.0, 50.0), (200.0, 0.0)):
        r = _run(bstar, friction=friction, duration=5.0)
        el = r.result.system.network.elements["sai.friction"]
        w = r.result.relative(el.i, el.j)[1]
        assert np.all(r.result.forces["sai.friction"] * w >= -1e-9)  # dissipates at every sample
        assert np.all(r.mr_force * w >= -1e-9)
        k = r.result.friction.index("sai.friction")
        assert np.all(r.result.bounds[:, k] >= friction - 1e-12)
        assert np.all(r.result.bounds[:, k] <= friction + r.setup.f_max + 1e-9)
        frac = r.summary()["reachable_fraction"].iloc[1:].mean()
        exact = analytic_reachable_fraction(bstar, 600.0, friction, 0.02, 1.0, r.setup.f_max)
        assert abs(frac - exact) < 0.01, (bstar, friction, frac, exact)


def test_segmented_without_compensator_continuous_with():
    no = _run(3000.0, friction=0.0, duration=4.0)
    yes = _run(3000.0, friction=0.0, compensator=True, duration=4.0)
    b_no = cycle_inertance(no.time, no.force, no.relative_acceleration, 1.0)[-1]
    b_yes = cycle_inertance(yes.time, yes.force, yes.relative_acceleration, 1.0)[-1]
    assert 600.0 < b_no < 0.75 * 3000.0  # only part of the target
    assert abs(b_yes - 3000.0) < 1.0


def test_compensator_energy_is_what_the_mr_element_and_friction_dissipate():
    r = _run(3000.0, friction=50.0, compensator=True, duration=5.0)
    s = r.summary().iloc[2:]
    # over a cycle the ideal inerter stores no net energy: the compensator must supply the
    # dissipation of the MR element and the friction
    np.testing.assert_allclose(s["compensator_net_supplied_J"],
                               s["mr_absorbed_J"] + s["friction_absorbed_J"], rtol=2e-3)
    assert (s["mr_supplied_J"] == 0).all()


def test_nonlinear_model_tracks_near_target_with_ringing():
    r = _run(3000.0, model="nonlinear", compensator=True, duration=5.0)
    b = r.summary()["fitted_inertance_kg"].iloc[2:]
    # the screw's compliance filters the delivered force: a few percent short
    assert np.all(np.abs(b - 3000.0) < 0.08 * 3000.0)


def test_coil_lag_is_respected_and_slows_the_mr_force():
    """The default drive (a 24-V current loop on the prototype's 2.16-H coil) slews at
    most (V + R·i)/L; the bare coil (``supply_voltage=None``) by its L/R step response."""
    coil = PROTOTYPE.coil
    for volts in (24.0, None):
        r = _run(3000.0, duration=2.0, current_drive=True, supply_voltage=volts)
        cur = np.asarray(r.log["current_A"])
        cmd = np.asarray(r.log["current_command_A"])
        assert np.all(cur <= coil.max_current + 1e-12) and np.all(cur >= -1e-12)
        dt = r.setup.sample_period
        if volts is None:  # the midpoint current moves at most by the lag's step response
            step = (1 - np.exp(-dt / coil.time_constant)) * coil.max_current
        else:
            step = (volts + coil.resistance * coil.max_current) / coil.inductance * dt
        assert np.all(np.abs(np.diff(cur)) <= step + 1e-12)
        assert np.max(np.abs(cur - cmd)) > 0.05  # the current visibly lags its command
    assert TrackSetup(current_drive=True).supply_voltage == 24.0


def test_controller_runs_at_its_sample_rate():
    r = _run(3000.0, duration=1.0, sample_period=0.01)
    ts = np.asarray(r.log["time_s"])
    np.testing.assert_allclose(np.diff(ts), 0.01, atol=1e-12)
    k = r.result.friction.index("sai.friction")
    b = r.result.bounds[:, k]
    changes = np.flatnonzero(np.diff(b)) + 1
    assert np.all(np.isclose((r.time[changes] * 100) % 1, 0, atol=1e-6)
                  | np.isclose((r.time[changes] * 100) % 1, 1, atol=1e-6))


def test_equivalent_inertance_mask():
    b = equivalent_inertance(np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 0.01]))
    assert np.isnan(b[0]) and b[1] == 2.0 and np.isnan(b[2])


def test_target_parsing():
    assert Target.parse("3000", 10)(5.0) == 3000.0
    assert Target.parse("0:6000", 10)(5.0) == 3000.0
    with pytest.raises(InerterValueError):
        Target.parse("a:b", 10)
    with pytest.raises(InerterValueError):
        Target.parse("-5", 10)


def test_track_cli_contract(tmp_path):
    out, cyc, png = tmp_path / "t.csv", tmp_path / "c.csv", tmp_path / "t.png"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "track", "--target-inertance",
                        "0:6000", "--amplitude", "0.02", "--frequency", "1.0", "--friction", "50",
                        "--compensator", "--model", "ideal", "--duration", "3", "--output",
                        str(out), "--summary", str(cyc), "--plot", str(png)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    df = pd.read_csv(out)
    for col in ("time_s", "target_inertance_kg", "relative_acceleration_m_s2",
                "relative_velocity_m_s", "force_N", "mr_force_N", "compensator_force_N",
                "equivalent_inertance_kg"):
        assert col in df.columns
    assert df["equivalent_inertance_kg"].isna().any()  # masked near Δa = 0: empty cells
    s = pd.read_csv(cyc)
    assert list(s["cycle"]) == [1, 2, 3]
    assert png.stat().st_size > 10_000
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "track", "--target-inertance", "x",
                        "--output", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1


# ------------------------------------------------------------------ compensator kinds
def _sampled(r, name):
    """A controller-log column and the relative velocity at the same samples."""
    log = r.log
    ts = np.asarray(log["time_s"])
    k = np.searchsorted(r.time, ts - 1e-12)
    return np.asarray(log[name], dtype=float), r.relative_velocity[k]


@pytest.mark.parametrize("bstar", [0.0, 300.0, 3000.0, 6000.0])
def test_a_dissipative_compensator_never_supplies_power_and_reaches_less(bstar):
    dis = _run(bstar, compensator="dissipative", duration=4.0)
    ideal = _run(bstar, compensator=True, duration=4.0)
    fcom, dv = _sampled(dis, "compensator_force_N")
    # its tension is -F_com: tension x dv >= 0 at every sample (it only absorbs)
    assert np.all(-fcom * dv >= 0.0)
    b_dis = cycle_inertance(dis.time, dis.force, dis.relative_acceleration, 1.0)[1:]
    b_id = cycle_inertance(ideal.time, ideal.force, ideal.relative_acceleration, 1.0)[1:]
    assert np.all(np.abs(b_dis - bstar) >= np.abs(b_id - bstar) - 1.0)
    s = dis.summary().iloc[1:]
    assert (s["compensator_net_supplied_J"] <= 1e-9).all()


def test_a_dissipative_compensator_adds_nothing_above_the_devices_inertance():
    """For b* > b the MR element already gives all the dissipative force there is: what
    is left is supply in every quadrant, so the damper stays at zero."""
    dis = _run(3000.0, compensator="dissipative", duration=3.0)
    none = _run(3000.0, duration=3.0)
    # (zero up to the round-off of F_SAI - F* where the MR element meets the target)
    assert np.max(np.abs(dis.compensator_force)) < 1e-9
    np.testing.assert_allclose(dis.force, none.force, rtol=0, atol=1e-6)


def test_an_active_compensator_respects_its_rating_and_equals_the_ideal_when_unrated():
    ideal = _run(3000.0, compensator="ideal", duration=3.0)
    big = _run(3000.0, compensator="active", duration=3.0)
    np.testing.assert_array_equal(big.force, ideal.force)
    rated = _run(3000.0, compensator="active", compensator_power_max=60.0, duration=3.0)
    fcom, dv = _sampled(rated, "compensator_force_N")
    assert np.max(np.abs(fcom * dv)) <= 60.0 * (1 + 1e-12)
    assert np.max(np.abs(fcom * dv)) > 59.0  # the rating binds
    s = rated.summary().iloc[1:]
    b = s["fitted_inertance_kg"].to_numpy()
    assert np.all(b < ideal.summary()["fitted_inertance_kg"].iloc[1:].to_numpy() + 1e-9)
    # energy per cycle (the kernel's quadratures): what it supplies net, plus the drive's
    # net work (zero for a perfect inerter: the tracking error it leaves), is what the
    # Coulomb element (MR + friction) dissipates; the summary's post-hoc figure agrees
    from inerter.analysis import cycle_slices

    def per_cycle(r, key):
        e = r.result.energy[key]
        return np.array([e[sl][-1] - e[sl][0] for sl in cycle_slices(r.time, 1.0)])[1:]

    supplied = -per_cycle(rated, "actuators_J")
    drive = per_cycle(rated, "input_J")
    np.testing.assert_allclose(supplied + drive, per_cycle(rated, "friction_J")
                               + per_cycle(rated, "stored_J"), rtol=1e-9)
    assert np.all(drive > 1.0) and np.all(supplied > 1.0)
    np.testing.assert_allclose(s["compensator_net_supplied_J"], supplied, rtol=0.02)
    assert np.max(np.abs(per_cycle(ideal, "input_J"))) < 0.05 * supplied[-1]
    with pytest.raises(InerterValueError, match="compensator"):
        TrackSetup(compensator="magic")


def test_track_cli_compensator_kinds(tmp_path):
    outs = {}
    for args in ((), ("ideal",), ("dissipative",), ("active", "--compensator-power-max", "80")):
        out = tmp_path / f"t{len(outs)}.csv"
        p = subprocess.run([sys.executable, "-m", "inerter.cli", "track", "--duration", "3",
                            "--compensator", *args, "--output", str(out)],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        outs[args[:1]] = out.read_bytes()
    assert outs[()] == outs[("ideal",)]  # a bare --compensator is the ideal one
    assert outs[("dissipative",)] != outs[("ideal",)]
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "track", "--compensator-power-max",
                        "80", "--output", str(tmp_path / "x.csv")], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 2 and "--compensator active" in p.stderr


def test_tracking_through_a_voltage_limited_driver():
    """With the coil's circuit inductance (the prototype's: L/R about 0.5 s), the bare lag
    cannot follow a 1-Hz command; a 24-V current loop (the default) can, and a 48-V one
    lands nearer b* still."""
    assert PROTOTYPE.coil.inductance == PROTOTYPE.circuit_inductance()
    fitted = {}
    for volts in (None, 24.0, 48.0):
        r = _run(3000.0, duration=3.0, current_drive=True, supply_voltage=volts)
        fitted[volts] = abs(r.summary()["fitted_inertance_kg"].iloc[-1] - 3000.0)
    assert fitted[48.0] < fitted[24.0] < fitted[None]
    for bad in (-24.0, 0.0, float("inf")):
        with pytest.raises(InerterValueError, match="supply_voltage"):
            TrackSetup(current_drive=True, supply_voltage=bad)
