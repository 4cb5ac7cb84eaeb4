"""Isolation (eq. 10), frequency-domain tools and shear frames against oracles."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from inerter import InerterValueError, SAIModel
from inerter.analysis import frequency_response, harmonic_amplitude, stepped_sine, transfer_function
from inerter.structures import GroundMotion, ShearFrame, kanai_tajimi, read_ground_motion, run_frame
from inerter.systems import IsolatorSetup, isolator_network, run_isolator

M, K, C = 557.0, 22000.0, 1500.0


def closed_form_T(f, b):
    s = 2j * np.pi * np.asarray(f)
    return (b * s**2 + C * s + K) / ((M + b) * s**2 + C * s + K)


@pytest.mark.parametrize("b", [0.0, 600.0, 2500.0])
def test_linear_sdof_frequency_domain_matches_closed_form(b):
    setup = IsolatorSetup(device="none" if b == 0 else "sai",
                          sai=SAIModel(inertance=b or 1.0, friction=0.0, model="ideal"))
    net = isolator_network(setup)
    f = np.geomspace(0.05, 50, 200)
    H = frequency_response(net, f, output="payload")
    np.testing.assert_allclose(H, closed_form_T(f, b), rtol=1e-12)
    tf = transfer_function(net, output="payload")
    Htf = np.array([complex(tf(2j * np.pi * fi)) for fi in f])
    np.testing.assert_allclose(Htf, closed_form_T(f, b), rtol=1e-9)


@pytest.mark.parametrize("b,f", [(0.0, 1.0), (600.0, 1.0), (600.0, 2.7)])
def test_linear_sdof_time_domain_steady_amplitude(b, f):
    setup = IsolatorSetup(device="none" if b == 0 else "sai", frequency=f,
                          sai=SAIModel(inertance=b or 1.0, friction=0.0, model="ideal"))
    r = run_isolator(setup, duration=30.0)
    t = r.time
    m = t >= 30.0 - 4.0 / f + 1e-9
    A = harmonic_amplitude(t[m], r.payload_acceleration[m], f)
    Ab = harmonic_amplitude(t[m], r.result.node("base")[2][m], f)
    # the transient has decayed to e^(-zeta w 26 s) < 1e-9 of the response
    np.testing.assert_allclose(A / Ab, closed_form_T(f, b), rtol=1e-8)


def test_conventional_sdof_against_chopra():
    """Chopra, Dynamics of Structures, eq. 3.6.5: TR = sqrt(1+(2ζr)²)/sqrt((1−r²)²+(2ζr)²)."""
    wn = math.sqrt(K / M)
    zeta = C / (2 * math.sqrt(K * M))
    for f in (0.3, 1.0, 2.0, 5.0):
        r = 2 * math.pi * f / wn
        TR = math.sqrt(1 + (2 * zeta * r) ** 2) / math.sqrt((1 - r * r) ** 2 + (2 * zeta * r) ** 2)
        res = run_isolator(IsolatorSetup(device="none", frequency=f), duration=30.0)
        amp = res.steady_amplitude(4)
        base = 0.05 * (2 * math.pi * f) ** 2
        assert abs(amp / base - TR) < 2e-4 * TR
        # phase of the displacement response, Chopra eq. 3.2.13 (relative to the base)
        H = frequency_response(isolator_network(IsolatorSetup(device="none")), [f], output="payload")[0]
        assert abs(abs(H) - TR) < 1e-12


def _reference():

    from inerter.testing import scipy_reference as mod
    return mod


@pytest.mark.parametrize("fr,f", [(110.0, 1.0), (310.0, 1.0), (900.0, 1.0), (1500.0, 0.7),
                                  (3000.0, 1.0)])
def test_sdof_with_friction_matches_independent_event_driven_solution(fr, f):
    res = run_isolator(IsolatorSetup(frequency=f, sai=SAIModel(inertance=600.0, friction=fr,
                                                               model="ideal")), duration=8.0)
    ref = _reference().solve_sdof_scipy(friction=fr, frequency=f, t_end=8.0, t_eval=res.time,
                                        rtol=1e-11, atol=1e-13)
    x = res.result.node("payload")[0]
    assert np.max(np.abs(x - ref["x"])) < 1e-7 * np.max(np.abs(ref["x"]))
    # mode switches seen on the output grid equal the reference's; the engine may also
    # count a graze (the relative velocity touching zero and turning back, resolved as
    # slip in the same direction), which solve_ivp's crossing detection passes over
    switches = int(np.count_nonzero(np.diff(res.result.mode("sai.friction"))))
    assert switches == ref["n_events"]
    assert ref["n_events"] <= res.result.n_events <= ref["n_events"] + 1


def test_shear_frame_against_modal_superposition():
    frame = ShearFrame(masses=(2e5, 1.5e5, 1e5), stiffnesses=(3e8, 2e8, 1e8), damping_ratio=0.04)
    wg = 2 * math.pi * 1.7
    t = np.arange(0, 10.0001, 0.001)
    ag = 2.0 * np.sin(wg * t)
    res = run_frame(frame, GroundMotion(t, ag), duration=10.0)
    Mm, Cm, Km, _ = frame.matrices()
    w2, Phi = np.linalg.eig(np.linalg.solve(Mm, Km))
    u = np.zeros((t.size, 3))
    for k in range(3):
        phi = Phi[:, k]
        mk = phi @ Mm @ phi
        ck = phi @ Cm @ phi
        kk = phi @ Km @ phi
        gam = phi @ Mm @ np.ones(3) / mk
        wn = math.sqrt(kk / mk)
        z = ck / (2 * mk * wn)
        wd = wn * math.sqrt(1 - z * z)
        # q'' + 2 z wn q' + wn^2 q = -gam * 2 sin(wg t), from rest: exact
        F = -gam * 2.0
        Zc = F / complex(wn**2 - wg**2, 2 * z * wn * wg)  # particular: Im(Zc e^{i wg t})
        qp = np.imag(Zc * np.exp(1j * wg * t))
        q0, v0 = np.imag(Zc), np.real(Zc) * wg
        C1 = -q0
        C2 = (-v0 + z * wn * C1) / wd
        q = qp + np.exp(-z * wn * t) * (C1 * np.cos(wd * t) + C2 * np.sin(wd * t))
        u += np.outer(q, phi)
    x = np.column_stack([res.result.node(f"f{i}")[0] for i in (1, 2, 3)])
    assert np.max(np.abs(x - u)) < 1e-3 * np.max(np.abs(u))  # the record is a spline of samples
    d = res.drifts()
    np.testing.assert_allclose(d[:, 0], x[:, 0])


def test_frame_with_devices_runs_and_reports():
    gm = kanai_tajimi(duration=8.0, seed=3, pga=2.0)
    assert abs(gm.pga - 2.0) < 1e-12
    for dev in ("sai", "tid"):
        r = run_frame(ShearFrame(device=dev, device_storey=2), gm)
        s = r.summary()
        assert len(s["peak_drift_m"]) == 5 and all(v > 0 for v in s["peak_drift_m"])
        assert abs(r.result.energy["balance_J"]).max() < 1e-6 * r.result.energy["input_J"].max()


def test_ground_motion_files(tmp_path):
    p = tmp_path / "rec.txt"
    p.write_text("time acc\n" + "\n".join(f"{0.01 * k} {math.sin(k / 10)}" for k in range(100)))
    gm = read_ground_motion(p)
    assert gm.time.size == 100
    at2 = tmp_path / "X.AT2"
    vals = " ".join(f"{0.1 * math.sin(k / 5):.6f}" for k in range(50))
    at2.write_text("PEER NGA\nsome event\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS=   50, DT=  .0100 SEC\n" + vals)
    gm2 = read_ground_motion(at2)
    assert gm2.time.size == 50 and abs(gm2.pga - 0.1 * 9.80665 * max(abs(math.sin(k / 5)) for k in range(50))) < 1e-5
    (tmp_path / "empty.txt").write_text("")
    with pytest.raises(InerterValueError, match="empty"):
        read_ground_motion(tmp_path / "empty.txt")


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "inerter.cli", *args], capture_output=True,
                          text=True, timeout=600, cwd=cwd)


def test_isolate_and_transmissibility_cli(tmp_path):
    p = run_cli("isolate", "--mass", "557", "--stiffness", "22000", "--damping", "1500",
                "--amplitude", "0.05", "--frequency", "1.0", "--device", "sai", "--inertance",
                "600", "--friction", "310", "--duration", "5", "--output", str(tmp_path / "s.csv"),
                "--plot", str(tmp_path / "s.png"))
    assert p.returncode == 0, p.stderr
    df = pd.read_csv(tmp_path / "s.csv")
    for col in ("time_s", "base_displacement_m", "payload_displacement_m",
                "payload_acceleration_m_s2", "device_force_N"):
        assert col in df.columns
    p = run_cli("transmissibility", "--mass", "557", "--stiffness", "22000", "--damping", "1500",
                "--inertance", "600", "--fmin", "0.1", "--fmax", "20", "--points", "50",
                "--output", str(tmp_path / "t.csv"))
    assert p.returncode == 0, p.stderr
    t = pd.read_csv(tmp_path / "t.csv")
    assert list(t.columns[:3]) == ["frequency_Hz", "transmissibility", "phase_deg"]
    np.testing.assert_allclose(t["transmissibility"], np.abs(closed_form_T(t["frequency_Hz"], 600)),
                               rtol=1e-6)


@pytest.mark.parametrize("args,needle", [
    (["isolate", "--mass", "-5", "--output", "x.csv"], "--mass"),
    (["transmissibility", "--fmin", "5", "--fmax", "1", "--output", "x.csv"], "--fmin"),
    (["isolate", "--compensator", "--output", "x.csv"], "--compensator"),
    (["structure", "--record", "empty.txt", "--output", "x.json"], "empty.txt"),
    (["structure", "--storey", "9", "--output", "x.json"], "device_storey"),
])
def test_isolation_bad_input(tmp_path, args, needle):
    (tmp_path / "empty.txt").write_text("")
    p = run_cli(*args, cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and needle in p.stderr
    assert "Traceback" not in p.stderr


def test_stepped_sine_equals_linear_without_friction():
    def net_at(f):
        return isolator_network(IsolatorSetup(frequency=f, sai=SAIModel(inertance=600.0,
                                                                        friction=0.0, model="ideal")))
    f = np.array([0.5, 1.0, 3.0])
    Hs = stepped_sine(net_at, f, output="payload", input="base", min_settle=15.0)
    np.testing.assert_allclose(Hs, closed_form_T(f, 600.0), rtol=1e-5)


# ------------------------------------------------------------------ semi-active envelope
def test_the_envelope_without_friction_is_the_linear_transmissibility():
    """No friction and 0 A (F_MR(0) = 0): the SAI is an inerter and c_vis, linear, so the
    RMS ratio of the steady runs is the transfer function's magnitude."""
    from inerter.analysis import frequency_response, semi_active_envelope
    from inerter.device import PROTOTYPE
    from inerter.systems import IsolatorSetup, SAIModel, isolator_network

    f = np.array([0.4, 0.9, 1.3, 3.0, 8.0])
    env = semi_active_envelope(f, [0.0], friction=0.0)
    sai = SAIModel(inertance=PROTOTYPE.inertance, friction=0.0, mr_force=0.0,
                   viscous=PROTOTYPE.viscous_coefficient, model="ideal")
    H = frequency_response(isolator_network(IsolatorSetup(device="sai", sai=sai)), f,
                           output="payload", friction="remove")
    np.testing.assert_allclose(env["rms"][:, 0], np.abs(H), rtol=1e-5)
    np.testing.assert_allclose(env["peak"][:, 0], np.abs(H), rtol=1e-4)


