"""The command line under careless and hostile input (issue 18, part 7).

Hypothesis drives every command's options across their types and extremes (NaN, ±inf,
0, negative, 1e300, huge counts, text) and feeds malformed files to the commands that
read them.  Each case must end, within a bounded time, in success with finite numbers in
what it wrote, or in exactly one ``inerter: error:`` line with exit status 2: no
traceback, no hang, and no pre-existing file changed when it failed.

The commands run in process (click's runner), under a small memory allowance
(``INERTER_MEMORY_LIMIT_GB``), so that work too big is refused at once rather than
run.  ``INERTER_FUZZ_EXAMPLES`` sets the examples per command (CI: 20, deterministic;
a developer's deeper run: e.g. 500).
"""
from __future__ import annotations

import json
import math
import os
import tempfile
import time
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from inerter.cli import cli

EXAMPLES = int(os.environ.get("INERTER_FUZZ_EXAMPLES", "20"))
SECONDS = 300.0  # the most one case may take (a first call may compile a kernel)

FUZZ = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                suppress_health_check=list(HealthCheck), print_blob=True)

EXTREMES = ["nan", "inf", "-inf", "0", "-0", "-1", "1e300", "-1e300", "1e-300", "1e9",
            "2.5e7", "abc", "", "1,2", "0x10", "1e", " 3 "]
NUMBER = st.one_of(st.sampled_from(EXTREMES),
                   st.floats(allow_nan=True, allow_infinity=True, width=64).map(repr),
                   st.integers(-10**15, 10**15).map(str))

#: command -> (options that take a number, the arguments a sane call needs)
COMMANDS = {
    "rig": (["--amplitude", "--frequency", "--current", "--mr-force", "--friction",
             "--inertance", "--screw-stiffness", "--screw-damping", "--duration", "--dt-out",
             "--backlash"], ["--duration", "1"]),
    "track": (["--amplitude", "--frequency", "--friction", "--inertance", "--f-max",
               "--compensator-force-max", "--sample-rate", "--duration", "--dt-out"],
              ["--duration", "1"]),
    "isolate": (["--mass", "--stiffness", "--damping", "--amplitude", "--frequency",
                 "--inertance", "--friction", "--viscous", "--current", "--duration",
                 "--dt-out"], ["--duration", "1"]),
    "transmissibility": (["--mass", "--stiffness", "--damping", "--inertance", "--friction",
                          "--fmin", "--fmax", "--points"], []),
    "road": (["--speed", "--duration", "--seed", "--dt", "--contact-length"],
             ["--duration", "1"]),
    "ride": (["--speed", "--duration", "--seed"], ["--duration", "3"]),
    "structure": (["--storeys", "--mass", "--stiffness", "--damping-ratio", "--storey",
                   "--inertance", "--friction", "--pga", "--duration", "--seed"],
                  ["--duration", "2"]),
    "sweep": (["--samples", "--duration", "--seed", "--chunk-size"],
              ["--amplitude", "0.01:0.03", "--samples", "4", "--duration", "1"]),
}
SUFFIX = {"ride": ".json", "structure": ".json"}


def _invoke(args, cwd):
    runner = CliRunner()
    start = time.perf_counter()
    old = os.getcwd()
    os.chdir(cwd)
    try:
        res = runner.invoke(cli, args, catch_exceptions=True)
    finally:
        os.chdir(old)
    return res, time.perf_counter() - start


def _finite_outputs(paths):
    import numpy as np
    import pandas as pd

    for p in paths:
        if not p.exists():
            continue
        if p.suffix == ".json":
            def refuse(c, p=p):
                pytest.fail(f"{p}: {c}")

            json.loads(p.read_text(), parse_constant=refuse)
        elif p.suffix == ".csv":
            df = pd.read_csv(p)
            num = df.select_dtypes("number").to_numpy()
            big = num[~np.isnan(num)]  # (NaN: an empty field, e.g. a masked inertance)
            assert not big.size or float(abs(big).max()) < 1e100, f"{p}: absurd numbers"
            assert not (abs(big) == math.inf).any(), f"{p}: infinite numbers"


