"""The paper report and the plain-Python (no numba) path of the engine."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np


def test_reproduce_writes_report_and_figures(tmp_path):
    from inerter.report import RIG_CASES, reproduce

    lines = []
    path = reproduce(tmp_path / "rep", progress=lines.append)
    text = path.read_text()
    for case in RIG_CASES:
        assert any(f"Fig. {case.figure}:" in ln for ln in lines)
    # device effects, tracking, compensators, isolation, frequency domain, ride, MR frame,
    # identification
    assert len(lines) == len(RIG_CASES) + 8
    for case in RIG_CASES:
        png = tmp_path / "rep" / f"fig{case.figure}.png"
        assert png.stat().st_size > 10_000
        assert f"| {case.figure} |" in text
    for name in ("fig8", "dynamic_stiffness", "device_effects", "fig9-0N", "fig9-50N", "fig12", "compensators",
                 "fig14", "transmissibility", "ride", "identification"):
        assert (tmp_path / "rep" / f"{name}.png").stat().st_size > 10_000
    # the statements the physics of eq. 6/7 must reproduce
    for claim in ("Force rises with current", "grows with frequency", "√(k_s/b)/2π",
                  "10 N of friction", "follows b* continuously", "segmented"):
        row = next(l for l in text.splitlines() if claim in l)
        assert row.rstrip().endswith("| reproduced |"), row
    assert "## Which real-device effect explains what" in text
    # Fig. 14's headline holds by the peak only (the table across metrics and models)
    row = next(ln for ln in text.splitlines() if "over 4 times smaller" in ln)
    assert "partly: only by the peak" in row
    assert "| + the device's c_vis" in text
    assert "## An MR damper with its own dynamics in a frame" in text
    # conclusion (iii) over frequency: it holds below about 1.6 Hz only
    row = next(ln for ln in text.splitlines() if ln.startswith("| (iii) The SAI without"))
    assert "| partly: over 0.30–1.60 Hz, not over 1.87–10.00 Hz |" in row
    assert "**Calibration basis.**" in text
    row = next(ln for ln in text.splitlines() if ln.startswith("| With the compensator (a semi"))
    assert "NOT reproduced: the compensator must be active" in row


def test_rig_case_metrics_see_the_screw_ringing():
    from inerter.report import RigCase, _run_case, rig_case_metrics
    from inerter.device import PROTOTYPE

    case = RigCase("x", 0.5, 1.0, 0.02)
    q = rig_case_metrics(_run_case(case, PROTOTYPE, "nonlinear"), _run_case(case, PROTOTYPE, "ideal"))
    ring = np.sqrt(PROTOTYPE.screw_stiffness / PROTOTYPE.inertance) / (2 * np.pi)
    assert abs(q["fluctuation_Hz"] - ring) < 1.0
    assert q["events_per_cycle"] == 4


def test_plain_python_path_gives_the_compiled_result():
    code = (
        "import json; from inerter import Network, Sine, simulate; "
        "n=Network(); n.add_node('x1'); n.add_node('x2'); "
        "n.add_inerter('b','x1','x2',600.0); n.add_friction('mr','x1','x2',1310.0); "
        "n.add_spring('ks','x2','ground',5.5e6); n.add_damper('cs','x2','ground',7000.0); "
        "n.prescribe('x1', Sine(amplitude=0.02, frequency=1.0)); "
        "r=simulate(n, duration=0.3); "
        "print(json.dumps([list(map(float, r.transmitted_force())), r.n_events]))"
    )
    out = {}
    for flag in ("0", "1"):
        env = dict(os.environ, INERTER_NO_JIT=flag)
        p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                           check=True, timeout=600)
        out[flag] = json.loads(p.stdout.strip().splitlines()[-1])
    f_jit, n_jit = np.array(out["0"][0]), out["0"][1]
    f_py, n_py = np.array(out["1"][0]), out["1"][1]
    assert n_jit == n_py and n_jit > 0
    assert np.max(np.abs(f_jit - f_py)) <= 1e-9 * np.max(np.abs(f_jit))


def test_the_compensator_verdict_follows_its_numbers():
    from inerter.report import compensator_verdict

    assert compensator_verdict(39.9, 0.0).startswith("NOT reproduced")
    assert "39.9 J per cycle" in compensator_verdict(39.9, 0.0)
    assert compensator_verdict(0.0, 0.0) == "reproduced"  # nothing to supply
    assert compensator_verdict(39.9, 2000.0) == "reproduced"  # a damper that does reach b*


def test_the_sensitivity_verdict_follows_the_whole_table():
    from inerter.report import sensitivity_verdict

    t = {"paper": {"peak": 4.12, "rms": 3.84}, "other": {"peak": 3.59, "rms": 3.38}}
    assert sensitivity_verdict(t, 4.0, "paper").startswith("partly: only by the peak 4.12")
    t["paper"]["rms"] = 4.01  # every cell of the paper's own case clears it
    assert sensitivity_verdict(t, 4.0, "paper") == "reproduced"
    t["paper"] = {"peak": 3.9, "rms": 3.8}
    assert sensitivity_verdict(t, 4.0, "paper").startswith("NOT reproduced (3.38–3.90")


def test_the_force_verdicts_follow_their_numbers():
    from inerter.report import overprediction_verdict, range_verdict

    assert overprediction_verdict(2696.0, 3043.0, 2686.0).startswith("NOT reproduced under eq. 7")
    assert overprediction_verdict(3100.0, 3043.0, 2686.0).startswith("reproduced")
    assert range_verdict({"a": 4396.0, "b": 6689.0}).startswith("partly: a 4.4 kN within")
    assert range_verdict({"a": 3900.0}) == "reproduced"
    assert range_verdict({"b": 6689.0}).startswith("NOT reproduced")


def test_the_frequency_verdicts_follow_their_numbers():
    from inerter.report import frequency_claims

    f = np.array([0.5, 1.0, 2.0, 5.0])
    conv = np.array([1.3, 2.5, 0.4, 0.1])
    rows = frequency_claims(f, conv, [1.0, 0.7, 0.5, 0.5], [1.0, 0.8, 0.5, 0.5],
                            [1.2, 0.5, 0.48, 0.5])
    assert rows[0][2] == "partly: over 0.50–1.00 Hz, not over 2.00–5.00 Hz"
    assert "at 5 Hz: 0.50 against 0.10" in rows[0][1]
    assert rows[1][2] == "partly: over 1.00–2.00 Hz, not over 0.50–0.50 Hz, 5.00–5.00 Hz"
    # an SAI that helps everywhere, and friction that never hurts: both reproduced
    rows = frequency_claims(f, conv, conv * 0.5, conv * 0.6, conv * 0.4)
    assert rows[0][2] == "reproduced" and rows[1][2] == "reproduced"
    rows = frequency_claims(f, conv, conv * 2, conv * 2, conv * 3)
    assert rows[0][2] == "NOT reproduced" and rows[1][2] == "NOT reproduced"


def test_the_calibration_basis_is_stated_with_its_numbers():
    from inerter.device import PROTOTYPE
    from inerter.report import calibration_lines

    text = "\n".join(calibration_lines(PROTOTYPE))
    plateau = PROTOTYPE.friction + PROTOTYPE.max_field_force
    assert f"| Coulomb plateau f + F_MR (`plateau`) | {plateau:.0f} | 0.819 |" in text
    assert f"F_MR(1 A) = {PROTOTYPE.max_field_force:.0f} N" in text
    assert f"{PROTOTYPE.coil.inductance:.2f} H" in text


def test_rig_loops_in_a_grid_titles_each_row_not_the_figure():
    """Drawn into a row of a grid, each call titles its row (a figure-wide title would
    be overwritten by the next row's); on a figure of its own the title is the figure's."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from inerter import RigSetup, SAIModel, run_rig
    from inerter.plotting import rig_loops

    r = run_rig(RigSetup(sai=SAIModel(mr_force=800.0)), duration=2.0)
    fig, ax = plt.subplots(2, 3)
    rig_loops(r, axes=ax[0], title="row 1")
    rig_loops(r, axes=ax[1], title="row 2")
    assert [a.get_title(loc="left") for a in ax[:, 0]] == ["row 1", "row 2"]
    assert fig._suptitle is None
    own, _ = rig_loops(r, title="alone")
    assert own._suptitle.get_text() == "alone"
    plt.close("all")
