"""Identification: parameter recovery from synthetic records, bad input, fit files."""
from __future__ import annotations

import json
import re
from dataclasses import replace
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inerter import InerterValueError, SAIModel
from inerter.identify import (
    fit_kinematics,
    fit_rig,
    identify_friction,
    load_params,
    synthesize_record,
)
from inerter.io import Record, read_record, write_record

ROOT = Path(__file__).resolve().parents[1]
TRUTH = {"screw_stiffness_N_per_m": 4.2e6, "screw_damping_Ns_per_m": 9000.0, "friction_N": 280.0,
         "mr_force_N[0.5]": 1900.0, "mr_force_N[1.0]": 3300.0, "force_offset_N": -25.0}
CASES = [(0.5, 0.5), (0.5, 1.0), (1.0, 1.0)]  # (current, frequency)


def _sai(current):
    return SAIModel(friction=TRUTH["friction_N"], mr_force=TRUTH[f"mr_force_N[{current}]"],
                    screw_stiffness=TRUTH["screw_stiffness_N_per_m"],
                    screw_damping=TRUTH["screw_damping_Ns_per_m"])


@pytest.fixture(scope="module")
def synthetic_records():
    slow = synthesize_record(SAIModel(friction=TRUTH["friction_N"], mr_force=0.0,
                                      screw_stiffness=TRUTH["screw_stiffness_N_per_m"],
                                      screw_damping=TRUTH["screw_damping_Ns_per_m"]),
                             amplitude=0.01, frequency=0.1, cycles=2, start=3.0, current=0.0,
                             name="slow.csv", seed=1, offset=TRUTH["force_offset_N"], jitter=0.2)
    recs = [synthesize_record(_sai(c), amplitude=0.02, frequency=f, cycles=4, start=1.37 + k,
                              current=c, name=f"r{k}.csv", seed=10 + k, sample_rate=1000.0,
                              offset=TRUTH["force_offset_N"], jitter=0.2, noise=0.01,
                              harmonic_distortion=0.02)
            for k, (c, f) in enumerate(CASES)]
    return slow, recs


def test_friction_from_the_slow_record(synthetic_records):
    slow, _ = synthetic_records
    fe = identify_friction(slow)
    assert abs(fe.friction - TRUTH["friction_N"]) < 3 * fe.friction_stderr + 1e-9
    assert abs(fe.friction - TRUTH["friction_N"]) < 0.02 * TRUTH["friction_N"]
    assert abs(fe.offset - TRUTH["force_offset_N"]) < 3 * fe.offset_stderr + 0.5


def test_kinematics_fit_recovers_the_distorted_motion(synthetic_records):
    _, recs = synthetic_records
    k = fit_kinematics(recs[1])
    assert k.method == "harmonic"
    assert abs(k.frequency - 1.0) < 1e-4
    t = recs[1].time
    w = 2 * np.pi
    a_true = -0.02 * w**2 * np.sin(w * t) - 0.02 * 0.02 * (3 * w) ** 2 * np.sin(3 * w * t + 0.4)
    assert np.max(np.abs(k.a - a_true)) < 0.01 * np.max(np.abs(a_true))


@pytest.mark.slow
def test_joint_fit_recovers_the_truth(synthetic_records):
    slow, recs = synthetic_records
    fe = identify_friction(slow)
    fit = fit_rig(recs, friction=fe.friction)
    for name, tol in (("screw_stiffness_N_per_m", 0.02), ("screw_damping_Ns_per_m", 0.10),
                      ("mr_force_N[0.5]", 0.02), ("mr_force_N[1.0]", 0.02)):
        v, se, tv = fit.values[name], fit.stderr[name], TRUTH[name]
        assert abs(v - tv) < tol * abs(tv), (name, v, tv)
        # the friction was estimated (not exact), which the MR forces absorb: widen by it
        extra = 3 * fe.friction_stderr + abs(fe.friction - TRUTH["friction_N"]) if "mr" in name else 0
        assert abs(v - tv) < 3 * se + extra, (name, v, se, tv)
    assert abs(fit.values["force_offset_N"] - TRUTH["force_offset_N"]) < 3 * fit.stderr["force_offset_N"] + 2.0
    for rms in fit.rms_residual.values():  # residual ~ the 1 % noise
        assert rms < 0.02 * 4000
    d = json.loads(fit.to_json())
    assert set(d["mr_force_N"]) == {"0.5", "1.0"}
    assert d["screw_stiffness_N_per_m"]["stderr"] > 0


