"""Reliability (issue 18).  Files are sacred: no output replaces an input or another output, a command that fails
late leaves every old file as it was, a killed command leaves no temporary behind, and
outputs get the umask's permissions (issue 18, part 1)."""
from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import textwrap
import time

import pytest

from inerter._errors import InerterValueError
from inerter.io import check_paths, output_transaction, write_text


def run_cli(*args, cwd=None, **kw):
    return subprocess.run([sys.executable, "-m", "inerter.cli", *args], capture_output=True,
                          text=True, timeout=600, cwd=cwd, **kw)


def _errors(stderr):
    """stderr without the one-time note of a first run's compilation."""
    return [ln for ln in stderr.strip().splitlines() if not ln.startswith("inerter: compiling")]


def _refused(p, needle):
    assert p.returncode == 2, (p.stdout, p.stderr)
    lines = _errors(p.stderr)
    assert len(lines) == 1 and lines[0].startswith("inerter: error:"), p.stderr
    assert needle in lines[0] and "Traceback" not in p.stderr


def _hidden(folder):
    return [f for f in os.listdir(folder) if f.startswith(".")]


def test_an_output_never_replaces_an_input(tmp_path):
    rec = tmp_path / "rec.csv"
    rec.write_text("time_s,x\n0,1\n")
    link = tmp_path / "link.csv"
    link.symlink_to(rec)
    before = rec.read_text()
    for args in (["comfort", str(rec), "--column", "x", "--output", str(rec)],
                 ["comfort", str(link), "--column", "x", "--output", str(rec)],  # (a link)
                 ["identify", str(rec), "--output", str(tmp_path / "f.json"), "--report",
                  str(link)],
                 ["predict", str(tmp_path / "f.json"), str(rec), "--output", str(rec)],
                 ["rig", "--params", str(rec), "--output", str(rec)]):
        _refused(run_cli(*args), "an output never replaces an input")
    assert rec.read_text() == before


@pytest.mark.parametrize("args", [
    ["rig", "--output", "a.csv", "--plot", "a.csv"],
    ["track", "--output", "t.csv", "--summary", "t.csv"],
    ["identify", "r.csv", "--output", "f.json", "--report", "f.json"],
    ["ride", "--output", "r.json", "--timeseries", "./r.json"],
])
def test_two_outputs_of_one_command_are_refused(tmp_path, args):
    (tmp_path / "r.csv").write_text("time_s,x1_m,force_N\n0,0,0\n")
    _refused(run_cli(*args, cwd=tmp_path), "are the same file")
    assert sorted(os.listdir(tmp_path)) == ["r.csv"]


def test_a_late_failure_leaves_every_old_file(tmp_path):
    # the plot's folder cannot be made (a file is in the way): the CSVs were written
    # first, and must not be renamed into place
    (tmp_path / "t.csv").write_text("old track\n")
    (tmp_path / "s.csv").write_text("old summary\n")
    (tmp_path / "sub").write_text("a file, not a folder\n")
    p = run_cli("track", "--duration", "2", "--output", "t.csv", "--summary", "s.csv",
                "--plot", "sub/p.png", cwd=tmp_path)
    _refused(p, "sub")
    assert (tmp_path / "t.csv").read_text() == "old track\n"
    assert (tmp_path / "s.csv").read_text() == "old summary\n"
    assert _hidden(tmp_path) == []
    # an unknown image format is refused before anything runs
    p = run_cli("rig", "--duration", "1", "--output", "t.csv", "--plot", "p.xyz", cwd=tmp_path)
    _refused(p, "--plot p.xyz: unknown image format 'xyz'")
    assert (tmp_path / "t.csv").read_text() == "old track\n"


def test_the_transaction_renames_only_when_everything_succeeded(tmp_path):
    a, b = tmp_path / "a.txt", tmp_path / "b.txt"
    a.write_text("A")
    b.write_text("B")
    with pytest.raises(RuntimeError):
        with output_transaction():
            write_text("new A", a)
            assert a.read_text() == "A"  # (not yet: the rename waits)
            write_text("new B", b)
            raise RuntimeError("late failure")
    assert (a.read_text(), b.read_text()) == ("A", "B") and _hidden(tmp_path) == []
    with output_transaction():
        write_text("new A", a)
        write_text("new B", b)
    assert (a.read_text(), b.read_text()) == ("new A", "new B")


