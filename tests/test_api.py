"""The engine's public interface: solver objects and their names, the result family and
its status enum, compiling without writing into the network, controllers without run
state, and the engine's layering."""
from __future__ import annotations

import ast
import gc
import weakref
from pathlib import Path

import numpy as np
import pytest
from oracles import base_excited_sdof

import inerter
from inerter import (
    Exact,
    InerterValueError,
    Ramp,
    RigSetup,
    RungeKutta,
    Status,
    SteadyCycleResult,
    compile_network,
    rig_network,
    simulate,
    simulate_batch,
    steady_cycle,
)

ENGINE = Path(inerter.__file__).parent / "engine"


def _same(a, b):
    for name in ("x", "v", "a", "modes"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for k in a.forces:
        np.testing.assert_array_equal(a.forces[k], b.forces[k], err_msg=k)


@pytest.mark.parametrize("obj, name", [(Exact(), "exact"), (RungeKutta(8), "dop853"),
                                       (RungeKutta(order=4), "rk4")])
def test_solver_objects_equal_their_names(obj, name):
    net = rig_network(RigSetup())
    a = simulate(net, duration=1.0, solver=obj)
    b = simulate(net, duration=1.0, solver=name)
    c = simulate(net, duration=1.0, method=name)  # the older keyword
    _same(a, b)
    _same(a, c)
    assert obj.name == name


def test_auto_picks_exact_for_sines_and_dop853_otherwise():
    net = rig_network(RigSetup())
    _same(simulate(net, duration=1.0), simulate(net, duration=1.0, solver=Exact()))
    ramped = rig_network(RigSetup(), drive=Ramp(0.0, 0.01, 0.0, 0.5))
    assert Exact().unsupported(compile_network(ramped)) is not None
    _same(simulate(ramped, duration=1.0), simulate(ramped, duration=1.0, solver=RungeKutta(8)))
    with pytest.raises(InerterValueError, match="exact"):
        simulate(ramped, duration=1.0, solver=Exact())


def test_solver_argument_errors():
    net = rig_network(RigSetup())
    with pytest.raises(InerterValueError, match="order"):
        RungeKutta(order=5)
    with pytest.raises(InerterValueError, match="`solver`"):
        simulate(net, duration=1.0, solver="euler")
    with pytest.raises(InerterValueError, match="not both"):
        simulate(net, duration=1.0, solver="exact", method="rk4")
    with pytest.raises(InerterValueError, match="sequence"):
        simulate_batch(net, duration=1.0)


def test_batch_reports_a_failed_run_as_a_status_and_keeps_the_others():
    # RK4 at h = 10 ms on a 2 kHz oscillator diverges; the 5 Hz one does not
    stiff = base_excited_sdof(m=1e-3, c=0.0, k=1.6e5)
    ok = base_excited_sdof(m=1e-3, c=0.0, k=1.0)
    a, b = simulate_batch([ok, stiff], duration=2.0, dt=1e-2, solver=RungeKutta(4))
    assert a.status is Status.OK and a.success and a.message == "ok"
    assert b.status is Status.NONFINITE and b.status.failed and not b.success
    assert "NaN" in b.message
    _same(a, simulate(ok, duration=2.0, dt=1e-2, solver="rk4"))
    with pytest.raises(inerter.SimulationError, match="NaN"):
        simulate(stiff, duration=2.0, dt=1e-2, solver="rk4")


def test_steady_cycle_result_is_an_object_that_reads_like_the_old_mapping():
    f = np.array([0.5, 1.0, 2.0])
    out = steady_cycle(rig_network(RigSetup()), duration=4.0, window=1 / f, reference="x1",
                       vary={"x1.frequency": f})
    assert isinstance(out, SteadyCycleResult) and out.n_runs == 3
    assert set(out.keys()) == {"peak_force_N", "rms_force_N", "dissipated_energy_J",
                               "equivalent_inertance_kg", "status", "n_events",
                               "n_peak_refinements"}
    assert out["peak_force_N"] is out.peak_force_N and dict(out.items()).keys() == set(out)
    assert not out.failed.any() and out.messages() == ["ok"] * 3
    df = out.to_pandas()
    assert df.index.name == "run" and len(df) == 3
    np.testing.assert_array_equal(df["rms_force_N"].to_numpy(), out.rms_force_N)
    ds = out.to_xarray()
    assert ds["peak_force_N"].dims == ("run",) and ds["peak_force_N"].attrs["units"] == "N"
    np.testing.assert_array_equal(ds["equivalent_inertance_kg"].values,
                                  out.equivalent_inertance_kg)
    with pytest.raises(KeyError):
        out["peak_force"]


def test_compiling_writes_nothing_into_the_network_and_follows_its_changes():
    net = rig_network(RigSetup())
    before = dict(vars(net))
    sys1 = compile_network(net)
    assert vars(net).keys() == before.keys()
    assert compile_network(net) is sys1  # cached on content
    net.add_node("extra", mass=1.0)
    net.add_spring("k_extra", "extra", "x1", 100.0)
    sys2 = compile_network(net)
    assert sys2 is not sys1 and "extra" in sys2.coords
    assert "extra" not in sys1.network.nodes  # the old system kept its own snapshot
    ref = weakref.ref(net)
    del net, before
    gc.collect()
    assert ref() is None  # the cache holds no network alive


class _Counting:
    """A controller whose state lives in the run's memory."""

    sample_period = 0.01

    def __call__(self, m):
        n = m.memory.get("n", 0) + 1
        m.memory["n"] = n
        m.record(count=n, x1_m=m.x("x1"))
        return {"sai.friction": 310.0 + 10.0 * n}


def test_one_controller_serves_many_runs_and_each_run_returns_its_log():
    ctrl = _Counting()
    net = rig_network(RigSetup())
    a = simulate(net, duration=0.5, controller=ctrl)
    b = simulate(net, duration=0.5, controller=ctrl)
    log = a.controller_log
    assert vars(ctrl) == {}
    np.testing.assert_array_equal(log["count"], np.arange(1, 51))
    np.testing.assert_allclose(log["time_s"], 0.01 * np.arange(50), atol=1e-12)
    np.testing.assert_array_equal(log["x1_m"], np.interp(log["time_s"], a.time, a.node("x1")[0]))
    for k in log:
        np.testing.assert_array_equal(b.controller_log[k], log[k])
    _same(a, b)
    assert simulate(net, duration=0.5).controller_log == {}


def _imports(path: Path) -> set[str]:
    """Modules ``path`` imports, resolved relative to the ``inerter`` package."""
    pkg = path.relative_to(ENGINE.parent.parent).with_suffix("").parts
    if pkg[-1] == "__init__":
        pkg = pkg[:-1]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg[: len(pkg) - node.level + (path.name == "__init__.py")]
                mod = ".".join(base + ((node.module,) if node.module else ()))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
    return out


def test_engine_layers_import_only_downwards_and_files_stay_readable():
    kernels = [p for p in ENGINE.rglob("*.py") if p.relative_to(ENGINE).parts[0].startswith("_")
               and p.name != "__init__.py" or p.parent != ENGINE]
    upper = {f"inerter.engine.{m}" for m in ("core", "solvers", "packing", "results", "control",
                                              "compile")}
    for p in kernels:
        bad = {m for m in _imports(p) if m in upper or m.startswith("inerter.systems")}
        assert not bad, f"{p.name} imports {bad}"
    assert not {m for m in _imports(ENGINE.parent / "excitation.py") if "engine" in m}
    for p in ENGINE.rglob("*.py"):
        assert len(p.read_text().splitlines()) <= 900, p


def test_run_rig_takes_a_drive_of_its_own():
    """``run_rig(drive=...)``: the rig under another motion (a measured record's fitted
    drive), the same run as the network built with it."""
    from inerter import MultiSine, RigSetup, SAIModel, rig_network, run_rig, simulate

    drive = MultiSine(components=((0.02, 1.0, 0.0), (0.0004, 3.0, 0.4)))
    setup = RigSetup(sai=SAIModel(mr_force=800.0))
    r = run_rig(setup, drive=drive, duration=2.0)
    ref = simulate(rig_network(setup, drive=drive), duration=2.0)
    assert np.array_equal(r.result.x, ref.x)
    assert not np.array_equal(r.force, run_rig(setup, duration=2.0).force)
