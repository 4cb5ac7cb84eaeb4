"""Sweeps: reproducibility, resume after interruption, Dask, and bad specifications."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from inerter import InerterValueError
from inerter.sweep import SweepSpec, load_config, run_chunk, run_sweep, samples


def spec(**kw):
    base = dict(ranges={"amplitude": "0.01:0.03", "frequency": "0.5:2", "mr_force": "0:3000"},
                samples=12, duration=2.0, seed=3, chunk_size=5)
    base.update(kw)
    return SweepSpec(**base)


@pytest.mark.parametrize("design", ["random", "lhs", "sobol", "grid"])
def test_designs_are_reproducible_and_inside_the_ranges(design):
    a, b = samples(spec(design=design)), samples(spec(design=design))
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
    assert a["amplitude"].min() >= 0.01 and a["amplitude"].max() <= 0.03


def test_sweep_results_match_single_runs(tmp_path):
    from inerter import RigSetup, SAIModel, run_rig

    df = run_sweep(spec(), tmp_path / "s.csv")
    assert len(df) == 12 and (df["status"] == 0).sum() >= 10
    row = df.iloc[4]
    r = run_rig(RigSetup(amplitude=row["amplitude_m"], frequency=row["frequency_Hz"],
                         sai=SAIModel(mr_force=row["mr_force_N"])), duration=2.0)
    m = r.steady(1)
    assert abs(np.max(np.abs(r.force[m])) - row["peak_force_N"]) < 1e-6 * row["peak_force_N"]
    back = pd.read_csv(tmp_path / "s.csv")
    np.testing.assert_allclose(back["peak_force_N"], df["peak_force_N"], rtol=1e-9)
    assert not (tmp_path / "s.csv.parts").exists()


def test_interrupted_sweep_resumes_without_loss_or_duplication(tmp_path):
    full = run_sweep(spec(), tmp_path / "full.csv")
    out = tmp_path / "part.csv"
    parts = tmp_path / "part.csv.parts"
    # simulate a kill after the first chunk: run it, save it as run_sweep would
    calls = []

    def stop_after_one(done, total):
        calls.append(done)
        if done == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(spec(), out, progress=stop_after_one)
    assert parts.exists() and len(list(parts.glob("chunk_*.npz"))) == 1
    resumed = run_sweep(spec(), out)
    pd.testing.assert_frame_equal(full, resumed)
    with pytest.raises(InerterValueError, match="different sweep"):
        parts.mkdir()
        (parts / "spec.json").write_text('{"fingerprint": "x"}')
        run_sweep(spec(), out)


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       host="127.0.0.1", dashboard_address=None)
    try:
        local = run_sweep(spec(), tmp_path / "a.csv")
        remote = run_sweep(spec(), tmp_path / "b.csv", scheduler=cluster.scheduler_address)
        pd.testing.assert_frame_equal(local, remote)
    finally:
        cluster.close()


@pytest.mark.parametrize("ranges,kw,match", [
    ({"amplitude": "0.03:0.01"}, {}, "empty range"),
    ({"speed": "1"}, {}, "unknown sweep parameter"),
    ({"amplitude": "0.02"}, {"samples": 0}, "samples"),
    ({"amplitude": "abc"}, {}, "LO:HI"),
    ({"amplitude": "0.02"}, {"design": "magic"}, "design"),
])
def test_bad_specifications(ranges, kw, match):
    with pytest.raises(InerterValueError, match=match):
        SweepSpec(ranges=ranges, **kw)


def test_toml_config_is_strict(tmp_path):
    good = tmp_path / "s.toml"
    good.write_text('[sweep]\namplitude = "0.01:0.03"\nsamples = 4\nduration = 2.0\n')
    assert load_config(good)["samples"] == 4
    bad = tmp_path / "b.toml"
    bad.write_text('[sweep]\namplitude = "0.01:0.03"\nsamplez = 4\n')
    with pytest.raises(InerterValueError, match="samplez"):
        load_config(bad)


def test_sweep_cli(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text('[sweep]\namplitude = "0.01:0.03"\nmr_force = "0:2000"\nsamples = 6\n'
                   'duration = 2.0\nseed = 1\n')
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "sweep", "--config", str(cfg),
                        "--output", str(tmp_path / "s.nc")], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "s.nc")
    assert ds["peak_force_N"].attrs["units"] == "N"
    assert "amplitude_m" in ds.coords
    ds.close()
    for args, needle in ((["--amplitude", "0.03:0.01"], "empty range"),
                         (["--amplitude", "0.02", "--samples", "0"], "samples"),
                         (["--amplitude", "0.02", "--samples", "2", "--duration", "1",
                           "--scheduler", "tcp://127.0.0.1:9"], "scheduler")):
        p = subprocess.run([sys.executable, "-m", "inerter.cli", "sweep", *args, "--output",
                            str(tmp_path / "x.csv")], capture_output=True, text=True, timeout=600)
        assert p.returncode == 2 and needle in p.stderr, p.stderr
        assert len(p.stderr.strip().splitlines()) == 1
