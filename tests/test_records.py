"""Records of any column names and units (``columns=`` / ``--columns``), checked on the
real MR-damper record of ``../shared/data`` and on synthetic records."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from inerter import InerterValueError, SAIModel
from inerter.identify import synthesize_record
from inerter.io import parse_column_map, read_record, write_record

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "mr-damper" / "ranran_50.csv"
REAL_MAP = "time_s=t,displacement_m=D*0.01,velocity_m_s=V*0.01,voltage_V=Y,force_N=F"


def test_column_map_parses_names_columns_and_scales():
    m = parse_column_map(REAL_MAP)
    assert m == {"time_s": ("t", 1.0), "x1_m": ("D", 0.01), "velocity_m_s": ("V", 0.01),
                 "voltage_V": ("Y", 1.0), "force_N": ("F", 1.0)}
    assert parse_column_map(" force_N = F * -1e3 ")["force_N"] == ("F", -1e3)


@pytest.mark.parametrize("text, needle", [
    ("", "empty"), ("time_s", "NAME=COLUMN"), ("speed=V", "unknown name 'speed'"),
    ("force_N=F*abc", "'abc' of 'force_N' is not a number"), ("force_N=F*0", "nonzero"),
    ("force_N=F*inf", "finite"), ("force_N=F,force_N=G", "twice"), ("force_N=*2", "names no column"),
])
def test_column_map_errors_name_the_problem(text, needle):
    with pytest.raises(InerterValueError, match="--columns") as exc:
        parse_column_map(text)
    assert needle in str(exc.value)


@pytest.mark.skipif(not DATA.exists(), reason="the shared data folder is not beside this checkout")
def test_the_real_mr_damper_record_reads_in_si_and_is_self_consistent():
    r = read_record(DATA, columns=REAL_MAP)
    assert r.time.size == 74068 and abs(r.sample_rate - 3004.8) < 0.5
    # the published velocity is the derivative of the displacement (cm and cm/s -> SI)
    v_num = np.gradient(r.x1, r.time)
    assert np.corrcoef(v_num, r.velocity)[0, 1] > 0.99
    assert 0.5 < np.std(v_num) / np.std(r.velocity) < 2.0
    assert np.max(np.abs(r.x1)) < 0.05 and 0.1 < np.max(np.abs(r.velocity)) < 2.0
    # the command switches between two levels, about 0 V and 2.25 V (with brief switching
    # transients, -0.43 to 2.69 V, in under 0.2 % of the samples)
    lo, hi = np.percentile(r.voltage, [1, 99])
    assert abs(lo) < 0.05 and abs(hi - 2.25) < 0.05
    assert 0.2 < np.mean(r.voltage > 1.0) < 0.8
    assert 500 < np.max(np.abs(r.force)) < 3000  # a ~1-3 kN damper, in N
    assert r.current is None


def _synthetic():
    return synthesize_record(SAIModel(mr_force=800.0), amplitude=0.02, frequency=1.0,
                             cycles=3, current=0.5, name="syn.csv", seed=3)


def test_a_record_in_other_names_and_units_reads_as_the_canonical_one(tmp_path):
    rec = _synthetic()
    write_record(rec, tmp_path / "canon.csv")
    canon = read_record(tmp_path / "canon.csv")
    df = pd.DataFrame({"t (ms)": canon.time * 1e3, "disp (mm)": canon.x1 * 1e3,
                       "load (kN)": canon.force / 1e3, "I": canon.current})
    df.to_csv(tmp_path / "own.csv", index=False)
    own = read_record(tmp_path / "own.csv",
                      columns="time_s=t (ms)*1e-3,x1_m=disp (mm)*1e-3,force_N=load (kN)*1e3,current_A=I")
    for a, b in ((own.time, canon.time), (own.x1, canon.x1), (own.force, canon.force)):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-15)
    assert own.current == canon.current
    # only a velocity: the displacement is its integral (to the trapezoid rule's error)
    v = np.gradient(canon.x1, canon.time)
    pd.DataFrame({"t": canon.time, "v": v, "F": canon.force}).to_csv(tmp_path / "vel.csv",
                                                                     index=False)
    vel = read_record(tmp_path / "vel.csv", columns="time_s=t,velocity_m_s=v,force_N=F")
    np.testing.assert_array_equal(vel.velocity, v)
    x = canon.x1 - canon.x1[0]
    assert np.max(np.abs(vel.x1 - x)) < 1e-3 * np.max(np.abs(x))


@pytest.mark.parametrize("cols, needle", [
    ("time_s=t,force_N=F", "x1_m or velocity_m_s"),
    ("time_s=t,x1_m=D,force_N=load", "load (for force_N)"),
    ("x1_m=D,force_N=F", "time_s (mapped to none)"),
])
def test_missing_mapped_columns_are_one_line_errors_naming_the_file(tmp_path, cols, needle):
    pd.DataFrame({"t": np.arange(60) * 1e-3, "D": np.zeros(60), "F": np.zeros(60)}).to_csv(
        tmp_path / "r.csv", index=False)
    with pytest.raises(InerterValueError) as exc:
        read_record(tmp_path / "r.csv", columns=cols)
    assert "r.csv" in str(exc.value) and needle in str(exc.value)


def test_identify_with_a_column_map_fits_like_the_canonical_record(tmp_path):
    rec = _synthetic()
    write_record(rec, tmp_path / "canon.csv")
    canon = read_record(tmp_path / "canon.csv")
    pd.DataFrame({"t": canon.time, "D": canon.x1 * 100, "F": canon.force,
                  "I": canon.current}).to_csv(tmp_path / "own.csv", index=False, float_format="%.17g")

    def run(*args):
        return subprocess.run([sys.executable, "-m", "inerter.cli", "identify", *args],
                              capture_output=True, text=True, timeout=600)

    a = run(str(tmp_path / "canon.csv"), "--friction", "310", "--output", str(tmp_path / "a.json"))
    b = run(str(tmp_path / "own.csv"), "--friction", "310", "--columns",
            "time_s=t,displacement_m=D*0.01,force_N=F,current_A=I",
            "--output", str(tmp_path / "b.json"))
    assert a.returncode == 0 and b.returncode == 0, (a.stderr, b.stderr)
    ja, jb = (pd.read_json(tmp_path / f"{k}.json", typ="series") for k in "ab")
    for key in ("screw_stiffness_N_per_m", "screw_damping_Ns_per_m"):
        assert jb[key]["value"] == pytest.approx(ja[key]["value"], rel=1e-6)
    bad = run(str(tmp_path / "own.csv"), "--columns", "time_s=t,x1_m=D*cm,force_N=F",
              "--output", str(tmp_path / "c.json"))
    assert bad.returncode == 2 and "'cm'" in bad.stderr and "Traceback" not in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1 and not (tmp_path / "c.json").exists()
