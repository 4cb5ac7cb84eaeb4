"""OpenSees models of the rig and of the SDOF isolator, as an OpenSees user builds them.

The baseline a structural engineer would pick instead of this package: openseespy, a 1-D
model (``ndm 1, ndf 1``) with

* the inerter as an ``InertiaTruss`` element (inertance on the relative acceleration);
* the Coulomb element as a ``Truss`` of an ``ElasticPP`` material, the usual way to model
  friction in OpenSees: a stiff elastic branch ``k_stick`` (the stick) capped at the bound
  (the slip).  This regularises the stick, so the error falls as ``k_stick`` grows, and
  Newton's iterations stop converging when it grows too far for the step;
* the spring and the damper as one ``Truss`` of an ``Elastic`` material with damping
  tangent ``eta``;
* the driven node's motion imposed exactly (``MultipleSupport`` pattern, ``Trig``
  series for its displacement, velocity and acceleration);
* Newmark's average-acceleration method at a fixed step, Newton, a displacement-increment
  test, and recorders writing the results to files that are read back.

Like ``scipy_reference`` this module imports nothing from ``inerter``.  openseespy's
Linux wheel needs the system BLAS and LAPACK (Debian: ``libblas3 liblapack3``);
:func:`unavailable` says why it does not import where it does not.
"""
from __future__ import annotations

import os
import tempfile
import time

import numpy as np

_OPS = None


def _ops():
    """The openseespy module, imported once with its banner sent to /dev/null."""
    global _OPS
    if _OPS is None:
        saved = [os.dup(1), os.dup(2)]
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 1)
            os.dup2(null, 2)
            import openseespy.opensees as ops
        finally:
            os.dup2(saved[0], 1)
            os.dup2(saved[1], 2)
            for fd in (*saved, null):
                os.close(fd)
        _OPS = ops
    return _OPS


def unavailable() -> str | None:
    """None where openseespy imports, else why not (one line)."""
    try:
        _ops()
    except Exception as exc:  # noqa: BLE001 - any import failure is the answer
        return f"{type(exc).__name__}: {exc}".splitlines()[0]
    return None


def _start(ops, log):
    ops.wipe()
    ops.logFile(log, "-noEcho")
    ops.model("basic", "-ndm", 1, "-ndf", 1)


def _drive(ops, node, amplitude, frequency, t_end):
    """``x = A sin(ωt)`` imposed on ``node``: displacement, velocity and acceleration."""
    w = 2.0 * np.pi * frequency
    per, t1 = 1.0 / frequency, t_end + 1.0
    ops.timeSeries("Trig", 1, 0.0, t1, per, "-factor", amplitude)
    ops.timeSeries("Trig", 2, 0.0, t1, per, "-factor", amplitude * w, "-shift", np.pi / 2)
    ops.timeSeries("Trig", 3, 0.0, t1, per, "-factor", -amplitude * w * w)
    ops.pattern("MultipleSupport", 1)
    ops.groundMotion(1, "Plain", "-disp", 1, "-vel", 2, "-accel", 3)
    ops.imposedMotion(node, 1, 1)


def _elements(ops, inertance, k_stick, bound, stiffness, damping, spring_nodes):
    """The device between nodes 1 and 2 (inerter, and friction as ``ElasticPP`` of
    stiffness ``k_stick`` capped at ``bound``), and the spring and damper between
    ``spring_nodes``; trusses of length 1 m and area 1, so stress is force."""
    ops.element("InertiaTruss", 1, 1, 2, float(inertance))
    ops.uniaxialMaterial("ElasticPP", 1, float(k_stick), float(bound) / k_stick)
    ops.element("Truss", 2, 1, 2, 1.0, 1)
    ops.uniaxialMaterial("Elastic", 2, float(stiffness), float(damping))
    ops.element("Truss", 3, *spring_nodes, 1.0, 2)


