"""The command line: contracts (flags, CSV columns), one-line errors with exit 2."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

ENV = dict(os.environ)


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "inerter.cli", *args], capture_output=True,
                          text=True, cwd=cwd, env=ENV, timeout=600)


def test_rig_writes_the_promised_columns(tmp_path):
    out = tmp_path / "rig.csv"
    png = tmp_path / "rig.png"
    p = run("rig", "--amplitude", "0.02", "--frequency", "1.0", "--mr-force", "1000",
            "--friction", "310", "--inertance", "600", "--screw-stiffness", "5.5e6",
            "--screw-damping", "7000", "--model", "nonlinear", "--duration", "2",
            "--output", str(out), "--plot", str(png))
    assert p.returncode == 0, p.stderr
    assert "wrote" in p.stdout
    df = pd.read_csv(out)
    for col in ("time_s", "x1_m", "x1_velocity_m_s", "force_N", "mr_force_N", "mode"):
        assert col in df.columns
    assert len(df) == 2001
    np.testing.assert_allclose(np.diff(df["time_s"]), 1e-3, atol=1e-9)
    assert set(df["mode"].unique()) <= {-1, 0, 1}
    assert png.stat().st_size > 10_000


def test_rig_ideal_with_current_and_dt_out(tmp_path):
    out = tmp_path / "r.csv"
    p = run("rig", "--current", "0.5", "--model", "ideal", "--duration", "1", "--dt-out", "0.002",
            "--output", str(out))
    assert p.returncode == 0, p.stderr
    df = pd.read_csv(out)
    assert len(df) == 501
    # 0.5 A: field force ~2.37 kN plus friction: |F| exceeds 2.6 kN somewhere
    assert df["force_N"].abs().max() > 2600


def test_design_prints_the_summary():
    p = run("design")
    assert p.returncode == 0
    assert "600.00 kg" in p.stdout and "Assumptions" in p.stdout


@pytest.mark.parametrize(
    "args,needle",
    [
        (["rig", "--amplitude", "-0.02", "--output", "x.csv"], "--amplitude"),
        (["rig", "--frequency", "0", "--output", "x.csv"], "--frequency"),
        (["rig", "--frequency", "nan", "--output", "x.csv"], "--frequency"),
        (["rig", "--current", "0.5", "--mr-force", "100", "--output", "x.csv"], "--current"),
        (["rig", "--current", "3", "--output", "x.csv"], "current"),
        (["rig", "--model", "quantum", "--output", "x.csv"], "--model"),
        (["rig", "--amplitude", "abc", "--output", "x.csv"], "--amplitude"),
        (["rig"], "--output"),
        (["rig", "--output", "x.csv", "--bogus", "1"], "--bogus"),
        (["nosuchcommand"], "nosuchcommand"),
    ],
)
def test_bad_input_is_one_line_exit_2(tmp_path, args, needle):
    p = run(*args, cwd=tmp_path)
    assert p.returncode == 2, (p.stdout, p.stderr)
    err = p.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert "Traceback" not in err
    assert needle in err
    assert err.startswith("inerter: error:")


def test_failed_run_leaves_existing_output_untouched(tmp_path):
    out = tmp_path / "keep.csv"
    out.write_text("precious\n")
    p = run("rig", "--amplitude", "-1", "--output", str(out))
    assert p.returncode == 2
    assert out.read_text() == "precious\n"
    assert list(tmp_path.iterdir()) == [out]  # no temporary files left behind


def test_output_that_is_a_folder_is_an_error(tmp_path):
    p = run("rig", "--duration", "0.1", "--output", str(tmp_path))
    assert p.returncode == 2
    assert str(tmp_path) in p.stderr


def test_python_api_errors_name_the_argument():
    from inerter import InerterValueError, RigSetup, SAIModel, Sine

    with pytest.raises(InerterValueError, match="`amplitude` must be positive, got -0.02"):
        Sine(amplitude=-0.02, frequency=1.0)
    with pytest.raises(InerterValueError, match="`friction`"):
        SAIModel(friction=-3.0)
    with pytest.raises(InerterValueError, match="`frequency`"):
        RigSetup(frequency=0.0)


def test_start_up_imports_no_heavy_scipy_parts():
    """``import inerter`` (and so every CLI command's start) loads scipy's integrate,
    signal, interpolate and optimize packages only where they are used: together they
    were 0.8 s of each start, a third of a 10^4-run sweep's whole process."""
    code = ("import sys, inerter, inerter.cli; "
            "print([m for m in ('scipy.integrate', 'scipy.signal', 'scipy.interpolate', "
            "'scipy.optimize') if m in sys.modules])")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "[]"


def test_a_command_that_draws_nothing_does_not_import_matplotlib_and_one_that_draws_uses_agg(
        tmp_path):
    """The console script names the Agg backend instead of importing matplotlib to set it
    (0.14 s of every command's start): ``inerter design`` never imports it, and a plot is
    drawn off screen even where the user's MPLBACKEND names a GUI toolkit."""
    code = ("import atexit, sys; from inerter.cli import main; "
            "atexit.register(lambda: print('MPL', 'matplotlib' in sys.modules, "
            "sys.modules['matplotlib'].get_backend() if 'matplotlib' in sys.modules else '')); "
            "sys.argv = ['inerter'] + sys.argv[1:]; main()")
    env = dict(ENV, MPLBACKEND="tkagg")
    p = subprocess.run([sys.executable, "-c", code, "design"], capture_output=True, text=True,
                       env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1] == "MPL False"
    png = tmp_path / "rig.png"
    p = subprocess.run([sys.executable, "-c", code, "rig", "--duration", "1", "--output",
                        str(tmp_path / "rig.csv"), "--plot",
                        str(png)], capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip().splitlines()[-1].lower() == "mpl true agg"
    assert png.stat().st_size > 10_000


def test_random_design_does_not_import_scipy_stats():
    """The default design needs numpy only; ``scipy.stats`` (for the Latin hypercube and
    Sobol designs) took 1.5 s to import, paid by every sweep and by every Dask worker."""
    code = ("import sys; from inerter.sweep import SweepSpec, samples; "
            "s = samples(SweepSpec(ranges={'frequency': '0.5:2'}, samples=10)); "
            "a = 'scipy.stats' in sys.modules; "
            "samples(SweepSpec(ranges={'frequency': '0.5:2'}, samples=10, design='lhs')); "
            "print(a, 'scipy.stats' in sys.modules)")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["False", "True"]


def _invoke(*args):
    """The CLI in process (click's runner): exit code and output."""
    from click.testing import CliRunner

    from inerter.cli import cli

    res = CliRunner().invoke(cli, list(args), catch_exceptions=False)
    return res.exit_code, res.output


def test_renamed_options_keep_their_old_names(tmp_path):
    """One name per quantity, the other spelling kept as an alias: the same files."""
    pairs = [
        (["road", "--class", "B", "--dt", "0.002"], ["road", "--road-class", "B", "--dt-out", "0.002"]),
        (["ride", "--road-class", "D"], ["ride", "--class", "D"]),
        (["structure", "--friction", "15000"], ["structure", "--bound", "15000"]),
    ]
    common = {"road": ["--duration", "2"], "ride": ["--duration", "3"],
              "structure": ["--duration", "2", "--storeys", "2"]}
    for a, b in pairs:
        outs = []
        for k, args in enumerate((a, b)):
            out = tmp_path / f"{args[0]}{k}.{'csv' if args[0] == 'road' else 'json'}"
            code, text = _invoke(*args, *common[args[0]], "--output", str(out))
            assert code == 0, text
            outs.append(out.read_text())
        assert outs[0] == outs[1], a


def test_cli_defaults_are_the_apis():
    """The CLI's defaults come from the dataclasses, not second copies."""
    from inerter.ride import QuarterCar, run_ride  # noqa: F401
    from inerter.structures import ShearFrame
    from inerter.systems import IsolatorSetup, RigSetup, TrackSetup

    def shown(command, option):
        code, text = _invoke(command, "--help")
        line = " ".join(text.split())
        i = line.index(option)
        j = line.index("[default: ", i)
        return line[j + 10: line.index("]", j)]

    iso, track, frame = IsolatorSetup(), TrackSetup(), ShearFrame()
    assert float(shown("isolate", "--mass")) == iso.mass
    assert float(shown("isolate", "--friction")) == iso.sai.friction
    assert float(shown("track", "--friction")) == track.sai.friction
    assert float(shown("track", "--sample-rate")) == 1.0 / track.sample_period
    assert float(shown("rig", "--amplitude")) == RigSetup().amplitude
    assert float(shown("structure", "--bound")) == frame.sai.friction
    assert float(shown("structure", "--tid-stiffness")) == frame.tid[1]


def test_a_cold_cache_is_announced_for_the_kernels_the_command_needs(tmp_path):
    """On a terminal, a command whose kernels are not compiled says so before it starts
    (a ride needs the exact kernel, which runs the laws too, a ride sweep the batch
    driver); here the command then stops at a bad road class, compiling nothing."""
    import os
    import pty

    from inerter.cli import _kernels_of

    assert _kernels_of("ride", {}) == ("exact",)
    assert _kernels_of("sweep", {"system_": "ride"}) == ("exact-batch",)
    assert _kernels_of("sweep", {}) == ("lanes",)
    assert _kernels_of("identify", {"model": "eq7"}) == ("exact",)  # (it runs the rig)
    assert _kernels_of("identify", {"model": "bingham,spencer"}) == ("models",)
    assert _kernels_of("predict", {}) == ("models",)
    master, slave = pty.openpty()
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty"), HOME=str(tmp_path))
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "ride", "--road-class", "Z",
                        "--duration", "3", "--output", str(tmp_path / "r.json")],
                       stdout=slave, stderr=slave, env=env, timeout=600)
    os.close(slave)
    text = b""
    while True:
        try:
            chunk = os.read(master, 4096)
        except OSError:
            break
        if not chunk:
            break
        text += chunk
    os.close(master)
    text = text.decode(errors="replace")
    assert p.returncode == 2
    assert "compiling the simulation engine once" in text and "road" in text.lower(), text
