"""OpenSees as an independent solver (inerter.testing.opensees_reference), where it imports.

OpenSees regularises the stick (friction as a stiff ``ElasticPP`` branch), so it cannot
agree with the exact stick-slip solution to round-off; what it must do is converge to it
as the stick stiffens.  These tests check that on the rig and on the SDOF isolator: the
engine's exact solution is the limit of the regularised OpenSees models.  They are skipped
where openseespy does not import (it is the ``bench`` extra, and its Linux wheel needs the
system BLAS and LAPACK).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from inerter.testing import opensees_reference as osr  # noqa: E402  (imports no other inerter module)

_PATH = Path(osr.__file__)


def test_module_is_independent_of_inerter_package():
    src = _PATH.read_text()
    assert "import inerter" not in src and "from inerter" not in src


needs_opensees = pytest.mark.skipif(osr.unavailable() is not None,
                                    reason=f"openseespy does not import: {osr.unavailable()}")


@needs_opensees
def test_rig_converges_to_the_exact_stick_slip_solution():
    from inerter import Network, Sine, simulate

    case = dict(amplitude=0.02, frequency=1.0, bound=1310.0, inertance=600.0, stiffness=5.5e6,
                damping=7000.0)
    net = Network()
    net.add_node("x1")
    net.add_node("x2")
    net.add_inerter("b", "x1", "x2", case["inertance"])
    net.add_friction("mr", "x1", "x2", case["bound"])
    net.add_spring("ks", "x2", "ground", case["stiffness"])
    net.add_damper("cs", "x2", "ground", case["damping"])
    net.prescribe("x1", Sine(amplitude=case["amplitude"], frequency=case["frequency"]))
    r = simulate(net, duration=4.0, method="exact")
    exact = r.transmitted_force()
    peak = np.abs(exact).max()
    errs = []
    for k_stick in (1e8, 1e9, 1e10):
        s = osr.solve_rig_opensees(**case, t_end=4.0, dt=1e-4, k_stick=k_stick)
        assert s["ok"]
        force = osr.on_grid(s["t"], s["force"], r.time)
        errs.append(np.abs(force - exact).max() / peak)
    # the regularisation error falls at least threefold per decade of stick stiffness
    # (measured: 7x, then 4.5x where Newmark's own error at 0.1 ms starts to show)
    assert errs[0] > 3 * errs[1] > 9 * errs[2]
    assert errs[2] < 3e-3


@needs_opensees
def test_sdof_isolator_converges_to_the_exact_solution():
    from inerter.systems import IsolatorSetup, SAIModel, run_isolator

    setup = IsolatorSetup(sai=SAIModel(inertance=600.0, friction=310.0, model="ideal"))
    r = run_isolator(setup, duration=8.0)
    x = r.result.node("payload")[0]
    scale = np.abs(x).max()
    errs = []
    for k_stick in (1e6, 1e7, 1e8):
        s = osr.solve_sdof_opensees(t_end=8.0, dt=1e-3, k_stick=k_stick)
        assert s["ok"]
        errs.append(np.abs(osr.on_grid(s["t"], s["x"], r.time) - x).max() / scale)
    # (measured: 3.2x per decade)
    assert errs[0] > 2 * errs[1] > 4 * errs[2]
    assert errs[2] < 1e-2