@pytest.mark.slow
def test_identify_rig_is_the_papers_workflow(synthetic_records, tmp_path):
    """Friction from the slow 0 A record first, then the joint fit of the others: the same
    numbers as the two steps by hand; the CLI writes what the API returns."""
    from inerter.identify import identify_rig

    slow, recs = synthetic_records
    ident = identify_rig([recs[0], slow, *recs[1:]])
    fe = identify_friction(slow)
    by_hand = fit_rig(recs, friction=fe.friction)
    assert ident.friction_source == "record" and ident.friction_record == "slow.csv"
    assert ident.records == recs and ident.friction_stderr == fe.friction_stderr
    assert ident.fit.values == by_hand.values
    d = ident.to_dict()
    assert d["friction_N"]["stderr"] == fe.friction_stderr and d["friction_record"] == "slow.csv"
    assert d["friction_source"].startswith("from slow.csv")
    fixed = identify_rig(recs, friction=300.0)
    assert fixed.friction_source == "fixed" and fixed.fit.values["friction_N"] == 300.0
    with pytest.raises(InerterValueError, match="only a friction record"):
        identify_rig([slow])
    paths = []
    for r in (slow, *recs):
        write_record(r, tmp_path / r.name)
        paths.append(str(tmp_path / r.name))
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "identify", *paths, "--output",
                        str(tmp_path / "fit.json"), "--report", str(tmp_path / "fit.md")],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    from_files = identify_rig([read_record(q) for q in paths])
    written, expected = (json.loads(t) for t in ((tmp_path / "fit.json").read_text(),
                                                 from_files.to_json()))
    written.pop("fit_time_s"), expected.pop("fit_time_s")
    assert written == expected
    def untimed(md):
        return re.sub(r"[0-9.]+ s;", "", md)

    assert untimed((tmp_path / "fit.md").read_text()) == untimed(from_files.to_markdown())
    assert from_files.fit.values["friction_N"] == pytest.approx(fe.friction, rel=1e-6)


@pytest.mark.slow
def test_joint_fit_on_records_from_the_independent_solver():
    from inerter.testing import scipy_reference as ref
    rng = np.random.default_rng(5)
    recs = []
    for k, (c, f) in enumerate(CASES):
        bound = TRUTH["friction_N"] + TRUTH[f"mr_force_N[{c}]"]
        t = np.arange(0, 5.0, 1e-3)
        sol = ref.solve_rig_scipy(frequency=f, bound=bound, t_end=5.0, t_eval=t,
                                  stiffness=TRUTH["screw_stiffness_N_per_m"],
                                  damping=TRUTH["screw_damping_Ns_per_m"], rtol=1e-10,
                                  atol=1e-13)
        keep = t >= 1.0
        x1 = 0.02 * np.sin(2 * np.pi * f * t[keep])
        force = sol["force"][keep] + rng.normal(0, 0.01 * 4000, keep.sum())
        recs.append(Record(f"ivp{k}.csv", t[keep], x1, force, c))
    fit = fit_rig(recs, friction=TRUTH["friction_N"])
    for name, tol in (("screw_stiffness_N_per_m", 0.02), ("screw_damping_Ns_per_m", 0.10),
                      ("mr_force_N[0.5]", 0.02), ("mr_force_N[1.0]", 0.02)):
        v, se, tv = fit.values[name], fit.stderr[name], TRUTH[name]
        assert abs(v - tv) < tol * abs(tv), (name, v, tv)
        assert abs(v - tv) < 3 * se, (name, v, se, tv)
    assert abs(fit.values["force_offset_N"]) < 3 * fit.stderr["force_offset_N"]


def test_friction_must_be_identifiable():
    rec = synthesize_record(_sai(0.5), amplitude=0.02, frequency=1.0, cycles=2, current=0.5,
                            name="a.csv")
    with pytest.raises(InerterValueError, match="not identifiable"):
        fit_rig([rec])


# ----------------------------------------------------------------------------- files
def _valid_csv(n=200, current=True):
    t = np.arange(n) * 1e-3 + 3.2
    lines = ["# logger v2, channel map below", "time_s,x1_m,force_N" + (",current_A" if current else "") + ",temp_C"]
    for ti in t:
        row = f"{ti:.6f},{0.02 * np.sin(2 * np.pi * ti):.8f},{1000 * np.sign(np.cos(2 * np.pi * ti)):.3f}"
        lines.append(row + (",0.5" if current else "") + ",21.5")
    return "\n".join(lines) + "\n"


def test_read_record_tolerates_comments_extra_columns_and_offsets(tmp_path):
    p = tmp_path / "ok.csv"
    p.write_text(_valid_csv())
    r = read_record(p)
    assert r.current == 0.5 and r.time.size == 200 and r.time[0] == pytest.approx(3.2)
    r2 = Record("w.csv", r.time, r.x1, r.force, None)
    write_record(r2, tmp_path / "w.csv")
    back = read_record(tmp_path / "w.csv")
    np.testing.assert_allclose(back.force, r.force)
    assert back.current is None


