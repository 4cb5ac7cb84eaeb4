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
    n = 8 if design == "grid" else 12  # (a grid over three ranges: 2^3 points)
    a, b = samples(spec(design=design, samples=n)), samples(spec(design=design, samples=n))
    for k in a:
        np.testing.assert_array_equal(a[k], b[k])
        assert a[k].size == n
    assert a["amplitude"].min() >= 0.01 and a["amplitude"].max() <= 0.03


def _fine_reference(amplitude, frequency, mr_force, duration, dt=1e-5):
    """Last-cycle measures from a single run sampled 100x finer (trapezoid rule)."""
    from inerter import RigSetup, SAIModel, run_rig

    r = run_rig(RigSetup(amplitude=amplitude, frequency=frequency,
                         sai=SAIModel(mr_force=mr_force)), duration=duration, dt=dt,
                method="exact")
    t = r.time
    m = t >= t[-1] - 1.0 / frequency - 1e-12
    F, a, tt = r.force[m], r.acceleration[m], t[m]
    e = r.result.energy
    diss = e["damping_J"] + e["friction_J"]
    i = np.flatnonzero(m)
    return dict(peak_force_N=np.abs(F).max(),
                rms_force_N=np.sqrt(np.trapezoid(F * F, tt) / (tt[-1] - tt[0])),
                dissipated_energy_J=diss[i[-1]] - diss[i[0]],
                equivalent_inertance_kg=np.trapezoid(F * a, tt) / np.trapezoid(a * a, tt))


def test_sweep_results_match_single_runs(tmp_path):
    df = run_sweep(spec(), tmp_path / "s.csv")
    assert len(df) == 12 and (df["status"] == 0).all()
    for k in (0, 4, 9):
        row = df.iloc[k]
        ref = _fine_reference(row["amplitude_m"], row["frequency_Hz"], row["mr_force_N"], 2.0)
        # the window starts between samples of the fine run: O(dt) in the integrals
        for key, tol in (("peak_force_N", 1e-6), ("rms_force_N", 2e-4),
                         ("dissipated_energy_J", 2e-4), ("equivalent_inertance_kg", 2e-4)):
            assert row[key] == pytest.approx(ref[key], rel=tol, abs=1e-6), (k, key)
    back = pd.read_csv(tmp_path / "s.csv")
    np.testing.assert_allclose(back["peak_force_N"], df["peak_force_N"], rtol=1e-9)
    assert not (tmp_path / "s.csv.parts").exists()


def test_packed_sweep_equals_one_network_per_sample():
    """The packed path (sampled values written into one network, F_MR from the coil
    current) gives bitwise what one network per sample gives."""
    from inerter import RigSetup, SAIModel
    from inerter.engine.core import steady_cycle
    from inerter.systems import rig_network

    sp = spec(ranges={"frequency": "0.5:2", "current": "0:1"}, samples=6)
    packed = run_chunk(sp, 0, 6)
    vals = samples(sp)
    nets = [rig_network(RigSetup(frequency=f, sai=SAIModel.from_device(current=c)))
            for f, c in zip(vals["frequency"], vals["current"])]
    per_net = steady_cycle(nets, duration=sp.duration, window=1 / vals["frequency"],
                           reference="x1")
    for k in packed:
        np.testing.assert_array_equal(per_net[k], packed[k])
    assert (packed["status"] == 0).all()


def test_structural_sweep_equals_one_network_per_sample():
    """Inertance and screw stiffness swept: written into the packed arrays, bitwise the
    networks built per sample."""
    from inerter import RigSetup, SAIModel
    from inerter.engine.core import steady_cycle
    from inerter.systems import rig_network

    sp = spec(ranges={"frequency": "0.5:2", "mr_force": "0:2000", "inertance": "300:900",
                      "screw_stiffness": "2e6:9e6"}, samples=5)
    packed = run_chunk(sp, 0, 5)
    v = samples(sp)
    nets = [rig_network(RigSetup(frequency=v["frequency"][k], sai=SAIModel(
        mr_force=v["mr_force"][k], inertance=v["inertance"][k],
        screw_stiffness=v["screw_stiffness"][k]))) for k in range(5)]
    per_net = steady_cycle(nets, duration=sp.duration, window=1 / v["frequency"],
                           reference="x1")
    for k in packed:
        np.testing.assert_array_equal(per_net[k], packed[k])
    assert (packed["status"] == 0).all()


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
def test_dask_local_cluster_gives_the_same_results(tmp_path, dask_scheduler):
    local = run_sweep(spec(), tmp_path / "a.csv")
    remote = run_sweep(spec(), tmp_path / "b.csv", scheduler=dask_scheduler)
    pd.testing.assert_frame_equal(local, remote)


@pytest.mark.parametrize("ranges,kw,match", [
    ({"amplitude": "0.03:0.01"}, {}, "empty range"),
    ({"speed": "1"}, {}, "unknown sweep parameter"),
    ({"amplitude": "0.02"}, {"samples": 0}, "samples"),
    ({"amplitude": "abc"}, {}, "LO:HI"),
    ({"amplitude": "0.02"}, {"design": "magic"}, "design"),
    ({"inertance": "0:800"}, {}, "inertance.*> 0"),
    ({"amplitude": "0.01:0.03", "frequency": "0.5:2"}, {"samples": 10, "design": "grid"},
     "10 is not a full grid over 2 ranges.*9 or 16"),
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
