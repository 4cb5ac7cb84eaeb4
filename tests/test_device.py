"""Tests of the device chain: fluid (tau_y(H)), coil (I -> H, lag) and the SAI device."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import dblquad, quad, solve_ivp

from inerter._errors import InerterTypeError, InerterValueError
from inerter.coil import Coil
from inerter.device import PROTOTYPE, PROTOTYPE_COIL, SAIDevice
from inerter.fluid import MRF_132DG, CarlsonFluid, MRFluid, TabulatedFluid

TWO_PI = 2.0 * math.pi
V_PEAK_1HZ_20MM = TWO_PI * 1.0 * 0.020


# --- eq. 1: inertance -------------------------------------------------------------
def test_inertance_eq1_by_hand():
    dev = SAIDevice(
        flywheel_radius=0.05,
        housing_radius=0.052,
        flywheel_length=0.02,
        flywheel_density=7000.0,
        extra_inertia=1e-4,
        lead=0.016,
    )
    j = 0.5 * 7000.0 * math.pi * 0.02 * 0.05**4 + 1e-4
    assert dev.moment_of_inertia == pytest.approx(j, rel=1e-14)
    assert dev.inertance == pytest.approx(j * (TWO_PI / 0.016) ** 2, rel=1e-14)
    assert dev.gap == pytest.approx(0.002, rel=1e-12)


def test_flywheel_inertia_against_numeric_integral():
    # J = int rho r^2 dV over the disc = int_0^R1 rho r^2 (2 pi r L) dr
    dev = PROTOTYPE
    j_num, _ = quad(
        lambda r: dev.flywheel_density * r**2 * TWO_PI * r * dev.flywheel_length,
        0.0,
        dev.flywheel_radius,
        epsabs=0.0,
        epsrel=1e-13,
    )
    assert dev.flywheel_inertia == pytest.approx(j_num, rel=1e-12)


# --- the prototype against the paper -----------------------------------------------
def test_prototype_inertance_is_600_kg():
    assert PROTOTYPE.inertance == pytest.approx(600.0, rel=1e-15, abs=0.0)
    assert PROTOTYPE.extra_inertia > 0.0
    # the disc alone is within 0.3 % of 600 kg: the extra inertia is a small trim
    assert PROTOTYPE.flywheel_inertia * PROTOTYPE.transmission_ratio**2 == pytest.approx(
        600.0, rel=3e-3
    )


def test_prototype_friction_and_coil():
    assert PROTOTYPE.friction == 310.0
    assert PROTOTYPE.coil == PROTOTYPE_COIL
    assert PROTOTYPE.coil.field(1.0) == pytest.approx(2e5, rel=1e-15)
    # the coil's inductance is its magnetic circuit's: L/R = 0.54 s
    assert PROTOTYPE.coil.inductance == PROTOTYPE.circuit_inductance()
    assert PROTOTYPE.coil.time_constant == pytest.approx(0.5389, rel=1e-4)


def test_prototype_total_force_about_4_kN_at_1A():
    total = (
        PROTOTYPE.friction
        + PROTOTYPE.field_force(1.0)
        + PROTOTYPE.viscous_coefficient * V_PEAK_1HZ_20MM
    )
    assert total == pytest.approx(4000.0, rel=0.03)
    assert PROTOTYPE.summary()["total_force_N"] == pytest.approx(total, rel=1e-14)
    assert PROTOTYPE.field_force(1.0) == pytest.approx(3600.0, rel=0.01)
    assert PROTOTYPE.viscous_coefficient == pytest.approx(760.0, rel=0.01)


def test_prototype_ringing_frequency():
    assert TWO_PI * PROTOTYPE.ringing_frequency == pytest.approx(
        math.sqrt(5.5e6 / 600.0), rel=1e-14
    )
    assert TWO_PI * PROTOTYPE.ringing_frequency == pytest.approx(96.0, rel=0.01)


def test_field_force_monotone_and_saturating():
    i = np.linspace(0.0, 1.0, 201)
    f = PROTOTYPE.field_force(i)
    assert f[0] == 0.0
    assert np.all(np.diff(f) > 0.0)
    # concave (diminishing increments), and bounded by the fluid's saturation
    assert np.all(np.diff(f, 2) < 0.0)
    f_sat = PROTOTYPE._force_per_yield_stress * MRF_132DG.saturation_yield_stress
    assert PROTOTYPE.field_force(100.0) == pytest.approx(f_sat, rel=1e-12)
    assert np.all(f < f_sat)
    # the sign of the current does not matter
    assert PROTOTYPE.field_force(-0.5) == PROTOTYPE.field_force(0.5)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(min_value=0.0, max_value=1.0),
    st.floats(min_value=0.0, max_value=1.0),
)
def test_field_force_monotone_property(i1, i2):
    lo, hi = sorted((i1, i2))
    assert PROTOTYPE.field_force(lo) <= PROTOTYPE.field_force(hi)
    tab = dataclasses.replace(
        PROTOTYPE,
        fluid=TabulatedFluid(
            field_points=(0.0, 5e4, 1e5, 1.5e5, 2e5, 3e5),
            yield_stress_points=(0.0, 12e3, 27e3, 27e3, 41e3, 46e3),  # with a plateau
            viscosity=0.112,
        ),
    )
    assert tab.field_force(lo) <= tab.field_force(hi)


def test_summary_keys_and_values():
    s = PROTOTYPE.summary()
    assert s["inertance_kg"] == 600.0
    assert s["currents_A"] == (0.0, 0.25, 0.5, 0.75, 1.0)
    assert s["field_force_N"] == tuple(float(PROTOTYPE.field_force(i)) for i in s["currents_A"])
    assert s["reference_velocity_m_per_s"] == pytest.approx(V_PEAK_1HZ_20MM)
    assert s["viscous_force_N"] == pytest.approx(
        PROTOTYPE.viscous_coefficient * V_PEAK_1HZ_20MM, rel=1e-14
    )
    assert s["viscous_torque_share"] == pytest.approx(
        s["viscous_torque_Nm"] / (s["viscous_torque_Nm"] + s["field_torque_Nm"])
    )
    assert s["coil_time_constant_s"] == pytest.approx(s["circuit_time_constant_s"], rel=1e-15)
    text = PROTOTYPE.summary_text()
    for needle in ("600.00 kg", "Carlson", "Bingham", "xi = 0.8", "delta = 0.9", "magnetic"):
        assert needle in text


# --- eq. 5a / 5b against integrals of the shear stress ------------------------------
@pytest.mark.parametrize("velocity", [0.01, 0.1257, -0.3])
def test_viscous_torque_eq5a_against_surface_integral(velocity):
    dev = PROTOTYPE
    r1, length, eta, s_d = dev.flywheel_radius, dev.flywheel_length, dev.fluid.viscosity, dev.gap
    omega = TWO_PI * velocity / dev.lead  # rad/s, n_d = v / p rev/s
    tau = eta * omega * r1 / s_d  # thin-gap Couette shear stress on the flywheel [Pa]
    # T = int tau r dA over the cylinder r = R1: dA = R1 dtheta dz
    torque, _ = dblquad(
        lambda theta, z: tau * r1 * r1, 0.0, length, 0.0, TWO_PI, epsabs=0.0, epsrel=1e-12
    )
    assert dev.viscous_torque(velocity) == pytest.approx(torque, rel=1e-10)
    assert dev.viscous_force(velocity) == pytest.approx(
        dev.transmission_ratio * torque, rel=1e-10
    )
    assert dev.viscous_coefficient * velocity == pytest.approx(
        dev.transmission_ratio * torque, rel=1e-10
    )


def test_viscous_torque_eq5a_is_thin_gap_limit_of_exact_couette():
    # exact cylindrical Couette torque 4 pi eta omega L R1^2 R2^2 / (R2^2 - R1^2)
    for gap in (1e-3, 1e-4, 1e-5):
        dev = dataclasses.replace(PROTOTYPE, housing_radius=PROTOTYPE.flywheel_radius + gap)
        r1, r2 = dev.flywheel_radius, dev.housing_radius
        omega = TWO_PI * 0.1 / dev.lead
        exact = (
            4 * math.pi * dev.fluid.viscosity * omega * dev.flywheel_length
            * r1**2 * r2**2 / (r2**2 - r1**2)
        )
        ratio = exact / dev.viscous_torque(0.1)
        assert ratio == pytest.approx(2 * r2**2 / (r1 * (r1 + r2)), rel=1e-9)
        assert 1.0 < ratio < 1.0 + 1.6 * gap / r1


@pytest.mark.parametrize("current", [0.1, 0.5, 1.0])
def test_field_torque_eq5b_against_surface_integral(current):
    # eq. 5b = (xi delta / 2) * int tau_y r dA over the cylinder of mean-square
    # radius Rm^2 = (R1^2 + R2^2)/2 (the factor 1/2 is the paper's)
    dev = PROTOTYPE
    tau_y = MRF_132DG.yield_stress(dev.coil.field(current))
    rm = math.sqrt((dev.flywheel_radius**2 + dev.housing_radius**2) / 2.0)
    ideal, _ = dblquad(
        lambda theta, z: tau_y * rm * rm,
        0.0,
        dev.flywheel_length,
        0.0,
        TWO_PI,
        epsabs=0.0,
        epsrel=1e-12,
    )
    xi_delta = dev.effective_area_ratio * dev.leakage_coefficient
    assert dev.field_torque(current) == pytest.approx(xi_delta / 2.0 * ideal, rel=1e-10)
    by_hand = (
        math.pi * (dev.flywheel_radius**2 + dev.housing_radius**2) * dev.flywheel_length
        * tau_y * xi_delta / 2.0
    )
    assert dev.field_torque(current) == pytest.approx(by_hand, rel=1e-14)
    assert dev.field_force(current) == pytest.approx(
        dev.transmission_ratio * by_hand, rel=1e-14
    )


def test_controllable_force_eq4():
    i = np.array([0.0, 0.5, 1.0])[:, None]
    v = np.array([-0.2, 0.0, 0.1257])[None, :]
    f = PROTOTYPE.controllable_force(i, v)
    assert f.shape == (3, 3)
    expected = PROTOTYPE.transmission_ratio * (
        np.abs(PROTOTYPE.viscous_torque(v)) + PROTOTYPE.field_torque(i)
    )
    np.testing.assert_allclose(f, expected, rtol=1e-14)


# --- inverse: current for force ------------------------------------------------------
def test_current_for_force_round_trip_carlson():
    i = np.linspace(0.0, 1.0, 1001)
    back = PROTOTYPE.current_for_force(PROTOTYPE.field_force(i))
    np.testing.assert_allclose(back, i, rtol=0.0, atol=1e-9)
    assert PROTOTYPE.current_for_force(PROTOTYPE.max_field_force) == pytest.approx(1.0, abs=1e-12)
    assert isinstance(PROTOTYPE.current_for_force(1000.0), float)


def test_current_for_force_round_trip_tabulated():
    dev = dataclasses.replace(
        PROTOTYPE, fluid=TabulatedFluid.from_fluid(MRF_132DG, np.linspace(0.0, 3e5, 13))
    )
    i = np.linspace(0.0, 1.0, 301)
    f = dev.field_force(i)
    back = dev.current_for_force(f)
    np.testing.assert_allclose(dev.field_force(back), f, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(back, i, rtol=0.0, atol=1e-9)


def test_current_for_force_range_and_clip():
    f_max = PROTOTYPE.max_field_force
    with pytest.raises(InerterValueError, match="`force` must be in"):
        PROTOTYPE.current_for_force(f_max * 1.001)
    with pytest.raises(InerterValueError, match="`force` must be in"):
        PROTOTYPE.current_for_force([100.0, -1.0])
    with pytest.raises(InerterValueError, match="`force` must be finite"):
        PROTOTYPE.current_for_force(np.nan)
    out = PROTOTYPE.current_for_force([-5.0, 0.0, 2 * f_max], clip=True)
    np.testing.assert_allclose(out, [0.0, 0.0, 1.0], atol=1e-12)


# --- fluids -------------------------------------------------------------------------------
def test_carlson_formula():
    fl = CarlsonFluid(volume_fraction=0.25, carrier_coefficient=1.16, viscosity=0.09)
    h = np.array([0.0, 3e4, 2e5, 1e6])
    expected = 1.16 * 271700 * 0.25**1.5239 * np.tanh(6.33e-6 * h)
    np.testing.assert_allclose(fl.yield_stress(h), expected, rtol=1e-14)
    np.testing.assert_allclose(fl.field_for_yield_stress(expected[:3]), h[:3], rtol=1e-9)
    assert isinstance(fl, MRFluid)
    assert isinstance(fl.yield_stress(1e5), float)


def test_mrf_132dg_constant():
    assert MRF_132DG.volume_fraction == 0.32
    assert MRF_132DG.carrier_coefficient == 1.0
    assert MRF_132DG.viscosity == 0.112
    assert "MRF-132DG" in MRF_132DG.name
    # the datasheet's yield stress at 200 kA/m is in the 40-50 kPa range
    assert 38e3 < MRF_132DG.yield_stress(2e5) < 50e3


def test_tabulated_matches_carlson():
    h_table = np.linspace(0.0, 4e5, 41)  # every 10 kA/m, as a datasheet curve
    tab = TabulatedFluid.from_fluid(MRF_132DG, h_table)
    h = np.linspace(1.0, 4e5, 20001)
    np.testing.assert_allclose(tab.yield_stress(h), MRF_132DG.yield_stress(h), rtol=5e-3)
    assert tab.viscosity == MRF_132DG.viscosity
    # saturation beyond the table
    assert tab.yield_stress(1e7) == pytest.approx(MRF_132DG.yield_stress(4e5), rel=1e-14)
    assert tab.yield_stress(0.0) == 0.0


def test_tabulated_residual_yield_stress_and_inverse():
    fl = TabulatedFluid(
        field_points=(0.0, 1e5, 2e5), yield_stress_points=(500.0, 20e3, 30e3), viscosity=0.1
    )
    assert fl.yield_stress(0.0) == 500.0
    assert fl.field_for_yield_stress(100.0) == 0.0
    h = fl.field_for_yield_stress(25e3)
    assert fl.yield_stress(h) == pytest.approx(25e3, rel=1e-12)
    with pytest.raises(InerterValueError, match="`tau_y` must be at most"):
        fl.field_for_yield_stress(31e3)
    # the device maps forces below field_force(0) to 0 A
    dev = dataclasses.replace(PROTOTYPE, fluid=fl)
    assert dev.current_for_force(0.5 * dev.field_force(0.0)) == 0.0


def test_tabulated_is_hashable_and_comparable():
    a = TabulatedFluid(field_points=[0.0, 1e5], yield_stress_points=[0.0, 1e4], viscosity=0.1)
    b = TabulatedFluid(field_points=(0, 100000), yield_stress_points=(0, 10000), viscosity=0.1)
    assert a == b and hash(a) == hash(b)
    assert a.field_points == (0.0, 1e5)


# --- coil ----------------------------------------------------------------------------------
def test_coil_field_and_power():
    coil = Coil(turns=250, resistance=2.0, inductance=0.01, gap_path_length=1.5e-3,
                max_current=2.0)
    np.testing.assert_allclose(coil.field([0.0, 1.0, -2.0]), [0.0, 250 / 1.5e-3, -500 / 1.5e-3])
    assert coil.current_for_field(coil.field(0.7)) == pytest.approx(0.7, rel=1e-15)
    assert coil.power(1.5) == pytest.approx(4.5)
    assert coil.voltage_required(1.0, 50.0) == pytest.approx(2.0 + 0.5)
    assert coil.max_field == pytest.approx(500 / 1.5e-3)


def test_coil_step_current_exact():
    coil = PROTOTYPE_COIL
    tau = coil.time_constant
    i = coil.step_current(np.array([0.0, 1.0]), np.array([1.0, 0.25]), 0.01)
    np.testing.assert_allclose(
        i, [1.0 - math.exp(-0.01 / tau), 0.25 + 0.75 * math.exp(-0.01 / tau)], rtol=1e-14
    )
    assert coil.step_current(0.3, 0.9, 0.0) == 0.3
    with pytest.raises(InerterValueError, match="`dt` must be non-negative"):
        coil.step_current(0.0, 1.0, -1e-3)


def test_coil_lag_response_against_solve_ivp():
    coil = PROTOTYPE_COIL
    tau = coil.time_constant
    period = 0.004
    rng = np.random.default_rng(1)
    u = rng.uniform(0.0, 1.0, 40)
    i0 = 0.2
    t = np.sort(rng.uniform(0.0, 0.2, 300))  # beyond the last sample: last held
    exact = coil.lag_response(t, u, period, i0=i0)

    # integrate the ODE interval by interval (the command jumps at sample instants)
    n_int = int(np.ceil(t[-1] / period)) + 1
    ref = np.empty_like(t)
    state = i0
    for k in range(n_int):
        t0, t1 = k * period, (k + 1) * period
        cmd = u[min(k, u.size - 1)]
        sel = (t >= t0) & (t < t1)
        sol = solve_ivp(
            lambda _t, y, c=cmd: (c - y) / tau,
            (t0, t1),
            [state],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
            t_eval=np.concatenate((t[sel], [t1])),
        )
        assert sol.success
        ref[sel] = sol.y[0, :-1]
        state = sol.y[0, -1]
    np.testing.assert_allclose(exact, ref, rtol=1e-10, atol=1e-12)


def test_coil_lag_response_steps_match_recursion():
    coil = PROTOTYPE_COIL
    u = np.array([1.0, 1.0, 0.0, 0.5])
    T = 0.01
    t = np.arange(5) * T
    i = coil.lag_response(t, u, T)
    expected = [0.0]
    for uk in u:
        expected.append(coil.step_current(expected[-1], uk, T))
    np.testing.assert_allclose(i, expected, rtol=1e-13, atol=1e-15)


def test_coil_lag_response_validation():
    with pytest.raises(InerterValueError, match="`t` must be non-negative"):
        PROTOTYPE_COIL.lag_response([-0.1], [1.0], 0.01)
    with pytest.raises(InerterValueError, match="`sample_period`"):
        PROTOTYPE_COIL.lag_response([0.1], [1.0], 0.0)
    with pytest.raises(InerterValueError, match="`i_cmd_samples`"):
        PROTOTYPE_COIL.lag_response([0.1], [], 0.01)


# --- validation -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("field", "value", "pattern"),
    [
        ("flywheel_radius", -0.01, r"`flywheel_radius` must be positive, got -0\.01\."),
        ("housing_radius", 0.045, r"`housing_radius` must exceed `flywheel_radius`"),
        ("flywheel_length", 0.0, r"`flywheel_length` must be positive, got 0\.0\."),
        ("flywheel_density", -1.0, r"`flywheel_density` must be positive"),
        ("extra_inertia", -1e-6, r"`extra_inertia` must be non-negative"),
        ("lead", 0.0, r"`lead` must be positive"),
        ("effective_area_ratio", 1.2, r"`effective_area_ratio` must be in \(0, 1\], got 1\.2\."),
        ("effective_area_ratio", 0.0, r"`effective_area_ratio` must be in \(0, 1\]"),
        ("leakage_coefficient", -0.1, r"`leakage_coefficient` must be in \(0, 1\]"),
        ("friction", -5.0, r"`friction` must be non-negative, got -5\.0\."),
        ("screw_stiffness", 0.0, r"`screw_stiffness` must be positive"),
        ("screw_damping", -1.0, r"`screw_damping` must be non-negative"),
        ("lead", math.nan, r"`lead` must be finite"),
    ],
)
def test_device_validation(field, value, pattern):
    with pytest.raises(InerterValueError, match=pattern):
        dataclasses.replace(PROTOTYPE, **{field: value})
    assert issubclass(InerterValueError, ValueError)


def test_device_type_validation():
    with pytest.raises(InerterTypeError, match="`fluid` must be"):
        dataclasses.replace(PROTOTYPE, fluid="MRF-132DG")
    with pytest.raises(InerterTypeError, match="`coil` must be"):
        dataclasses.replace(PROTOTYPE, coil=None)
    with pytest.raises(TypeError, match="`lead` must be a real number"):
        dataclasses.replace(PROTOTYPE, lead="10 mm")


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"volume_fraction": 0.9}, r"^`volume_fraction` must be in \(0, 0\.6\), got 0\.9\.$"),
        ({"volume_fraction": 0.0}, r"`volume_fraction` must be in \(0, 0\.6\)"),
        ({"carrier_coefficient": 0.0}, r"`carrier_coefficient` must be positive, got 0\.0\."),
        ({"viscosity": -0.1}, r"`viscosity` must be positive, got -0\.1\."),
    ],
)
def test_carlson_validation(kwargs, pattern):
    base = {"volume_fraction": 0.32, "viscosity": 0.112}
    with pytest.raises(ValueError, match=pattern):
        CarlsonFluid(**{**base, **kwargs})


@pytest.mark.parametrize(
    ("h", "t", "pattern"),
    [
        ((0.0,), (0.0,), r"`field_points` must be a 1-D sequence of at least 2"),
        ((0.0, 1e5), (0.0,), r"`yield_stress_points` must have the same length"),
        ((0.0, 1e5, 1e5), (0.0, 1.0, 2.0), r"`field_points` must be strictly increasing"),
        ((0.0, 2e5, 1e5), (0.0, 1.0, 2.0), r"`field_points` must be strictly increasing"),
        ((1e3, 1e5), (0.0, 1.0), r"`field_points` must start at 0, got 1000\.0\."),
        ((0.0, 1e5), (-1.0, 1.0), r"`yield_stress_points` must be non-negative, got -1\.0\."),
        ((0.0, 1e5), (2.0, 1.0), r"`yield_stress_points` must be non-decreasing"),
    ],
)
def test_tabulated_validation(h, t, pattern):
    with pytest.raises(InerterValueError, match=pattern):
        TabulatedFluid(field_points=h, yield_stress_points=t, viscosity=0.1)


@pytest.mark.parametrize(
    "field", ["turns", "resistance", "inductance", "gap_path_length", "max_current"]
)
def test_coil_validation(field):
    with pytest.raises(InerterValueError, match=rf"`{field}` must be positive, got"):
        dataclasses.replace(PROTOTYPE_COIL, **{field: 0.0})
    with pytest.raises(InerterValueError, match=rf"`{field}`"):
        dataclasses.replace(PROTOTYPE_COIL, **{field: -1.0})


def test_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PROTOTYPE.lead = 0.02  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        MRF_132DG.viscosity = 0.2  # type: ignore[misc]


def test_the_voltage_limited_driver_is_its_ode():
    """dI/dt = (V − R I)/L with V = clip(R I + L (I_cmd − I)/τ_d, ±V_s): the closed form
    against a tight scipy integration, saturated, unsaturated and a falling command."""
    from scipy.integrate import solve_ivp

    from inerter.coil import Coil

    c = Coil(turns=400, resistance=4.0, inductance=1.0, gap_path_length=2e-3, max_current=1.0)
    for vs, i0, cmd, td in ((24.0, 0.0, 1.0, 1e-3), (24.0, 1.0, 0.0, 1e-3),
                            (1e4, 0.2, 0.9, 2e-3), (3.0, 0.0, 1.0, 1e-3), (12.0, 0.3, -0.5, 5e-3),
                            # the loop holds at first, then its voltage reaches the limit
                            (3.0, 0.801, 0.8, 1e-3)):
        def rhs(t, y):
            v = min(max(4.0 * y[0] + 1.0 * (cmd - y[0]) / td, -vs), vs)
            return [(v - 4.0 * y[0]) / 1.0]
        for dt in (1e-3, 0.02, 0.3, 2.0):
            ref = solve_ivp(rhs, (0, dt), [i0], rtol=1e-12, atol=1e-14, method="LSODA").y[0, -1]
            got = c.driven_current(i0, cmd, dt, supply_voltage=vs, loop_time_constant=td)
            assert got == pytest.approx(ref, abs=1e-8), (vs, i0, cmd, td, dt)
    # a supply that cannot hold the command (3 V / 4 Ohm < 1 A): it tends to V_s/R
    assert c.driven_current(0.0, 1.0, 10.0, supply_voltage=3.0) == pytest.approx(0.75, rel=1e-9)


def test_the_circuit_inductance_and_a_drive_through_it():
    from dataclasses import replace

    from inerter.coil import Coil
    from inerter.controllers import CoilDrive

    L = PROTOTYPE.circuit_inductance(relative_permeability=5.0)
    mu0 = 4e-7 * np.pi
    area = np.pi * 0.5 * (PROTOTYPE.flywheel_radius + PROTOTYPE.housing_radius) \
        * PROTOTYPE.flywheel_length
    assert L == pytest.approx(mu0 * 5.0 * 400 ** 2 * area / 2e-3, rel=1e-12)
    assert PROTOTYPE.circuit_inductance(2.0) == pytest.approx(0.4 * L, rel=1e-12)
    s = PROTOTYPE.summary()
    assert s["circuit_time_constant_s"] == pytest.approx(L / 4.0)
    coil = Coil(turns=400, resistance=4.0, inductance=L, gap_path_length=2e-3, max_current=1.0)
    dev = replace(PROTOTYPE, coil=coil)
    lag, fast = CoilDrive(dev, supply_voltage=None), CoilDrive(dev, supply_voltage=48.0)
    i_lag = i_fast = 0.0
    for _ in range(50):  # 50 ms of a full command
        *_, i_lag = lag.step(1e9, 1e-3, i_lag)
        *_, i_fast = fast.step(1e9, 1e-3, i_fast)
    # L/R = 0.54 s: the plain lag reaches 9 %; a 48-V driver forces it at V_s/L
    assert i_lag == pytest.approx(1 - np.exp(-0.05 / (L / 4.0)), rel=1e-9)
    assert i_fast > 0.9 > 3 * i_lag


@pytest.mark.parametrize("basis", ["plateau", "ideal", "eq7"])
def test_calibration_reaches_its_target_by_its_basis(basis):
    from inerter.systems import RigSetup, SAIModel, calibrate_device, run_rig

    dev, info = calibrate_device(PROTOTYPE, basis, target_force=4000.0)
    assert info["measure_N"] == pytest.approx(4000.0, abs=0.5)
    if basis == "plateau":
        assert dev.friction + dev.field_force(1.0) == pytest.approx(4000.0, abs=0.5)
    else:  # the rig run it names, rebuilt here, peaks at the target
        model = "ideal" if basis == "ideal" else "nonlinear"
        r = run_rig(RigSetup(sai=SAIModel.from_device(dev, current=1.0, model=model)),
                    duration=4.0)
        assert np.max(np.abs(r.force[r.steady(1)])) == pytest.approx(4000.0, abs=0.5)
    # eq. 7's ringing: it needs the smallest field force for the same peak
    if basis == "eq7":
        assert info["field_force_N"] < 0.6 * PROTOTYPE.field_force(1.0)


def test_calibration_refuses_a_target_out_of_reach(tmp_path):
    import subprocess
    import sys

    from inerter.systems import calibrate_device

    with pytest.raises(InerterValueError, match="no effective area ratio"):
        calibrate_device(PROTOTYPE, "eq7", target_force=1e5)
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "design", "--calibrate", "eq7",
                        "--target-force", "1e5"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 2 and "no effective area ratio" in p.stderr
    p = subprocess.run([sys.executable, "-m", "inerter.cli", "design", "--calibrate", "eq7"],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0 and "Calibration (eq7): 4000 N" in p.stdout