def test_check_paths_refuses_folders_and_bad_figures(tmp_path):
    (tmp_path / "d").mkdir()
    with pytest.raises(InerterValueError, match="is a folder, not a file"):
        check_paths({"--output": tmp_path / "d"})
    (tmp_path / "f").write_text("x")
    with pytest.raises(InerterValueError, match="is a file, not a folder"):
        check_paths({"--output": tmp_path / "f"}, folders=("--output",))
    check_paths({"--output": tmp_path / "d"}, folders=("--output",))
    with pytest.raises(InerterValueError, match="unknown image format"):
        check_paths({"--plot": tmp_path / "p.docx"}, figures=("--plot",))
    check_paths({"--output": "-", "--plot": "-"})  # (stdout is exempt)


def test_a_folder_as_output_is_refused(tmp_path):
    (tmp_path / "out.csv").mkdir()
    p = run_cli("road", "--duration", "1", "--output", "out.csv", cwd=tmp_path)
    assert p.returncode == 2 and "out.csv" in p.stderr and "Traceback" not in p.stderr


def test_stdout_and_devices_are_written_to_not_replaced(tmp_path):
    p = run_cli("road", "--duration", "1", "--output", "-", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("time_s,road_m,distance_m\n")  # the status line is on stderr
    assert "wrote -" in p.stderr
    p = run_cli("road", "--duration", "1", "--output", os.devnull, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert os.listdir(tmp_path) == []


def test_outputs_get_the_umask_permissions(tmp_path):
    code = textwrap.dedent(f"""
        import os, sys
        os.umask(0o022)
        from inerter.cli import main
        sys.argv = ["inerter", "road", "--duration", "1", "--output", {str(tmp_path / 'r.csv')!r}]
        main()
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert stat.S_IMODE(os.stat(tmp_path / "r.csv").st_mode) == 0o644


def test_sigterm_removes_the_temporaries(tmp_path):
    target = tmp_path / "x.csv"
    target.write_text("old\n")
    code = textwrap.dedent(f"""
        import time
        from inerter.io import output_transaction, write_text
        with output_transaction():
            write_text("new", {str(target)!r})
            print("written", flush=True)
            time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "written"
    assert len(_hidden(tmp_path)) == 1  # the finished temporary, waiting for its rename
    proc.send_signal(signal.SIGTERM)
    rc = proc.wait(timeout=60)
    assert rc == 128 + signal.SIGTERM
    assert target.read_text() == "old\n" and _hidden(tmp_path) == []


def test_a_sweep_that_cannot_start_leaves_no_parts(tmp_path):
    start = time.perf_counter()
    p = run_cli("sweep", "--amplitude", "0.01:0.03", "--samples", "4", "--duration", "1",
                "--output", "s.csv", "--scheduler", "tcp://127.0.0.1:9", cwd=tmp_path)
    _refused(p, "cannot reach the Dask scheduler")
    assert os.listdir(tmp_path) == [] and time.perf_counter() - start < 120
    p = run_cli("sweep", "--amplitude", "0.01:0.03", "--samples", "4", "--duration", "1",
                "--output", "s.csv", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert os.listdir(tmp_path) == ["s.csv"]


# --- impossible work is refused up front; implausible input is an error ------------------
@pytest.mark.parametrize("args,needle", [
    (["rig", "--dt-out", "1e-9", "--output", "r.csv"], "of memory, more than"),
    (["structure", "--duration", "1e5", "--output", "f.json"], "of memory, more than"),
    (["road", "--duration", "1e7", "--output", "r.csv"], "of memory, more than"),
    (["sweep", "--amplitude", "0.01:0.03", "--samples", "1000000000", "--output", "s.csv"],
     "a sweep of 1000000000"),
    (["isolate", "--frequency", "1e6", "--output", "i.csv"], "Nyquist rate 500 Hz"),
    (["rig", "--frequency", "1e300", "--output", "r.csv"], "far outside any physical range"),
    (["ride", "--speed", "1e6", "--output", "r.json"], "Nyquist rate"),
    (["ride", "--duration", "1", "--output", "r.json"], "transient"),
    (["isolate", "--device", "none", "--friction", "310", "--output", "i.csv"],
     "--friction has no effect with --device none"),
    (["ride", "--controller", "none", "--current-drive", "--output", "r.json"],
     "--current-drive has no effect"),
    (["transmissibility", "--stepped-points", "3", "--output", "t.csv"],
     "--stepped-points has no effect without --stepped-sine"),
    (["rig", "--model", "ideal", "--screw-stiffness", "1e6", "--output", "r.csv"],
     "--screw-stiffness has no effect"),
])
def test_impossible_or_meaningless_work_is_refused_before_it_starts(tmp_path, args, needle):
    start = time.perf_counter()
    p = run_cli(*args, cwd=tmp_path, env={**os.environ, "INERTER_MEMORY_LIMIT_GB": "4"})
    _refused(p, needle)
    assert os.listdir(tmp_path) == [] and time.perf_counter() - start < 120


def test_the_memory_limit_names_the_estimate(monkeypatch):
    from inerter._limits import check_memory, memory_limit

    monkeypatch.setenv("INERTER_MEMORY_LIMIT_GB", "0.5")
    assert memory_limit() == 1 << 29
    check_memory(1 << 28, "x", "y")
    with pytest.raises(InerterValueError, match=r"about 1.0 GiB of memory, more than the 512 "
                                                r"MiB allowed here .*: go coarser"):
        check_memory(1 << 30, "this", "go coarser")
    monkeypatch.setenv("INERTER_MEMORY_LIMIT_GB", "lots")
    with pytest.raises(InerterValueError, match="INERTER_MEMORY_LIMIT_GB"):
        memory_limit()


def test_many_linear_frequencies_are_computed_at_once(tmp_path):
    """10^6 points of the linear transmissibility (stacked solves) in bounded time, the
    same as point by point."""
    import numpy as np

    from inerter.analysis import frequency_response
    from inerter.systems import IsolatorSetup, isolator_network

    net = isolator_network(IsolatorSetup(device="none"))
    f = np.geomspace(0.1, 100.0, 1_000_000)
    start = time.perf_counter()
    H = frequency_response(net, f, output="payload")
    assert time.perf_counter() - start < 60
    w = 2 * np.pi * f[::9999]
    k, c, m = 22000.0, 1500.0, 557.0
    exact = (k + 1j * w * c) / (k + 1j * w * c - m * w**2)
    np.testing.assert_allclose(H[::9999], exact, rtol=1e-12)


def test_json_never_carries_nan():
    from inerter.comfort import comfort_measures
    from inerter.io import dumps_json

    m = comfort_measures([0.0] * 4000, 1e-3)
    assert m["crest_factor"] is None and "weighted RMS is 0" in m["crest_factor_note"]
    assert '"crest_factor": null' in dumps_json(m)
    with pytest.raises(InerterValueError, match=r"metrics: a\.b\[1\] is nan, not a finite"):
        dumps_json({"a": {"b": [1.0, float("nan")]}}, "metrics")


# --- data sanity -------------------------------------------------------------------------
def test_comfort_refuses_records_too_short_or_too_coarse(tmp_path):
    import numpy as np
    import pandas as pd

    t = np.arange(16) * 1e-3
    pd.DataFrame({"time_s": t, "a": np.sin(t)}).to_csv(tmp_path / "short.csv", index=False)
    _refused(run_cli("comfort", str(tmp_path / "short.csv"), "--column", "a"),
             "a comfort figure needs at least 5 s")
    t = np.arange(20000) * 1.0  # milliseconds written as seconds
    pd.DataFrame({"time_s": t, "a": np.sin(t)}).to_csv(tmp_path / "ms.csv", index=False)
    _refused(run_cli("comfort", str(tmp_path / "ms.csv"), "--column", "a"),
             "is the time in milliseconds?")


def _eq7_record(tmp_path, scale=1.0, noise=0.0, name="rec_0.5A.csv"):
    import numpy as np

    from inerter.identify import synthesize_record
    from inerter.io import write_record
    from inerter.systems import SAIModel

    rec = synthesize_record(SAIModel(mr_force=1500.0), amplitude=0.02, frequency=1.0,
                            current=0.5, noise=noise)
    rec.force[:] = rec.force * scale
    if scale == 0.0:
        rec.force[:] = np.random.default_rng(0).normal(0.0, 100.0, rec.force.size)
    path = tmp_path / name
    write_record(rec, path)
    return path


def test_identify_refuses_a_fit_that_explains_nothing(tmp_path):
    import numpy as np
    import pandas as pd

    good = _eq7_record(tmp_path)
    p = run_cli("identify", str(good), "--friction", "310", "--output", str(tmp_path / "f.json"))
    assert p.returncode == 0, p.stderr
    noise = _eq7_record(tmp_path, scale=0.0, name="noise_0.5A.csv")  # force is pure noise
    _refused(run_cli("identify", str(noise), "--friction", "310", "--output",
                     str(tmp_path / "g.json")), "no fit reported")
    assert not (tmp_path / "g.json").exists()
    df = pd.read_csv(good)
    df["force_N"] = 5.0
    df.to_csv(tmp_path / "flat_0.5A.csv", index=False)
    _refused(run_cli("identify", str(tmp_path / "flat_0.5A.csv"), "--output",
                     str(tmp_path / "h.json")), "force_N is constant")
    assert np.isfinite(df["time_s"]).all()


def test_a_duration_that_is_not_whole_steps_runs_to_it(tmp_path):
    import numpy as np

    from inerter.systems import RigSetup, run_rig

    d = 3 / 0.7
    r = run_rig(RigSetup(frequency=0.7), duration=d)
    assert r.time[-1] == pytest.approx(d, abs=1e-12)
    assert np.allclose(np.diff(r.time), d / (r.time.size - 1))
    assert r.time.size - 1 == int(np.ceil(d / 1e-3))
    p = run_cli("rig", "--frequency", "0.7", "--duration", repr(d), "--output", "r.csv",
                cwd=tmp_path)
    assert p.returncode == 0, p.stderr


def test_sigterm_stops_a_long_computation_at_once(tmp_path):
    """Before any temporary exists a kill is a kill (a handler could not run inside a
    compiled kernel): a long run stops within a second, writing nothing."""
    proc = subprocess.Popen([sys.executable, "-m", "inerter.cli", "rig", "--duration", "20000",
                             "--dt-out", "0.01", "--output", "r.csv"], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    time.sleep(4.0)
    assert proc.poll() is None  # (still computing)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGTERM)
    proc.wait(timeout=30)
    assert time.perf_counter() - sent < 5.0
    assert os.listdir(tmp_path) == []


def test_fit_problem_reads_the_residual_and_the_standard_errors():
    from types import SimpleNamespace

    import numpy as np

    from inerter.identify import fit_problem

    rec = SimpleNamespace(name="r.csv", force=np.sin(np.linspace(0, 20, 500)) * 1000.0)
    ok = dict(screw_stiffness_N_per_m=(5.5e6, 1e5), force_offset_N=(0.3, 0.6))

    def fit(rms=10.0, **params):
        p = {**ok, **params}
        return SimpleNamespace(rms_residual={"r.csv": rms}, fitted=tuple(p),
                               values={k: v[0] for k, v in p.items()},
                               stderr={k: v[1] for k, v in p.items()})

    assert fit_problem(fit(), [rec]) is None  # (an offset near 0 with a small error is fine)
    assert "unexplained" in fit_problem(fit(rms=600.0), [rec])
    assert "exceeds its value" in fit_problem(fit(screw_damping_Ns_per_m=(70.0, 90.0)), [rec])
    assert "ill-conditioned" in fit_problem(fit(screw_damping_Ns_per_m=(70.0, np.nan)), [rec])
    assert "offset is undetermined" in fit_problem(fit(force_offset_N=(1.0, 200.0)), [rec])
