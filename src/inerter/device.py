"""The semi-active MR inerter (SAI): geometry -> inertance, viscous and field force.

The device of Zhong, Bai, Tang and Zhu (Front. Mater. 6:17, 2019): a ball screw of
lead ``p`` turns a steel flywheel of radius ``R1`` and length ``L_d`` inside a
housing of inner radius ``R2``; the annular gap ``s_d = R2 - R1`` holds MR fluid in
pure shear, energised by a coil. The paper's ideal model (eqs. 1-6):

- (1) inertance ``b = J (2 pi / p)^2``;
- (4) controllable force ``F_MR = (2 pi / p) (T_vis + T_MR)``;
- (5a) viscous torque ``T_vis = 4 pi^2 L_d eta R1^3 n_d / s_d``, ``n_d = v / p``
  the flywheel speed in rev/s for a relative velocity ``v``, so
  ``F_vis = c_vis v`` with ``c_vis = 8 pi^3 L_d eta R1^3 / (s_d p^2)``;
- (5b) field torque ``T_MR = pi (R1^2 + R2^2) L_d tau_y xi delta / 2``;
- (6) with friction ``F = F_b + F_MR + f``.

The chain current -> field -> yield stress -> torque -> force is explicit:
``coil.field(I)`` gives ``H``, ``fluid.yield_stress(H)`` gives ``tau_y``, eq. 5b
gives ``T_MR`` and ``(2 pi / p) T_MR`` the field force. Each link is replaceable
(``dataclasses.replace(PROTOTYPE, fluid=..., coil=...)``).

Classes
-------
SAIDevice
    Parameters of the device and its derived figures.

Constants
---------
PROTOTYPE_COIL
    The prototype's coil (400 turns, 4 Ohm, 2.16 H from its magnetic circuit, 2 mm of
    gap path, 1 A).
PROTOTYPE
    ``SAIDevice()``, the paper's prototype (see :class:`SAIDevice` for the check
    of its figures against the paper's).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from inerter._errors import InerterTypeError, InerterValueError
from inerter.coil import Coil
from inerter.fluid import MRF_132DG, MRFluid

from ._checks import fmt as _fmt, real as _real, result as _result

__all__ = ["SAIDevice", "PROTOTYPE", "PROTOTYPE_COIL", "gap_inductance"]

#: The relative permeability of MRF-132DG at low field, for the coil's inductance.
FLUID_RELATIVE_PERMEABILITY = 5.0


def gap_inductance(turns: float, gap_path_length: float, flywheel_radius: float,
                   housing_radius: float, flywheel_length: float,
                   relative_permeability: float = FLUID_RELATIVE_PERMEABILITY) -> float:
    """Inductance [H] of a coil whose flux crosses the annular fluid gap twice.

    The ideal circuit of :meth:`inerter.coil.Coil.field` (all of ``N I`` across the
    gaps): in and out, each crossing over half the flywheel's length, so each has the
    area ``A = π (R1 + R2)/2 · L_d``; the reluctance is ``l_g / (μ0 μ_f A)`` and
    ``L = μ0 μ_f N² A / l_g``.

    >>> round(gap_inductance(400, 2e-3, 0.045, 0.046, 0.030), 3)
    2.156
    """
    area = math.pi * 0.5 * (flywheel_radius + housing_radius) * flywheel_length
    return 4e-7 * math.pi * relative_permeability * turns**2 * area / gap_path_length


#: The prototype's geometry [m], kg/m^3: the defaults of :class:`SAIDevice`, here once so
#: that the coil's inductance and the extra inertia are derived from the same values
_R1, _R2, _LD, _RHO, _LEAD = 0.045, 0.046, 0.030, 7850.0, 0.010

PROTOTYPE_COIL = Coil(
    turns=400, resistance=4.0, gap_path_length=2 * 0.001, max_current=1.0,
    inductance=gap_inductance(400, 2 * 0.001, _R1, _R2, _LD),
)
"""The prototype's coil: ``H(1 A) = 400 * 1 / 0.002 = 2e5 A/m``; its inductance is its
magnetic circuit's (:func:`gap_inductance`, 2.16 H with the fluid's μ_r = 5), so
``L/R = 0.54 s``: a current-mode driver with voltage headroom
(:class:`~inerter.controllers.CoilDrive`) is what makes it fast."""

_TARGET_INERTANCE = 600.0  # kg, the paper's inherent inertance at 0 A


def _disc_inertia(radius: float, length: float, density: float) -> float:
    """Moment of inertia of a solid disc, ``rho pi L R^4 / 2`` [kg m^2]."""
    return 0.5 * density * math.pi * length * radius**4


#: Rotating inertia of nut, sleeve and bearing rings that makes b exactly 600 kg
#: for the default flywheel (about 2.9e-6 kg m^2, 0.19 % of J).
_PROTOTYPE_EXTRA_INERTIA = _TARGET_INERTANCE / (2.0 * math.pi / _LEAD) ** 2 - _disc_inertia(
    _R1, _LD, _RHO
)








@dataclass(frozen=True, kw_only=True)
class SAIDevice:
    """Semi-active MR inerter: ball screw, steel flywheel, MR fluid in pure shear.

    All parameters are keyword-only, SI, and checked on construction; change them
    with :func:`dataclasses.replace`.

    Parameters
    ----------
    flywheel_radius : float, default 0.045
        Outer radius of the flywheel ``R1`` [m].
    housing_radius : float, default 0.046
        Inner radius of the housing ``R2`` [m], larger than ``R1``.
    flywheel_length : float, default 0.030
        Axial length of the flywheel ``L_d`` [m] (also the sheared length).
    flywheel_density : float, default 7850.0
        Density of the flywheel [kg/m^3] (steel).
    extra_inertia : float, default 2.904e-6
        Rotating inertia of nut, sleeve and bearing rings [kg m^2], non-negative;
        the default makes ``b = 600 kg`` exactly for the default geometry.
    lead : float, default 0.010
        Lead ``p`` of the ball screw [m per revolution].
    effective_area_ratio : float, default 0.8
        Ratio ``xi`` of effective to ideal sheared area (eq. 5b), in (0, 1].
    leakage_coefficient : float, default 0.9
        Magnetic-leakage correction ``delta`` (eq. 5b), in (0, 1].
    friction : float, default 310.0
        Inherent friction ``f`` of screw and bearings [N], non-negative.
    screw_stiffness : float, default 5.5e6
        Axial stiffness of the ball screw ``k_s`` [N/m], positive.
    screw_damping : float, default 7000.0
        Damping of the ball screw ``c_s`` [N s/m], non-negative.
    fluid : MRFluid, default MRF_132DG
        The MR fluid (``tau_y(H)`` and off-state viscosity ``eta``).
    coil : Coil, default PROTOTYPE_COIL
        The coil and magnetic circuit (``H = N I / l_g``, lag ``L/R``).

    Notes
    -----
    Assumptions: ideal magnetic circuit (coil), Carlson's fit for the fluid
    (default), Bingham plastic in pure shear, Newtonian thin-gap Couette flow for
    the off-state torque (eq. 5a; the exact cylindrical Couette torque is larger by
    ``2 R2^2 / (R1 (R1 + R2))``, 3.4 % for the prototype), the paper's eq. 5b for
    the field torque as published. Eq. 5b equals ``xi delta / 2`` times the ideal
    yield torque ``2 pi Rm^2 L_d tau_y`` of a cylinder of mean-square radius
    ``Rm^2 = (R1^2 + R2^2) / 2``; the factor 1/2 is the paper's.

    The paper gives no geometry, coil or fluid data; the defaults are a documented
    choice whose derived figures match the paper's. Check of :data:`PROTOTYPE`:

    - ``J = 1.5169e-3 (disc) + 2.9e-6 (extra) = 1.5198e-3 kg m^2``,
      ``b = J (2 pi / 0.01)^2 = 600 kg`` (paper: 600 kg at 0 A);
    - ``s_d = 1 mm``, ``c_vis = 759.5 N s/m``;
    - ``H(1 A) = 2e5 A/m``, ``tau_y = 40.81 kPa``, ``F_field(1 A) = 3603 N``;
    - at 1 Hz, 20 mm the peak velocity is ``0.1257 m/s``, so
      ``f + F_field(1 A) + c_vis v = 310 + 3603 + 95 = 4008 N``, 0.2 % above the
      paper's upper force bound of about 4 kN (criterion: within 3 %);
    - ringing ``sqrt(k_s / b) = 95.7 rad/s`` (15.2 Hz); coil ``L = 2.16 H`` from its
      magnetic circuit, ``L/R = 0.54 s`` (0 to 1 A in 0.1 s through a 24-V driver).

    Raises
    ------
    InerterValueError
        If a parameter is out of its domain (the message names it and its value).
    InerterTypeError
        If ``fluid`` is not an :class:`~inerter.fluid.MRFluid` or ``coil`` not a
        :class:`~inerter.coil.Coil`.

    Examples
    --------
    >>> from inerter.device import PROTOTYPE
    >>> PROTOTYPE.inertance
    600.0
    >>> round(PROTOTYPE.field_force(1.0))
    3603
    >>> import dataclasses
    >>> dataclasses.replace(PROTOTYPE, housing_radius=0.044)
    Traceback (most recent call last):
    ...
    inerter._errors.InerterValueError: `housing_radius` must exceed `flywheel_radius` (0.045), got 0.044.
    """

    flywheel_radius: float = _R1
    housing_radius: float = _R2
    flywheel_length: float = _LD
    flywheel_density: float = _RHO
    extra_inertia: float = _PROTOTYPE_EXTRA_INERTIA
    lead: float = _LEAD
    effective_area_ratio: float = 0.8
    leakage_coefficient: float = 0.9
    friction: float = 310.0
    screw_stiffness: float = 5.5e6
    screw_damping: float = 7000.0
    fluid: MRFluid = MRF_132DG
    coil: Coil = PROTOTYPE_COIL

    def __post_init__(self) -> None:
        for name in (
            "flywheel_radius",
            "housing_radius",
            "flywheel_length",
            "flywheel_density",
            "lead",
            "screw_stiffness",
        ):
            value = _real(name, getattr(self, name))
            if not value > 0.0:
                raise InerterValueError(
                    f"`{name}` must be positive, got {_fmt(getattr(self, name))}."
                )
            object.__setattr__(self, name, value)
        for name in ("extra_inertia", "friction", "screw_damping"):
            value = _real(name, getattr(self, name))
            if not value >= 0.0:
                raise InerterValueError(
                    f"`{name}` must be non-negative, got {_fmt(getattr(self, name))}."
                )
            object.__setattr__(self, name, value)
        for name in ("effective_area_ratio", "leakage_coefficient"):
            value = _real(name, getattr(self, name))
            if not 0.0 < value <= 1.0:
                raise InerterValueError(
                    f"`{name}` must be in (0, 1], got {_fmt(getattr(self, name))}."
                )
            object.__setattr__(self, name, value)
        if not self.housing_radius > self.flywheel_radius:
            raise InerterValueError(
                f"`housing_radius` must exceed `flywheel_radius` ({self.flywheel_radius!r}),"
                f" got {self.housing_radius!r}."
            )
        if not isinstance(self.fluid, MRFluid):
            raise InerterTypeError(
                f"`fluid` must be an inerter.fluid.MRFluid, got {type(self.fluid).__name__}."
            )
        if not isinstance(self.coil, Coil):
            raise InerterTypeError(
                f"`coil` must be an inerter.coil.Coil, got {type(self.coil).__name__}."
            )

    # --- geometry and inertia -----------------------------------------------------
    @property
    def gap(self) -> float:
        """Width of the annular fluid gap, ``s_d = R2 - R1`` [m].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.gap, 6)
        0.001
        """
        return self.housing_radius - self.flywheel_radius

    @property
    def transmission_ratio(self) -> float:
        """Ball-screw ratio ``2 pi / p`` [rad/m]: flywheel angle per unit stroke.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.transmission_ratio, 3)
        628.319
        """
        return 2.0 * math.pi / self.lead

    @property
    def flywheel_inertia(self) -> float:
        """Moment of inertia of the solid flywheel, ``rho pi L_d R1^4 / 2`` [kg m^2].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.flywheel_inertia * 1e3, 4)
        1.5169
        """
        return _disc_inertia(self.flywheel_radius, self.flywheel_length, self.flywheel_density)

    @property
    def moment_of_inertia(self) -> float:
        """Total rotating inertia ``J`` = flywheel + ``extra_inertia`` [kg m^2].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.moment_of_inertia * 1e3, 4)
        1.5198
        """
        return self.flywheel_inertia + self.extra_inertia

    @property
    def inertance(self) -> float:
        """Inherent inertance ``b = J (2 pi / p)^2`` (eq. 1) [kg].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> PROTOTYPE.inertance
        600.0
        """
        return self.moment_of_inertia * self.transmission_ratio**2

    # --- viscous (field-off) part ---------------------------------------------------
    @property
    def viscous_coefficient(self) -> float:
        """Linear viscous coefficient ``c_vis = 8 pi^3 L_d eta R1^3 / (s_d p^2)`` [N s/m].

        From eq. 5a with ``n_d = v / p``: ``F_vis = (2 pi / p) T_vis = c_vis v``.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.viscous_coefficient, 1)
        759.5
        """
        return (
            8.0
            * math.pi**3
            * self.flywheel_length
            * self.fluid.viscosity
            * self.flywheel_radius**3
            / (self.gap * self.lead**2)
        )

    def viscous_torque(self, velocity: ArrayLike) -> float | NDArray[np.float64]:
        """Off-state viscous torque on the flywheel (eq. 5a) [N m], signed.

        ``T_vis = 4 pi^2 L_d eta R1^3 n_d / s_d`` with ``n_d = v / p`` [rev/s].

        Parameters
        ----------
        velocity : array_like
            Relative velocity of the two ends ``v = x1' - x2'`` [m/s].

        Returns
        -------
        float or ndarray
            Torque [N m], with the sign of ``velocity``.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.viscous_torque(0.1), 4)
        0.1209
        """
        v = np.asarray(velocity, dtype=float)
        n_d = v / self.lead
        return _result(
            4.0
            * math.pi**2
            * self.flywheel_length
            * self.fluid.viscosity
            * self.flywheel_radius**3
            * n_d
            / self.gap
        )

    def viscous_force(self, velocity: ArrayLike) -> float | NDArray[np.float64]:
        """Off-state viscous force ``(2 pi / p) T_vis = c_vis v`` [N], signed.

        Parameters
        ----------
        velocity : array_like
            Relative velocity [m/s].

        Returns
        -------
        float or ndarray
            Force [N], with the sign of ``velocity``.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.viscous_force(-0.1), 2)
        -75.95
        """
        v = np.asarray(velocity, dtype=float)
        return _result(self.viscous_coefficient * v)

    # --- field-dependent part -----------------------------------------------------
    @property
    def _force_per_yield_stress(self) -> float:
        """``(2 pi / p) pi (R1^2 + R2^2) L_d xi delta / 2`` [N/Pa]."""
        return (
            self.transmission_ratio
            * math.pi
            * (self.flywheel_radius**2 + self.housing_radius**2)
            * self.flywheel_length
            * self.effective_area_ratio
            * self.leakage_coefficient
            / 2.0
        )

    def field_torque(self, current: ArrayLike) -> float | NDArray[np.float64]:
        """Field-dependent torque ``T_MR = pi (R1^2 + R2^2) L_d tau_y xi delta / 2`` (eq. 5b).

        ``tau_y = fluid.yield_stress(coil.field(I))``.

        Parameters
        ----------
        current : array_like
            Coil current ``I`` [A] (its sign is irrelevant).

        Returns
        -------
        float or ndarray
            Torque magnitude [N m].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.field_torque(1.0), 3)
        5.734
        """
        tau_y = np.asarray(self.fluid.yield_stress(self.coil.field(current)), dtype=float)
        return _result(self._force_per_yield_stress / self.transmission_ratio * tau_y)

    def field_force(self, current: ArrayLike) -> float | NDArray[np.float64]:
        """Field-dependent force ``(2 pi / p) T_MR`` [N], a magnitude.

        The current limit is not applied here (see :meth:`current_for_force`).

        Parameters
        ----------
        current : array_like
            Coil current ``I`` [A].

        Returns
        -------
        float or ndarray
            Force magnitude [N], a float for scalar input.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> [round(F) for F in PROTOTYPE.field_force([0.0, 0.5, 1.0])]
        [0, 2367, 3603]
        """
        tau_y = np.asarray(self.fluid.yield_stress(self.coil.field(current)), dtype=float)
        return _result(self._force_per_yield_stress * tau_y)

    @property
    def max_field_force(self) -> float:
        """Field force at the coil's current limit [N].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.max_field_force)
        3603
        """
        return float(self.field_force(self.coil.max_current))

    def controllable_force(
        self, current: ArrayLike, velocity: ArrayLike
    ) -> float | NDArray[np.float64]:
        """Magnitude of the controllable force (eq. 4) [N].

        ``F_MR = (2 pi / p) (|T_vis(v)| + T_MR(I)) = c_vis |v| + F_field(I)``. It
        opposes the relative velocity: the signed force is ``F_MR sign(v)``.
        Arguments broadcast against each other. Friction ``f`` is not included.

        Parameters
        ----------
        current : array_like
            Coil current ``I`` [A].
        velocity : array_like
            Relative velocity ``v`` [m/s]; only its magnitude is used.

        Returns
        -------
        float or ndarray
            Force magnitude [N].

        Examples
        --------
        >>> import math
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.controllable_force(1.0, 2 * math.pi * 0.02))
        3698
        """
        f_field = np.asarray(self.field_force(current), dtype=float)
        v = np.abs(np.asarray(velocity, dtype=float))
        return _result(f_field + self.viscous_coefficient * v)

    def current_for_force(
        self, force: ArrayLike, *, clip: bool = False
    ) -> float | NDArray[np.float64]:
        """Current whose field force is ``force`` (inverse of :meth:`field_force`).

        The fluid's curve is inverted (in closed form for Carlson's fit, by root
        finding otherwise) and the field converted back to current. Forces at or
        below ``field_force(0)`` (0 unless the fluid has a residual yield stress)
        give 0 A.

        Parameters
        ----------
        force : array_like
            Wanted field force [N], in ``[0, max_field_force]``.
        clip : bool, default False
            Clip forces outside ``[0, max_field_force]`` to the range instead of
            raising.

        Returns
        -------
        float or ndarray
            Current [A] in ``[0, coil.max_current]``.

        Raises
        ------
        InerterValueError
            If a force is not finite, or outside the range and ``clip`` is false.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.current_for_force(PROTOTYPE.field_force(0.4)), 12)
        0.4
        >>> PROTOTYPE.current_for_force([-10.0, 1e5], clip=True).tolist()
        [0.0, 1.0]
        """
        F = np.asarray(force, dtype=float)
        if not np.all(np.isfinite(F)):
            raise InerterValueError(f"`force` must be finite, got {force!r}.")
        f_max = self.max_field_force
        if clip:
            F = np.clip(F, 0.0, f_max)
        else:
            outside = (F < 0.0) | (F > f_max)
            if np.any(outside):
                bad = float(F[outside].flat[0])
                raise InerterValueError(
                    f"`force` must be in [0, {f_max!r}] N (the field force at"
                    f" `max_current`), got {bad!r}."
                )
        h_max = self.coil.max_field
        tau_hi = float(self.fluid.yield_stress(h_max))
        tau = np.minimum(F / self._force_per_yield_stress, tau_hi)
        h = np.asarray(self.fluid.field_for_yield_stress(tau, field_max=h_max), dtype=float)
        current = np.asarray(self.coil.current_for_field(h), dtype=float)
        return _result(np.clip(current, 0.0, self.coil.max_current))

    # --- linear parts and reporting -----------------------------------------------
    @property
    def ringing_frequency(self) -> float:
        """Frequency of the screw's elasticity with the inertance, ``sqrt(k_s/b)/2 pi`` [Hz].

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> round(PROTOTYPE.ringing_frequency, 2)
        15.24
        """
        return math.sqrt(self.screw_stiffness / self.inertance) / (2.0 * math.pi)

    def circuit_inductance(self, relative_permeability: float = FLUID_RELATIVE_PERMEABILITY
                           ) -> float:
        """The coil's inductance [H] implied by its own magnetic circuit
        (:func:`gap_inductance` of this geometry and coil).  ``relative_permeability``
        is the fluid's (MRF-132DG about 5 at low field).  The prototype's coil is built
        with this value; a coil given another ``inductance`` (a measured one) keeps it.

        >>> round(PROTOTYPE.circuit_inductance(), 2), round(PROTOTYPE.circuit_inductance(1.0), 3)
        (2.16, 0.431)
        """
        mu = _real("relative_permeability", relative_permeability)
        if not mu > 0:
            raise InerterValueError(f"`relative_permeability` must be > 0, got {mu!r}.")
        return gap_inductance(self.coil.turns, self.coil.gap_path_length, self.flywheel_radius,
                              self.housing_radius, self.flywheel_length, mu)

    def summary(
        self, *, frequency: float = 1.0, amplitude: float = 0.020
    ) -> dict[str, Any]:
        """Derived design figures, as a dict of plain floats and tuples.

        The reference operating point is a sine of ``frequency`` and ``amplitude``
        (default 1 Hz, 20 mm, the paper's Fig. 6), whose peak velocity is
        ``2 pi frequency amplitude``; the field figures are at 0, 1/4, 1/2, 3/4 and
        all of ``coil.max_current``.

        Parameters
        ----------
        frequency : float, default 1.0
            Reference frequency [Hz], positive.
        amplitude : float, default 0.020
            Reference displacement amplitude [m], positive.

        Returns
        -------
        dict
            Keys (units in the name): ``inertance_kg``, ``moment_of_inertia_kg_m2``,
            ``flywheel_inertia_kg_m2``, ``extra_inertia_kg_m2``, ``gap_m``,
            ``viscous_coefficient_Ns_per_m``, ``friction_N``, ``currents_A``,
            ``field_A_per_m``, ``yield_stress_Pa``, ``field_force_N`` (tuples, one
            entry per current), ``max_field_force_N``,
            ``reference_frequency_Hz``, ``reference_amplitude_m``,
            ``reference_velocity_m_per_s``, ``viscous_force_N``,
            ``viscous_torque_Nm``, ``field_torque_Nm`` (at the current limit),
            ``viscous_torque_share`` (``T_vis / (T_vis + T_MR)``),
            ``controllable_force_N`` and ``total_force_N`` (``+ f``) at the
            current limit and reference velocity, ``ringing_frequency_Hz``,
            ``coil_time_constant_s``, ``circuit_inductance_H`` and
            ``circuit_time_constant_s`` (:meth:`circuit_inductance`).

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> s = PROTOTYPE.summary()
        >>> s["inertance_kg"], round(s["total_force_N"])
        (600.0, 4008)
        """
        freq = _real("frequency", frequency)
        amp = _real("amplitude", amplitude)
        if not freq > 0.0:
            raise InerterValueError(f"`frequency` must be positive, got {_fmt(frequency)}.")
        if not amp > 0.0:
            raise InerterValueError(f"`amplitude` must be positive, got {_fmt(amplitude)}.")
        i_max = self.coil.max_current
        currents = tuple(i_max * k / 4.0 for k in range(5))
        v_ref = 2.0 * math.pi * freq * amp
        t_vis = float(self.viscous_torque(v_ref))
        t_mr = float(self.field_torque(i_max))
        f_ctrl = float(self.controllable_force(i_max, v_ref))
        return {
            "inertance_kg": self.inertance,
            "moment_of_inertia_kg_m2": self.moment_of_inertia,
            "flywheel_inertia_kg_m2": self.flywheel_inertia,
            "extra_inertia_kg_m2": self.extra_inertia,
            "gap_m": self.gap,
            "viscous_coefficient_Ns_per_m": self.viscous_coefficient,
            "friction_N": self.friction,
            "currents_A": currents,
            "field_A_per_m": tuple(float(self.coil.field(i)) for i in currents),
            "yield_stress_Pa": tuple(
                float(self.fluid.yield_stress(self.coil.field(i))) for i in currents
            ),
            "field_force_N": tuple(float(self.field_force(i)) for i in currents),
            "max_field_force_N": self.max_field_force,
            "reference_frequency_Hz": freq,
            "reference_amplitude_m": amp,
            "reference_velocity_m_per_s": v_ref,
            "viscous_force_N": float(self.viscous_force(v_ref)),
            "viscous_torque_Nm": t_vis,
            "field_torque_Nm": t_mr,
            "viscous_torque_share": t_vis / (t_vis + t_mr),
            "controllable_force_N": f_ctrl,
            "total_force_N": self.friction + f_ctrl,
            "ringing_frequency_Hz": self.ringing_frequency,
            "coil_time_constant_s": self.coil.time_constant,
            "circuit_inductance_H": self.circuit_inductance(),
            "circuit_time_constant_s": self.circuit_inductance() / self.coil.resistance,
        }

    def summary_text(self, *, frequency: float = 1.0, amplitude: float = 0.020) -> str:
        """Human-readable multi-line design summary, with the model's assumptions.

        Parameters
        ----------
        frequency : float, default 1.0
            Reference frequency [Hz].
        amplitude : float, default 0.020
            Reference displacement amplitude [m].

        Returns
        -------
        str
            The summary, one figure per line.

        Examples
        --------
        >>> from inerter.device import PROTOTYPE
        >>> text = PROTOTYPE.summary_text()
        >>> print(text.splitlines()[0])
        Semi-active MR inerter (ball screw, flywheel in MR fluid, pure shear)
        >>> "inertance b" in text and "Assumptions" in text
        True
        """
        s = self.summary(frequency=frequency, amplitude=amplitude)
        fl = self.fluid
        coil = self.coil
        lines = [
            "Semi-active MR inerter (ball screw, flywheel in MR fluid, pure shear)",
            "Geometry",
            f"  flywheel R1 = {self.flywheel_radius * 1e3:.3f} mm,"
            f" L_d = {self.flywheel_length * 1e3:.3f} mm,"
            f" density = {self.flywheel_density:.0f} kg/m^3",
            f"  housing R2 = {self.housing_radius * 1e3:.3f} mm,"
            f" gap s_d = {s['gap_m'] * 1e3:.3f} mm, lead p = {self.lead * 1e3:.3f} mm",
            "Inertia",
            f"  J = {s['moment_of_inertia_kg_m2']:.6e} kg m^2"
            f" (flywheel {s['flywheel_inertia_kg_m2']:.6e} + extra"
            f" {s['extra_inertia_kg_m2']:.3e})",
            f"  inertance b = J (2 pi/p)^2 = {s['inertance_kg']:.2f} kg",
            "Fluid",
            f"  {fl.name}: eta = {fl.viscosity:.4g} Pa s",
            "Coil",
            f"  N = {coil.turns:g}, R = {coil.resistance:g} Ohm, L = {coil.inductance:.3g} H,"
            f" l_g = {coil.gap_path_length * 1e3:g} mm, I_max = {coil.max_current:g} A,"
            f" L/R = {s['coil_time_constant_s'] * 1e3:.1f} ms",
            f"  its magnetic circuit implies L = {s['circuit_inductance_H']:.3g} H"
            f" (fluid mu_r = 5), L/R = {s['circuit_time_constant_s'] * 1e3:.1f} ms",
            "Forces",
            f"  friction f = {self.friction:.1f} N",
            f"  viscous coefficient c_vis = {s['viscous_coefficient_Ns_per_m']:.1f} N s/m",
            "  I [A]    H [kA/m]   tau_y [kPa]   F_field [N]",
        ]
        for i, h, t, f in zip(
            s["currents_A"], s["field_A_per_m"], s["yield_stress_Pa"], s["field_force_N"]
        ):
            lines.append(f"  {i:5.3f}   {h / 1e3:8.1f}   {t / 1e3:11.2f}   {f:11.1f}")
        lines += [
            f"  at {s['reference_frequency_Hz']:g} Hz, {s['reference_amplitude_m'] * 1e3:g} mm"
            f" (peak v = {s['reference_velocity_m_per_s']:.4f} m/s) and"
            f" {coil.max_current:g} A:",
            f"    T_vis = {s['viscous_torque_Nm']:.4f} N m, T_MR = {s['field_torque_Nm']:.4f} N m"
            f" (viscous share {100 * s['viscous_torque_share']:.1f} %)",
            f"    F_vis = {s['viscous_force_N']:.1f} N, F_MR = {s['controllable_force_N']:.1f} N,"
            f" f + F_MR = {s['total_force_N']:.1f} N",
            "Screw",
            f"  k_s = {self.screw_stiffness:.4g} N/m, c_s = {self.screw_damping:.4g} N s/m,"
            f" ringing sqrt(k_s/b)/2pi = {s['ringing_frequency_Hz']:.2f} Hz",
            "Assumptions",
            "  - ideal magnetic circuit: H = N I / l_g, all MMF across the fluid gaps;"
            " saturation from the fluid curve",
            f"  - fluid yield stress tau_y(H) from {fl.name}",
            "  - Bingham plastic in pure shear; thin-gap Couette flow for the"
            " off-state torque (eq. 5a)",
            f"  - field torque by the paper's eq. 5b with xi = {self.effective_area_ratio:g},"
            f" delta = {self.leakage_coefficient:g}",
            "  - F_MR opposes the relative velocity; friction f is Coulomb",
        ]
        return "\n".join(lines)


PROTOTYPE = SAIDevice()
"""The paper's prototype, ``SAIDevice()``: b = 600 kg, f = 310 N, f + F_MR(1 A) = 4.0 kN."""
