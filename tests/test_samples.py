"""The sample data shipped with the package (issue 20, item 3): each file is what
:func:`inerter.samples.make_samples` makes from the package's models, each reads with the
reader of the command that uses it, and ``inerter samples`` copies them without ever
replacing a file of the user's."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from inerter import InerterValueError
from inerter.io import read_record
from inerter.report import DYKE_COLUMNS
from inerter.samples import SAMPLES, copy_samples, make_samples, sample_path
from inerter.structures import el_centro, read_ground_motion


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "inerter", *args], capture_output=True,
                          text=True, cwd=cwd)


def _numbers(path):
    """A sample's numbers (header and comment lines dropped; empty fields as NaN)."""
    if path.suffix == ".AT2":
        return np.array([float(v) for ln in path.read_text().splitlines()[4:] for v in ln.split()])
    return pd.read_csv(path).apply(pd.to_numeric, errors="coerce").to_numpy(float)


def test_every_shipped_sample_is_what_the_generator_makes(tmp_path):
    made = make_samples(tmp_path)
    assert sorted(p.name for p in made) == sorted(SAMPLES)
    for p in made:
        shipped, fresh = _numbers(sample_path(p.name)), _numbers(p)
        assert shipped.shape == fresh.shape, p.name
        # (the ride goes through the compiled Runge-Kutta kernel: the last printed digit
        # may differ between machines, nothing more)
        assert np.allclose(shipped, fresh, rtol=0, atol=1e-6 * np.nanmax(np.abs(fresh)),
                           equal_nan=True), p.name


def test_samples_read_with_their_commands_readers():
    recs = {n: read_record(sample_path(n)) for n in SAMPLES if n.startswith("rig_")}
    assert {r.current for r in recs.values()} == {0.0, 0.5, 1.0}
    slow = recs["rig_friction_0.1Hz_0A.csv"]
    assert slow.duration == pytest.approx(15.0, rel=0.01)  # 1.5 cycles at 0.1 Hz
    at2 = read_ground_motion(sample_path("elcentro_1940_ns.AT2"))
    ref = el_centro()
    assert at2.time.size == ref.time.size
    assert np.max(np.abs(at2.acceleration - ref.acceleration)) < 1e-6 * np.max(np.abs(ref.acceleration))
    ride = pd.read_csv(sample_path("ride.csv"))
    assert list(ride.columns)[:3] == ["time_s", "road_m", "body_acceleration_m_s2"]
    assert np.allclose(np.diff(ride.time_s), 0.002)
    mr = read_record(sample_path("mr_damper_spencer.csv"), columns=DYKE_COLUMNS)
    assert mr.voltage is not None and set(np.unique(mr.voltage)) == {0.0, 2.25}
    assert mr.duration == pytest.approx(6.0, abs=0.01)


def test_the_rig_samples_identify_to_the_prototype():
    """The shipped rig records are eq. 7 at the prototype's values: identification finds
    them within three standard errors (friction first from the slow 0 A record)."""
    from inerter import PROTOTYPE
    from inerter.identify import identify_rig

    res = identify_rig([read_record(sample_path(n)) for n in SAMPLES if n.startswith("rig_")])
    v, se = res.fit.values, res.fit.stderr
    assert res.friction_source == "record"
    assert abs(v["friction_N"] - PROTOTYPE.friction) < 3 * res.friction_stderr + 1.0
    for key, truth in (("screw_stiffness_N_per_m", PROTOTYPE.screw_stiffness),
                       ("screw_damping_Ns_per_m", PROTOTYPE.screw_damping),
                       ("mr_force_N[1.0]", PROTOTYPE.field_force(1.0))):
        assert abs(v[key] - truth) < 3 * se[key] + 2e-3 * truth, key


def test_copy_samples_never_replaces_a_file_of_the_users(tmp_path):
    paths = copy_samples(tmp_path, ["ride.csv", "rig_1Hz_1A.csv"])
    assert [p.name for p in paths] == ["ride.csv", "rig_1Hz_1A.csv"]
    assert paths[0].read_bytes() == sample_path("ride.csv").read_bytes()
    copy_samples(tmp_path, ["ride.csv"])  # the same content already there: fine
    mine = tmp_path / "rig_1Hz_1A.csv"
    mine.write_text("my own record\n")
    with pytest.raises(InerterValueError, match="rig_1Hz_1A.csv: exists and differs"):
        copy_samples(tmp_path)
    assert mine.read_text() == "my own record\n"
    assert not (tmp_path / "elcentro_1940_ns.AT2").exists()  # (nothing written: all or nothing)
    with pytest.raises(InerterValueError, match="unknown sample 'nope.csv'"):
        copy_samples(tmp_path, ["nope.csv"])


def test_the_samples_command(tmp_path):
    p = _run("samples", cwd=tmp_path)
    assert p.returncode == 0 and all(n in p.stdout for n in SAMPLES)
    p = _run("samples", "--output", "data", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert sorted(f.name for f in (tmp_path / "data").iterdir()) == sorted(SAMPLES)
    (tmp_path / "data" / "ride.csv").write_text("x\n")
    p = _run("samples", "--output", "data", cwd=tmp_path)
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "ride.csv" in p.stderr
    assert (tmp_path / "data" / "ride.csv").read_text() == "x\n"
    p = _run("samples", "nope.csv", cwd=tmp_path)
    assert p.returncode == 2 and "unknown sample 'nope.csv'" in p.stderr
    (tmp_path / "afile").write_text("")
    p = _run("samples", "--output", "afile", cwd=tmp_path)
    assert p.returncode == 2 and "afile" in p.stderr