def _check(args, folder, outputs):
    keep = Path(folder) / "keep.txt"
    keep.write_text("a file that was here before\n")
    before = {p: p.read_bytes() for p in Path(folder).iterdir() if p.is_file()}
    res, wall = _invoke(args, folder)
    assert wall < SECONDS, f"{args}: took {wall:.0f} s"
    if res.exception is not None and not isinstance(res.exception, SystemExit):
        import traceback

        pytest.fail(f"{args}: traceback\n" + "".join(traceback.format_exception(
            type(res.exception), res.exception, res.exception.__traceback__)))
    assert res.exit_code in (0, 2), (args, res.exit_code, res.output)
    if res.exit_code == 2:
        lines = [ln for ln in res.stderr.strip().splitlines()
                 if not ln.startswith("inerter: compiling")]  # (a first run's note)
        assert len(lines) == 1 and lines[0].startswith("inerter: error: "), (args, res.stderr)
        for p, data in before.items():
            assert p.read_bytes() == data, f"{args}: failed, and changed {p.name}"
    else:
        _finite_outputs(outputs)
    assert keep.read_text() == "a file that was here before\n"
    assert not [p for p in os.listdir(folder) if p.startswith(".")], "temporaries left"


@pytest.fixture(autouse=True)
def _small_memory(monkeypatch):
    monkeypatch.setenv("INERTER_MEMORY_LIMIT_GB", "0.05")


@pytest.mark.slow
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_option_under_extreme_values(command):
    options, base = COMMANDS[command]

    @FUZZ
    @given(st.dictionaries(st.sampled_from(options), NUMBER, min_size=1, max_size=3))
    def case(values):
        with tempfile.TemporaryDirectory() as folder:
            out = Path(folder) / f"out{SUFFIX.get(command, '.csv')}"
            args = [command, *base]
            for opt, val in values.items():
                if opt in args:
                    i = args.index(opt)
                    args[i + 1] = val
                else:
                    args += [opt, val]
            args += ["--output", str(out)]
            _check(args, folder, [out])

    case()


MALFORMED = [
    b"", b"\x00\x01\x02\xff", b"time_s,x1_m,force_N\n", b"time_s,x1_m,force_N\n0,0,0\n",
    b"a,b\n1,2\n3,4\n", b"time_s,x1_m,force_N\n" + b"0,0,0\n" * 200,
    b"time_s,x1_m,force_N\n" + b"".join(f"{k * 1e-3},{k},nan\n".encode() for k in range(200)),
    b"time_s,x1_m,force_N\n" + b"".join(f"{-k},{k},{k}\n".encode() for k in range(200)),
    b"{not json", b'{"fits": {}}', b"time_s,body_acceleration_m_s2\n0,1\n0,2\n",
]


@pytest.mark.slow
@pytest.mark.parametrize("command", ["comfort", "identify", "predict", "rig", "structure"])
def test_malformed_files(command):
    @FUZZ
    @given(st.sampled_from(MALFORMED), st.binary(max_size=200))
    def case(data, tail):
        with tempfile.TemporaryDirectory() as folder:
            bad = Path(folder) / "input.csv"
            bad.write_bytes(data + tail)
            out = Path(folder) / ("out.json" if command in ("identify", "structure") else
                                  "out.csv")
            args = {"comfort": ["comfort", str(bad)],
                    "identify": ["identify", str(bad)],
                    "predict": ["predict", str(bad), str(bad)],
                    "rig": ["rig", "--duration", "1", "--params", str(bad)],
                    "structure": ["structure", "--duration", "2", "--record", str(bad)],
                    }[command] + ["--output", str(out)]
            _check(args, folder, [out])

    case()