BAD = {
    "missing": None,
    "empty": "",
    "header_only": "time_s,x1_m,force_N\n",
    "missing_column": "time_s,x1_m\n" + "\n".join(f"{i},0" for i in range(100)),
    "non_numeric": _valid_csv().replace("21.5", "21.5", 1).replace(",1000.000,", ",abc,", 1),
    "nan": _valid_csv().replace(",1000.000,", ",nan,", 1),
    "inf": _valid_csv().replace(",1000.000,", ",inf,", 1),
    "not_increasing": _valid_csv().replace("3.201000", "3.100000", 1),
    "semicolons": _valid_csv().replace(",", ";"),
    "too_few": "\n".join(_valid_csv().splitlines()[:12]) + "\n",
    "mixed_currents": _valid_csv().replace(",0.5,", ",1.0,", 5),
}
NEEDLES = {
    "missing": "no such file", "empty": "empty", "header_only": "no data",
    "missing_column": "force_N", "non_numeric": "line", "nan": "not finite", "inf": "not finite",
    "not_increasing": "strictly increasing", "semicolons": "semicolons", "too_few": "samples",
    "mixed_currents": "mixed currents",
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_records_one_line_exit_2_naming_the_file(tmp_path, case):
    p = tmp_path / f"{case}.csv"
    if BAD[case] is not None:
        p.write_text(BAD[case])
    with pytest.raises(InerterValueError, match=NEEDLES[case]) as exc:
        read_record(p)
    assert p.name in str(exc.value)
    proc = subprocess.run([sys.executable, "-m", "inerter.cli", "identify", str(p), "--output",
                           str(tmp_path / "fit.json")], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2
    err = proc.stderr.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    assert p.name in err and NEEDLES[case] in err
    assert not (tmp_path / "fit.json").exists()


MUTATIONS = ["nan", "text", "drop_col", "delimiter", "swap_time", "truncate", "mixed", "blank_cell"]


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(kind=st.sampled_from(MUTATIONS), row=st.integers(min_value=2, max_value=150),
       junk=st.text(alphabet="abcxyz!@$%^&*()", min_size=1, max_size=5))
def test_malformed_csvs_are_always_rejected_cleanly(tmp_path, kind, row, junk):
    lines = _valid_csv().splitlines()
    hdr = 1
    i = hdr + row
    cells = lines[i].split(",")
    if kind == "nan":
        cells[2] = "nan"
    elif kind == "text":
        cells[1] = junk
    elif kind == "drop_col":
        cells = cells[:-2]
    elif kind == "blank_cell":
        cells[0] = ""
    elif kind == "swap_time":
        cells[0] = lines[i - 1].split(",")[0]
    elif kind == "mixed":
        cells[3] = "0.9"
    lines[i] = ",".join(cells)
    if kind == "delimiter":
        lines = [ln.replace(",", ";") for ln in lines]
    if kind == "truncate":
        lines = lines[: 2 + row % 40]
    p = tmp_path / "m.csv"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(InerterValueError) as exc:
        read_record(p)
    assert "m.csv" in str(exc.value)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(blob=st.binary(max_size=400))
def test_random_bytes_never_raise_anything_else(tmp_path, blob):
    p = tmp_path / "junk.csv"
    p.write_bytes(blob)
    with pytest.raises(InerterValueError):
        read_record(p)


def test_fit_file_feeds_back_into_the_rig(tmp_path):
    fit = {
        "screw_stiffness_N_per_m": {"value": 4.2e6, "stderr": 1.0},
        "screw_damping_Ns_per_m": {"value": 9000.0, "stderr": 1.0},
        "friction_N": {"value": 280.0, "stderr": None},
        "mr_force_N": {"0.5": {"value": 1900.0, "stderr": 1.0}},
        "force_offset_N": {"value": 0.0, "stderr": 1.0},
        "inertance_kg": {"value": 600.0, "stderr": None},
    }
    fp = tmp_path / "fit.json"
    fp.write_text(json.dumps(fit))
    assert load_params(fp)["mr_force"] == {"0.5": 1900.0}
    out = tmp_path / "rig.csv"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "rig", "--params", str(fp), "--current",
                        "0.5", "--duration", "3", "--output", str(out)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    import pandas as pd

    from inerter import RigSetup, run_rig

    df = pd.read_csv(out)
    ref = run_rig(RigSetup(sai=_sai(0.5)), duration=3.0)
    np.testing.assert_allclose(df["force_N"], ref.force, rtol=0, atol=1e-5)
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "rig", "--params", str(fp), "--current",
                        "0.7", "--output", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 2 and "0.7" in p.stderr
    # the other commands take the fit too: the isolator with the identified F_MR(0.5 A)
    iso = tmp_path / "iso.csv"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "isolate", "--params", str(fp),
                        "--current", "0.5", "--model", "nonlinear", "--duration", "3", "--output",
                        str(iso)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    from inerter.systems import IsolatorSetup, run_isolator

    sai = replace(_sai(0.5), inertance=600.0)
    ref_iso = run_isolator(IsolatorSetup(sai=sai), duration=3.0)
    np.testing.assert_allclose(pd.read_csv(iso)["payload_acceleration_m_s2"],
                               ref_iso.payload_acceleration, rtol=0, atol=1e-6)
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "track", "--params", str(fp),
                        "--duration", "2", "--output", str(tmp_path / "tr.csv")],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