def test_the_envelope_is_the_best_fixed_current_and_agrees_with_a_simulation():
    from inerter.analysis import semi_active_envelope
    from inerter.device import PROTOTYPE
    from inerter.engine import simulate
    from inerter.systems import IsolatorSetup, SAIModel, isolator_network

    f = np.array([0.6, 1.0, 1.5, 4.0])
    cur = np.array([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    env = semi_active_envelope(f, cur)
    assert np.all(env["envelope"][:, None] <= env["rms"] + 1e-15)
    j = [list(cur).index(c) for c in env["envelope_current_A"]]
    np.testing.assert_array_equal(env["envelope"], env["rms"][np.arange(f.size), j])
    # the SAI helps near resonance, not above it (its inerter transmits b/(m+b))
    assert env["helps"][1] and not env["helps"][3]
    # where several currents tie to round-off (every one locks the device at 0.2 Hz), the
    # least of them is the envelope's current, not whichever round-off favours
    low = semi_active_envelope([0.2, 0.3], cur)  # (old argmin: 0 A, then 0.2 A)
    assert np.ptp(low["rms"]) < 1e-6 and np.all(low["envelope_current_A"] == 0.0)
    assert env["envelope"][3] == pytest.approx(600.0 / (557.0 + 600.0), rel=0.05)
    # one point against a plain simulation (DOP853, stick-slip events), RMS over 2 cycles
    fk, ck = 1.0, 0.6
    sai = SAIModel(inertance=PROTOTYPE.inertance,
                   friction=PROTOTYPE.friction + float(PROTOTYPE.field_force(ck)),
                   mr_force=0.0, viscous=PROTOTYPE.viscous_coefficient, model="ideal")
    r = simulate(isolator_network(IsolatorSetup(device="sai", sai=sai, frequency=fk)),
                 duration=17.0, dt=1e-3, substeps=4, solver="dop853")
    m = r.time >= 15.0 - 1e-9
    a = r.node("payload")[2][m]
    rms = np.sqrt(np.mean(a[:-1] ** 2)) / (0.05 * (2 * np.pi * fk) ** 2 / np.sqrt(2))
    k = list(cur).index(ck)
    assert env["rms"][1, k] == pytest.approx(rms, rel=2e-3)
    # the single-run path (one simulate per point, no batched kernel) gives the same
    single = semi_active_envelope(f, cur, engine="single")
    np.testing.assert_allclose(single["rms"], env["rms"], rtol=2e-3)
    np.testing.assert_allclose(single["peak"], env["peak"], rtol=1e-4)
    np.testing.assert_array_equal(single["helps"], env["helps"])


def test_transmissibility_cli_envelope(tmp_path):
    import subprocess
    import sys

    import pandas as pd

    out = tmp_path / "tr.csv"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "transmissibility", "--envelope",
                        "--points", "40", "--envelope-points", "8", "--currents", "0,0.5,1",
                        "--output", str(out)], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert "the SAI helps at" in p.stdout
    df = pd.read_csv(out)
    for col in ("envelope_transmissibility", "envelope_current_A",
                "conventional_transmissibility", "rms_transmissibility_0.5A"):
        assert df[col].notna().sum() == 8, col
    for bad in (["--currents", "0:2:3"], ["--currents", "a,b"], ["--envelope-points", "0"]):
        p = subprocess.run([sys.executable, "-m", "inerter.cli", "transmissibility",
                            "--envelope", *bad, "--output", str(tmp_path / "x.csv")],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 2 and "Traceback" not in p.stderr, (bad, p.stderr)
        assert not (tmp_path / "x.csv").exists()


def test_the_sais_dynamic_stiffness_is_its_closed_form():
    """Slipping: the inerter in series with the screw, ``-bω²(k+iωc)/(k+iωc-bω²)``, a
    mode at √(k_s/b)/2π; stuck: the screw alone."""
    from inerter.analysis import dynamic_stiffness
    from inerter.systems import RigSetup, SAIModel, rig_network

    sai = SAIModel(inertance=600.0, friction=310.0, mr_force=0.0, screw_stiffness=5.5e6,
                   screw_damping=7000.0)
    net = rig_network(RigSetup(sai=sai))
    f = np.array([0.5, 5.0, 15.0, 40.0])
    w = 2 * np.pi * f
    ks = 5.5e6 + 1j * w * 7000.0
    slip = -600.0 * w ** 2 * ks / (ks - 600.0 * w ** 2)
    np.testing.assert_allclose(dynamic_stiffness(net, f), slip, rtol=1e-10)
    np.testing.assert_allclose(dynamic_stiffness(net, f, friction="stuck"), ks, rtol=1e-7)
    fine = np.linspace(10.0, 20.0, 2001)
    peak = fine[np.argmax(np.abs(dynamic_stiffness(net, fine)))]
    assert peak == pytest.approx(np.sqrt(5.5e6 / 600.0) / (2 * np.pi), rel=0.01)


def test_default_isolator_takes_the_device_chain_and_matches_the_independent_solver():
    """The default SAI is the prototype through its chain: b, f and the off-state c_vis
    (which adds to the isolator's own damper); the MR bound is F_MR(1 A)."""
    from inerter.device import PROTOTYPE

    setup = IsolatorSetup()
    assert setup.sai.viscous == PROTOTYPE.viscous_coefficient > 700
    assert (setup.sai.inertance, setup.sai.friction) == (PROTOTYPE.inertance, PROTOTYPE.friction)
    assert setup.f_max == PROTOTYPE.max_field_force
    res = run_isolator(setup, duration=6.0)
    ref = _reference().solve_sdof_scipy(damping=1500.0 + PROTOTYPE.viscous_coefficient,
                                        inertance=PROTOTYPE.inertance,
                                        friction=PROTOTYPE.friction, t_end=6.0,
                                        t_eval=res.time, rtol=1e-11, atol=1e-13)
    x = res.result.node("payload")[0]
    assert np.max(np.abs(x - ref["x"])) < 1e-7 * np.max(np.abs(ref["x"]))
    # the paper's eq. 10 (no c_vis) is a different system: at 1 Hz the SAI-loaded
    # isolator (0.69 Hz) is above its resonance, where more damping transmits more
    paper = run_isolator(IsolatorSetup(sai=SAIModel(friction=310.0, model="ideal")), duration=6.0)
    assert res.steady_amplitude() > paper.steady_amplitude() * 1.05


def test_run_frames_equals_run_frame_for_mixed_devices_and_record_lengths():
    """Frames of different devices and motions of different lengths in one call: grouped
    into compiled batches by structure and grid, each result bitwise its own run."""
    from inerter.structures import ShearFrame, kanai_tajimi, run_frame, run_frames

    a, b = kanai_tajimi(duration=4.0, seed=1), kanai_tajimi(duration=5.0, seed=2)
    cases = [(ShearFrame(), a), (ShearFrame(device="sai"), b), (ShearFrame(device="tid"), a),
             (ShearFrame(device="sai", device_storey=2), a), (ShearFrame(device="sai"), a)]
    summaries = run_frames(cases, reduce=lambda r: r.summary())  # (each run's, as it ends)
    for (frame, motion), res, s in zip(cases, run_frames(cases), summaries):
        one = run_frame(frame, motion)
        assert np.array_equal(res.result.x, one.result.x) and np.array_equal(res.time, one.time)
        assert s.keys() == one.summary().keys() and all(
            np.array_equal(v, one.summary()[k]) for k, v in s.items())