def _analyse(ops, node, dt, t_end, tol, d):
    """Newmark (average acceleration) over ``t_end``; ``node``'s displacement and
    velocity on the grid ``0, dt, ..`` (from its recorders).  Returns (ok, t, x, v)."""
    ops.constraints("Transformation")
    ops.numberer("Plain")
    ops.system("FullGeneral")
    ops.test("NormDispIncr", tol, 50)
    ops.algorithm("Newton")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    fd, fv = os.path.join(d, "disp.out"), os.path.join(d, "vel.out")
    ops.recorder("Node", "-file", fd, "-time", "-node", node, "-dof", 1, "disp")
    ops.recorder("Node", "-file", fv, "-node", node, "-dof", 1, "vel")
    ok = ops.analyze(int(round(t_end / dt)), dt)
    ops.wipe()  # (closes the recorders' files)
    D = np.loadtxt(fd, ndmin=2)
    V = np.loadtxt(fv, ndmin=2)
    t = np.concatenate([[0.0], D[:, 0]])
    return ok == 0, t, np.concatenate([[0.0], D[:, 1]]), np.concatenate([[0.0], V[:, 0]])


def solve_rig_opensees(*, amplitude=0.02, frequency=1.0, bound=1310.0, inertance=600.0,
                       stiffness=5.5e6, damping=7000.0, t_end=10.0, dt=1e-3, k_stick=1e9,
                       tol=1e-12):
    """The rig of ``scipy_reference.solve_rig_scipy`` in OpenSees.

    Node 1 driven (``x1 = A sin ωt``), node 2 the nut, node 3 ground: inerter and friction
    (``ElasticPP``, stiffness ``k_stick`` [N/m], bound [N]) between 1 and 2, spring and
    damper between 2 and 3.  Returns dict(t, force (``k x2 + c v2`` [N]), x2, v2, ok (the
    analysis finished), wall_s); the arrays stop where the analysis failed.
    """
    ops = _ops()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        _start(ops, os.path.join(d, "ops.log"))
        for n in (1, 2, 3):
            ops.node(n, float(n - 1))  # (truss elements need a length)
        ops.fix(3, 1)
        _elements(ops, inertance, k_stick, bound, stiffness, damping, (2, 3))
        _drive(ops, 1, amplitude, frequency, t_end)
        ok, t, x2, v2 = _analyse(ops, 2, dt, t_end, tol, d)
    return {"t": t, "force": stiffness * x2 + damping * v2, "x2": x2, "v2": v2, "ok": ok,
            "wall_s": time.perf_counter() - start}


def solve_sdof_opensees(*, mass=557.0, stiffness=22000.0, damping=1500.0, inertance=600.0,
                        friction=310.0, amplitude=0.05, frequency=1.0, t_end=20.0, dt=1e-3,
                        k_stick=1e7, tol=1e-12):
    """The SDOF isolator of ``scipy_reference.solve_sdof_scipy`` in OpenSees: base node 1
    driven, payload node 2 of ``mass`` [kg]; spring, damper, inerter and friction
    (``ElasticPP``) between them.  Returns dict(t, x (payload [m]), ok, wall_s)."""
    ops = _ops()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        _start(ops, os.path.join(d, "ops.log"))
        ops.node(1, 0.0)
        ops.node(2, 1.0, "-mass", float(mass))
        _elements(ops, inertance, k_stick, friction, stiffness, damping, (1, 2))
        _drive(ops, 1, amplitude, frequency, t_end)
        ok, t, x, _ = _analyse(ops, 2, dt, t_end, tol, d)
    return {"t": t, "x": x, "ok": ok, "wall_s": time.perf_counter() - start}


def on_grid(t_model, values, t_eval):
    """``values`` at the times ``t_eval``, which must lie on the model's grid (NaN past
    its end: a failed analysis)."""
    dt = t_model[1] - t_model[0]
    idx = np.round(np.asarray(t_eval) / dt).astype(int)
    out = np.full(idx.shape, np.nan)
    ok = idx < len(values)
    out[ok] = values[idx[ok]]
    return out
