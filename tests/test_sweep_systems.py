"""Sweeps of every system (issue 19, item 3): a ride or frame row is its single command
with those values and that seed, the same in process, resumed and on Dask; bad
specifications are refused before anything is written."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from inerter import InerterValueError
from inerter.sweep import SweepSpec, run_chunk, run_sweep, samples

RIDE_KEYS = ("body_acceleration_rms_m_s2", "weighted_body_acceleration_rms_m_s2",
             "vdv_m_s1_75", "suspension_travel_rms_m", "suspension_travel_peak_m",
             "dynamic_tyre_load_rms_N", "mean_mr_power_W", "stick_slip_events")


def ride_spec(**kw):
    base = dict(system="ride", fixed={"controller": "skyhook", "road_class": "C"},
                ranges={"c_sky": "800:4000"}, samples=2, seeds="3:5", duration=4.0,
                chunk_size=4)
    base.update(kw)
    return SweepSpec(**base)


def test_ride_rows_are_their_single_runs_bitwise(tmp_path):
    """Every row (sample x seed, batched on every core) is run_ride with its gain and seed;
    one of them is also the `inerter ride` command's JSON, to the last digit."""
    from inerter.ride import run_ride

    sp = ride_spec()
    df = run_sweep(sp, tmp_path / "rides.csv")
    assert len(df) == 6 and list(df["seed"]) == [3, 4, 5, 3, 4, 5]
    assert list(df["sample"]) == [0, 0, 0, 1, 1, 1]
    gains = samples(sp)["c_sky"]
    for i, row in df.iterrows():
        assert row["c_sky_Ns_per_m"] == gains[i // 3]
        m = run_ride(controller="skyhook", seed=int(row["seed"]), duration=4.0,
                     c_sky=float(row["c_sky_Ns_per_m"])).metrics()
        for k in RIDE_KEYS:
            assert row[k] == m[k], (i, k)
        assert row["status"] == 0
    # the rows differ from each other (the roads and gains reached the runs)
    assert df["weighted_body_acceleration_rms_m_s2"].nunique() == 6
    row = df.iloc[4]
    out = tmp_path / "one.json"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "ride", "--controller", "skyhook",
                        "--seed", str(int(row["seed"])), "--duration", "4",
                        "--c-sky", repr(float(row["c_sky_Ns_per_m"])), "--output", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    single = json.loads(out.read_text())
    for k in (*RIDE_KEYS, "c_sky_Ns_per_m"):
        assert single[k] == row[k], k
    back = pd.read_csv(tmp_path / "rides.csv")
    assert set(back["controller"]) == {"skyhook"}
    np.testing.assert_allclose(back["mean_mr_power_W"], df["mean_mr_power_W"], rtol=1e-9)


def test_clipped_optimal_and_passive_rides_by_seed_alone():
    """Only seeds (no range): one row per seed; the clipped-optimal law's LQR gains and the
    passive SAI (no controller: the plain batch) give their single runs too."""
    from inerter.ride import run_ride

    for ctl in ("clipped-optimal", "passive"):
        sp = SweepSpec(system="ride", fixed={"controller": ctl}, seeds="1:2", duration=3.0)
        assert sp.samples == 1 and sp.n_rows == 2
        got = run_chunk(sp, 0, 2)
        for k, seed in enumerate((1, 2)):
            m = run_ride(controller=ctl, seed=seed, duration=3.0).metrics()
            for key in RIDE_KEYS:
                assert got[key][k] == m[key], (ctl, key)


def test_interrupted_ride_sweep_resumes_to_the_same_table(tmp_path):
    full = run_sweep(ride_spec(), tmp_path / "full.nc")
    out = tmp_path / "part.csv"

    def stop_after_one(done, total):
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(ride_spec(), out, progress=stop_after_one)
    assert len(list((tmp_path / "part.csv.parts").glob("chunk_*.npz"))) == 1
    resumed = run_sweep(ride_spec(), out)
    pd.testing.assert_frame_equal(full.drop(columns=["controller", "road_class"],
                                            errors="ignore"),
                                  resumed.drop(columns=["controller", "road_class"]))
    import xarray as xr

    with xr.open_dataset(tmp_path / "full.nc") as ds:
        assert ds.attrs["controller"] == "skyhook" and ds.attrs["system"] == "ride"
        assert ds["suspension_travel_rms_m"].attrs["units"] == "m"
        assert list(ds["seed"].values) == [3, 4, 5, 3, 4, 5]


def test_structure_rows_are_the_structure_command(tmp_path):
    """A frame row per Kanai-Tajimi seed (all frames of a chunk side by side) is the
    controlled part of `inerter structure`'s JSON for that seed and those values."""
    sp = SweepSpec(system="structure", fixed={"storeys": 3, "device": "sai"},
                   ranges={"bound": "1e4:4e4"}, samples=2, seeds="2:3", duration=4.0)
    df = run_sweep(sp, tmp_path / "frames.csv")
    assert len(df) == 4 and (df["status"] == 0).all()
    assert {f"peak_drift_m_{i}" for i in (1, 2, 3)} <= set(df.columns)
    row = df.iloc[3]
    out = tmp_path / "s.json"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "structure", "--storeys", "3",
                        "--bound", repr(float(row["bound_N"])), "--seed", str(int(row["seed"])),
                        "--duration", "4", "--output", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    ctl = json.loads(out.read_text())["controlled"]
    for key in ("peak_drift_m", "rms_drift_m", "peak_floor_acceleration_m_s2"):
        for i in range(3):
            assert row[f"{key}_{i + 1}"] == ctl[key][i], (key, i)
    assert df["peak_drift_m_1"].nunique() == 4


@pytest.mark.slow
def test_ride_sweep_on_a_dask_cluster_is_the_same(tmp_path, dask_scheduler):
    local = run_sweep(ride_spec(), tmp_path / "a.csv")
    remote = run_sweep(ride_spec(), tmp_path / "b.csv", scheduler=dask_scheduler)
    pd.testing.assert_frame_equal(local, remote)


@pytest.mark.parametrize("kw,match", [
    ({"system": "boat"}, "unknown system 'boat'; --system is one of rig, isolate, track, ride, structure"),
    ({"ranges": {"amplitude": "0.01"}}, "unknown sweep parameter `amplitude` for --system ride"),
    ({"fixed": {}, "ranges": {"controller": "1:2"}}, "controller.*cannot vary"),
    ({"fixed": {"controller": "magic"}}, "controller.*one of none, passive"),
    ({"seeds": "5:1"}, "empty or reversed"),
    ({"seeds": "a:b"}, "seeds.*A:B"),
    ({"ranges": {"alpha": "0.5:2"}}, "alpha.*<= 1"),
    ({"ranges": {"speed": "0:30"}}, "speed.*> 0"),
    ({"duration": 2.0}, "at least 3 s"),
    ({"model": "exact"}, "model.*ideal, nonlinear"),
])
def test_bad_ride_specifications(kw, match):
    with pytest.raises(InerterValueError, match=match):
        ride_spec(**kw)


def test_bad_structure_and_rig_specifications():
    with pytest.raises(InerterValueError, match="storey.*between 1 and `storeys` \\(2\\)"):
        SweepSpec(system="structure", fixed={"storeys": 2, "storey": 3}, seeds="1:2")
    with pytest.raises(InerterValueError, match="storeys.*whole number"):
        SweepSpec(system="structure", ranges={"storeys": "2:5"}, seeds="1:2")
    with pytest.raises(InerterValueError, match="no random excitation"):
        SweepSpec(ranges={"amplitude": "0.01:0.02"}, seeds="1:3")


def test_sweep_cli_ride_contract_and_bad_input(tmp_path):
    """The issue's command line (shortened), and one-line errors with nothing written."""
    out = tmp_path / "rides.csv"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "sweep", "--system", "ride",
                        "--controller", "skyhook", "--road-class", "C", "--speed", "20",
                        "--duration", "3", "--seeds", "1:2", "--output", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    df = pd.read_csv(out)
    assert list(df["seed"]) == [1, 2] and (df["speed_m_s"] == 20).all()
    assert "weighted_body_acceleration_rms_m_s2" in df.columns
    for args, needle in (
            (["--system", "boat", "--seeds", "1:2"], "unknown system 'boat'"),
            (["--system", "ride", "--amplitude", "0.01", "--seeds", "1:2"],
             "unknown sweep parameter `amplitude` for --system ride"),
            (["--system", "ride", "--seeds", "9:3"], "empty or reversed"),
            (["--system", "ride", "--controller", "a:b", "--seeds", "1:2"], "one of"),
            (["--system", "ride", "--alpha", "3", "--seeds", "1:2"], "alpha"),
            (["--system", "ride"], "nothing to sweep")):
        bad = tmp_path / "bad.csv"
        p = subprocess.run([sys.executable, "-m", "inerter.cli", "sweep", *args, "--duration",
                            "3", "--output", str(bad)], capture_output=True, text=True,
                           timeout=600)
        assert p.returncode == 2 and needle in p.stderr, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1
        assert not bad.exists() and not (tmp_path / "bad.csv.parts").exists()


def test_isolate_and_track_rows_are_their_single_runs(tmp_path):
    """Isolator and tracking rows (sampled options, each compensator) are the runs the
    single commands make with those values: the same setups, the same numbers."""
    from inerter.controllers import Target
    from inerter.device import PROTOTYPE
    from inerter.systems import (
        IsolatorSetup,
        SAIModel,
        TrackSetup,
        run_isolator,
        run_track,
    )

    sp = SweepSpec(system="isolate", ranges={"frequency": "0.8:2", "friction": "100:400"},
                   fixed={"controller": "inertance"}, samples=3, duration=4.0)
    got = run_chunk(sp, 0, 3)
    v = samples(sp)
    for k in range(3):
        sai = SAIModel(inertance=600.0, friction=float(v["friction"][k]),
                       viscous=IsolatorSetup().sai.viscous, screw_stiffness=PROTOTYPE.screw_stiffness,
                       screw_damping=PROTOTYPE.screw_damping, model="ideal")
        r = run_isolator(IsolatorSetup(frequency=float(v["frequency"][k]), sai=sai,
                                       target=Target(600.0)), duration=4.0)
        assert got["steady_payload_acceleration_m_s2"][k] == r.steady_amplitude()
        assert got["stick_slip_events"][k] == r.result.n_events
    assert len(set(got["steady_payload_acceleration_m_s2"])) == 3
    # the isolate command's CSV, for the first row: its steady peak to the CSV's digits
    out = tmp_path / "iso.csv"
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "isolate", "--frequency",
                        repr(float(v["frequency"][0])), "--friction", repr(float(v["friction"][0])),
                        "--controller", "inertance", "--duration", "4", "--output", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    ts = pd.read_csv(out)
    m = ts["time_s"] >= ts["time_s"].iloc[-1] - 2.0 / v["frequency"][0] - 1e-12
    assert np.isclose(np.abs(ts["payload_acceleration_m_s2"][m]).max(),
                      got["steady_payload_acceleration_m_s2"][0], rtol=1e-8)

    for comp in ("none", "dissipative"):
        sp = SweepSpec(system="track", ranges={"target_inertance": "1000:5000"},
                       fixed={"compensator": comp}, samples=2, duration=3.0)
        got = run_chunk(sp, 0, 2)
        b = samples(sp)["target_inertance"]
        for k in range(2):
            r = run_track(TrackSetup(target=Target(float(b[k])), sai=SAIModel(
                friction=50.0, mr_force=0.0, screw_stiffness=PROTOTYPE.screw_stiffness,
                screw_damping=PROTOTYPE.screw_damping), compensator=False if comp == "none"
                else comp), duration=3.0)
            last = r.summary().iloc[-1]
            assert got["fitted_inertance_kg"][k] == last["fitted_inertance_kg"]
            assert got["compensator_absorbed_J"][k] == last["compensator_absorbed_J"]


def test_structure_rows_under_records_are_the_structure_command(tmp_path):
    """Records of different lengths and formats (two columns in g, a PEER .AT2): every
    sample once under each, each row the `inerter structure --record FILE` JSON."""
    from inerter.structures import el_centro

    ec = el_centro(0.2)
    g = 9.80665
    short = tmp_path / "short.csv"
    np.savetxt(short, np.column_stack([ec.time[:900], ec.acceleration[:900] / g]),
               delimiter=",", header="time_s,acceleration_g", comments="")
    at2 = tmp_path / "long.AT2"
    acc = ec.acceleration[:1500] / g
    at2.write_text("PEER\nsynthetic\nACCELERATION IN G\n"
                   f"NPTS= {acc.size}, DT= {ec.time[1] - ec.time[0]:.6f} SEC\n"
                   + "\n".join(f"{a:.8e}" for a in acc) + "\n")
    sp = SweepSpec(system="structure", fixed={"storeys": 3, "units": "g"},
                   ranges={"bound": "1e4:3e4"}, samples=2, records=(str(short), str(at2)))
    df = run_sweep(sp, tmp_path / "rec.csv")
    assert list(df["record"]) == ["short.csv", "long.AT2"] * 2
    assert (df["status"] == 0).all()
    for i in (1, 2):
        row = df.iloc[i]
        out = tmp_path / f"s{i}.json"
        rec = short if row["record"] == "short.csv" else at2
        p = subprocess.run([sys.executable, "-m", "inerter.cli", "structure", "--storeys", "3",
                            "--bound", repr(float(row["bound_N"])), "--record", str(rec),
                            "--units", "g", "--output", str(out)],
                           capture_output=True, text=True, timeout=600)
        assert p.returncode == 0, p.stderr
        ctl = json.loads(out.read_text())["controlled"]
        for key in ("peak_drift_m", "rms_floor_acceleration_m_s2"):
            for k in range(3):
                assert row[f"{key}_{k + 1}"] == ctl[key][k], (i, key, k)
    with pytest.raises(InerterValueError, match="nope.csv: no such ground-motion file"):
        SweepSpec(system="structure", records=(str(tmp_path / "nope.csv"),))
    with pytest.raises(InerterValueError, match="not both"):
        SweepSpec(system="structure", records=(str(short),), seeds="1:2")
    with pytest.raises(InerterValueError, match="for --system structure"):
        SweepSpec(system="ride", records=(str(short),))
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "sweep", "--system", "structure",
                        "--records", str(tmp_path / "*.none"), "--output",
                        str(tmp_path / "x.csv")], capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and "matches no file" in p.stderr, p.stderr
