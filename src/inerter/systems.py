"""Ready-made networks: the SAI as a sub-network, and the paper's test rig.

The SAI (paper Fig. 7) between its ends ``a`` (driven) and ``b``::

    a ──┬── inerter b ──────┬── m ──┬── spring k_s ──┬── b
        ├── friction f+F_MR ┤       └── damper c_s ──┘
        └── damper c_vis ───┘

``friction`` is one Coulomb element whose bound is the inherent friction plus the
field-dependent MR force (they act on the same relative velocity, so they stick and
slip together); ``c_vis`` is the off-state viscous part of the MR force (eq. 5a), zero
when an MR force is given directly as the paper's eq. 7 does.  The ideal model (eq. 6)
is the same without the screw: everything straight from ``a`` to ``b``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ._errors import InerterValueError
from .controllers import DEFAULT_SUPPLY_VOLTAGE
from .device import PROTOTYPE, SAIDevice
from .engine.core import SimulationResult, simulate
from .excitation import Sine
from .network import GROUND, Network

__all__ = ["MODELS", "SAIModel", "sai_network", "RigSetup", "RigResult", "rig_network", "run_rig",
           "calibrate_device", "CALIBRATIONS",
           "TrackSetup", "TrackResult", "track_network", "run_track", "IsolatorSetup",
           "IsolatorResult", "isolator_network", "run_isolator"]

MODELS = ("nonlinear", "ideal")
#: the laws of the SAI's MR force (:class:`SAIModel` ``mr``)
MR_LAWS = ("coulomb", "dahl", "lugre", "bouc-wen")


def _coulomb_shares(result: SimulationResult, friction: float):
    """MR and inherent-friction parts of the SAI's Coulomb element ``sai.friction``.

    Its bound is ``f + F_MR`` (possibly changed by a controller); both parts act on the
    same relative velocity, so its force is split in proportion to the bound history
    (while sticking the split is static and this is the convention)."""
    bound = result.bounds[:, result.friction.index("sai.friction")]
    phi = result.forces["sai.friction"]
    mr = np.where(bound > 0, (bound - friction) / np.where(bound > 0, bound, 1.0), 0.0)
    return mr * phi, phi - mr * phi


def _pos(name, value, allow_zero=True):
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InerterValueError(f"`{name}` must be a number, got {value!r}.") from None
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        need = ">= 0" if allow_zero else "> 0"
        raise InerterValueError(f"`{name}` must be finite and {need}, got {value!r}.")
    return value


@dataclass(frozen=True)
class SAIModel:
    """Lumped parameters of the SAI as a network element.

    Parameters
    ----------
    inertance : float
        b [kg].
    friction : float
        Inherent Coulomb friction f [N].
    mr_force : float
        Field-dependent MR force bound F_MR [N] (eq. 5b through eq. 4).
    viscous : float
        Off-state viscous coefficient c_vis [N·s/m] (eq. 5a through eq. 4).
    screw_stiffness, screw_damping : float
        k_s [N/m] and c_s [N·s/m] of the ball screw (nonlinear model only).
    model : {"nonlinear", "ideal"}
        Eq. 7 (with the screw's compliance) or eq. 6.
    mr : {"coulomb", "dahl", "lugre", "bouc-wen"}
        The MR force's law.  ``"coulomb"`` (eq. 7): rigid stick, one Coulomb element of
        bound f + F_MR.  The others give the MR part a pre-yield (pre-sliding) compliance
        of stiffness ``pre_sliding_stiffness`` that saturates at F_MR (the inherent
        friction f stays a Coulomb element): ``"dahl"`` (``fd = F_MR``,
        ``σ = k_pre / F_MR``), ``"lugre"`` (``fc = F_MR``, static level ``stribeck`` ×
        F_MR, Stribeck velocity ``stribeck_velocity``, ``σ0 = k_pre``) and
        ``"bouc-wen"`` (``α = k_pre``, ``A = 1``, ``β = γ = k_pre² / (2 F_MR²)``, so that
        ``α z`` saturates at F_MR).  They are what the paper's measured loops show at
        reversal (hysteresis instead of a vertical jump) and why the ideal model
        over-predicts the force; they run on the Runge-Kutta solver.
    backlash : float
        Play g [m] in the screw and fixtures (0: none; nonlinear model only): the screw's
        k_s and c_s engage only beyond ``|Δ| ≥ g/2`` (a :class:`~inerter.network.Backlash`
        between the nut and the fixed end), so the force is lost over the gap at each
        reversal.
    pre_sliding_stiffness : float
        k_pre [N/m] of the non-Coulomb MR laws (default 2e6: a pre-yield deflection of
        1.8 mm at the prototype's 3.6 kN; an assumption to be identified for a device).
    stribeck, stribeck_velocity : float
        LuGre's static-to-Coulomb ratio fs/fc (default 1.2) and Stribeck velocity vs
        [m/s] (default 0.01).
    """

    inertance: float = 600.0
    friction: float = 310.0
    mr_force: float = 0.0
    viscous: float = 0.0
    screw_stiffness: float = 5.5e6
    screw_damping: float = 7000.0
    model: str = "nonlinear"
    mr: str = "coulomb"
    backlash: float = 0.0
    pre_sliding_stiffness: float = 2.0e6
    stribeck: float = 1.2
    stribeck_velocity: float = 0.01

    def __post_init__(self):
        for name in ("inertance", "friction", "mr_force", "viscous", "screw_damping",
                     "backlash"):
            _pos(name, getattr(self, name))
        for name in ("screw_stiffness", "pre_sliding_stiffness", "stribeck",
                     "stribeck_velocity"):
            _pos(name, getattr(self, name), allow_zero=False)
        if self.model not in MODELS:
            raise InerterValueError(f"`model` must be one of {MODELS}, got {self.model!r}.")
        if self.mr not in MR_LAWS:
            raise InerterValueError(f"`mr` must be one of {MR_LAWS}, got {self.mr!r}.")
        if self.backlash > 0 and self.model != "nonlinear":
            raise InerterValueError("`backlash` needs the nonlinear model (the gap is in series "
                                    "with the screw's stiffness).")
        if self.model == "nonlinear" and self.inertance <= 0:
            raise InerterValueError(
                "`inertance` must be > 0 for the nonlinear model (it is the only inertia of "
                "the screw's internal node), got 0."
            )

    @classmethod
    def from_device(cls, device: SAIDevice = PROTOTYPE, *, current: float = 0.0,
                    model: str = "nonlinear") -> "SAIModel":
        """The lumped model of a :class:`~inerter.device.SAIDevice` at a constant current [A]."""
        current = _pos("current", current)
        if current > device.coil.max_current:
            raise InerterValueError(
                f"`current` must be <= the coil's max_current {device.coil.max_current} A, "
                f"got {current!r}."
            )
        return cls(
            inertance=device.inertance,
            friction=device.friction,
            mr_force=float(device.field_force(current)),
            viscous=device.viscous_coefficient,
            screw_stiffness=device.screw_stiffness,
            screw_damping=device.screw_damping,
            model=model,
        )

    @property
    def bound(self) -> float:
        """Coulomb bound of the friction element: f + F_MR [N] (f alone when the MR force
        has a law of its own, ``mr != "coulomb"``)."""
        return self.friction + (self.mr_force if self.mr == "coulomb" else 0.0)

    def mr_element(self) -> tuple | None:
        """``(model, params)`` of the MR force's hysteretic element
        (:meth:`~inerter.network.Network.add_hysteretic`), None for ``"coulomb"`` or
        no MR force."""
        F, k = self.mr_force, self.pre_sliding_stiffness
        if self.mr == "coulomb" or F <= 0:
            return None
        if self.mr == "dahl":
            return "dahl", {"fda": F, "sigma": k / F}
        if self.mr == "lugre":
            return "lugre", {"fca": F, "fsa": self.stribeck * F, "vs": self.stribeck_velocity,
                             "sigma0": k}
        return "bouc-wen", {"alpha_a": k, "A": 1.0, "beta": 0.5 * (k / F) ** 2,
                            "gamma": 0.5 * (k / F) ** 2}


def coulomb_sai(sai: SAIModel, what: str) -> SAIModel:
    """``sai``, checked to carry its MR force in the Coulomb bound (what the controllers
    of ``what`` set); the other MR laws are for constant-current runs (the rig)."""
    if sai.mr != "coulomb":
        raise InerterValueError(f"{what} sets the MR force through the Coulomb bound; "
                                f"`mr={sai.mr!r}` is for constant-current runs (the rig).")
    return sai


def sai_network(sai: SAIModel) -> Network:
    """The SAI as a two-terminal sub-network (terminals ``"a"`` and ``"b"``).

    Elements: ``inerter``, ``friction`` (bound :attr:`SAIModel.bound`), ``mr`` (the MR
    force's hysteretic element when ``sai.mr`` is not ``"coulomb"``), ``viscous`` (when
    c_vis > 0), and for the nonlinear model ``screw_k`` and ``screw_c`` from the
    internal node ``m`` to ``b`` (with a backlash, one ``screw`` element: the gap closed
    by k_s and c_s).
    """
    net = Network(terminals=("a", "b"))
    inner = "b"
    if sai.model == "nonlinear":
        net.add_node("m")
        inner = "m"
        if sai.backlash > 0:
            net.add_backlash("screw", "m", "b", sai.backlash, sai.screw_stiffness,
                             sai.screw_damping)
        else:
            net.add_spring("screw_k", "m", "b", sai.screw_stiffness)
            net.add_damper("screw_c", "m", "b", sai.screw_damping)
    if sai.inertance > 0:
        net.add_inerter("inerter", "a", inner, sai.inertance)
    net.add_friction("friction", "a", inner, sai.bound)
    law = sai.mr_element()
    if law is not None:
        net.add_hysteretic("mr", "a", inner, *law)
    if sai.viscous > 0:
        net.add_damper("viscous", "a", inner, sai.viscous)
    return net


@dataclass(frozen=True)
class RigSetup:
    """The paper's test rig (Fig. 3): one end of the SAI driven by a sine, the other fixed.

    Parameters
    ----------
    amplitude : float
        Displacement amplitude of the driven end [m].
    frequency : float
        Excitation frequency [Hz].
    sai : SAIModel
        The device.
    """

    amplitude: float = 0.02
    frequency: float = 1.0
    sai: SAIModel = field(default_factory=lambda: SAIModel.from_device(PROTOTYPE))

    def __post_init__(self):
        _pos("amplitude", self.amplitude, allow_zero=False)
        _pos("frequency", self.frequency, allow_zero=False)

    @property
    def excitation(self) -> Sine:
        return Sine(amplitude=self.amplitude, frequency=self.frequency)


def rig_network(setup: RigSetup, drive=None) -> Network:
    """The rig as a network: node ``x1`` driven, the SAI from ``x1`` to ground.

    ``drive``: the displacement signal of ``x1`` [m] (any
    :class:`~inerter.excitation.Signal`, e.g. a measured record's); default the setup's
    sine."""
    net = Network()
    net.add_node("x1")
    net.insert(sai_network(setup.sai), {"a": "x1", "b": GROUND}, prefix="sai")
    net.prescribe("x1", setup.excitation if drive is None else drive)
    return net


@dataclass(eq=False)
class RigResult:
    """A rig run: the engine result plus the quantities the rig measures."""

    setup: RigSetup
    result: SimulationResult

    @property
    def time(self) -> np.ndarray:
        return self.result.time

    @property
    def displacement(self) -> np.ndarray:
        """Driven-end displacement x1 [m]."""
        return self.result.node("x1")[0]

    @property
    def velocity(self) -> np.ndarray:
        return self.result.node("x1")[1]

    @property
    def acceleration(self) -> np.ndarray:
        return self.result.node("x1")[2]

    @property
    def force(self) -> np.ndarray:
        """Force at the fixed end, the load cell's reading [N]."""
        return self.result.transmitted_force(GROUND)

    @property
    def mr_force(self) -> np.ndarray:
        """Controllable force F_MR [N]: the MR share of the Coulomb element plus the
        viscous part (see :func:`_coulomb_shares`)."""
        out = _coulomb_shares(self.result, self.setup.sai.friction)[0]
        if "sai.mr" in self.result.forces:
            out = out + self.result.forces["sai.mr"]
        if "sai.viscous" in self.result.forces:
            out = out + self.result.forces["sai.viscous"]
        return out

    @property
    def friction_force(self) -> np.ndarray:
        """Inherent friction's share of the Coulomb element [N]."""
        return _coulomb_shares(self.result, self.setup.sai.friction)[1]

    @property
    def mode(self) -> np.ndarray:
        """+1 / −1 slipping, 0 sticking (the Coulomb element between x1 and the nut)."""
        return self.result.mode("sai.friction")

    def steady(self, cycles: int = 1) -> np.ndarray:
        """Boolean mask of the last ``cycles`` full excitation cycles."""
        period = 1.0 / self.setup.frequency
        t = self.time
        return t >= t[-1] - cycles * period - 1e-12

    def to_frame(self):
        """The rig record as a DataFrame with SI units in the column names."""
        import pandas as pd

        data = {
            "time_s": self.time,
            "x1_m": self.displacement,
            "x1_velocity_m_s": self.velocity,
            "x1_acceleration_m_s2": self.acceleration,
            "force_N": self.force,
            "mr_force_N": self.mr_force,
            "friction_force_N": self.friction_force,
            "inerter_force_N": self.result.forces.get("sai.inerter", np.zeros_like(self.time)),
        }
        if "sai.m" in self.result.coords:
            data["x2_m"] = self.result.node("sai.m")[0]
        data["mode"] = self.mode.astype(int)
        return pd.DataFrame(data)


def run_rig(setup: RigSetup | None = None, *, duration: float = 10.0, dt: float = 1e-3,
            substeps: int = 1, drive=None, **kwargs) -> RigResult:
    """Simulate the rig: the setup's sine, or ``drive`` (any displacement
    :class:`~inerter.excitation.Signal` of the driven end [m], e.g. the fitted motion of a
    measured record, ``inerter.identify.fit_kinematics(...).signal``: the setup's
    ``frequency`` then only sets the cycle that ``RigResult.steady`` measures); ``kwargs``
    go to :func:`~inerter.engine.core.simulate`.

    Examples
    --------
    >>> r = run_rig(RigSetup(sai=SAIModel(mr_force=1000.0)), duration=2.0)
    >>> bool(abs(r.force[r.steady()]).max() > 1310.0)
    True
    """
    setup = setup or RigSetup()
    res = simulate(rig_network(setup, drive=drive), duration=duration, dt=dt,
                   substeps=substeps, **kwargs)
    return RigResult(setup, res)


CALIBRATIONS = ("plateau", "ideal", "eq7")


def calibrate_device(device: SAIDevice = PROTOTYPE, basis: str = "eq7", *,
                     target_force: float = 4000.0, current: float | None = None,
                     frequency: float = 1.0, amplitude: float = 0.02) -> tuple:
    """The device with its effective area ratio ξ (eq. 5b) set so that a force measure
    at full current equals ``target_force`` [N] (the paper's "about 0–4 kN"):

    - ``"plateau"``: the Coulomb plateau ``f + F_MR(I)`` (the prototype's ξ = 0.8 puts
      this plateau plus its viscous part at the peak velocity at about 4 kN);
    - ``"ideal"``: the peak of the ideal model (eq. 6) on the rig at ``frequency`` [Hz]
      and ``amplitude`` [m];
    - ``"eq7"``: the peak of eq. 7 on the rig (its ringing included).

    Returns ``(device, info)`` with ``info`` the basis, ξ before and after, F_MR at the
    current before and after, and the measure before and reached.  Raises when no ξ in (0, 1]
    reaches the target.
    """
    from dataclasses import replace

    from scipy.optimize import brentq

    if basis not in CALIBRATIONS:
        raise InerterValueError(f"`basis` must be one of {CALIBRATIONS}, got {basis!r}.")
    _pos("target_force", target_force, allow_zero=False)
    cur = device.coil.max_current if current is None else _pos("current", current)
    xi0 = device.effective_area_ratio

    def measure(xi):
        dev = replace(device, effective_area_ratio=xi)
        if basis == "plateau":
            return dev.friction + float(dev.field_force(cur))
        model = "ideal" if basis == "ideal" else "nonlinear"
        r = run_rig(RigSetup(amplitude=amplitude, frequency=frequency,
                             sai=SAIModel.from_device(dev, current=cur, model=model)),
                    duration=round(4.0 / frequency, 9))
        return float(np.max(np.abs(r.force[r.steady(1)])))

    lo, hi = 1e-3, 1.0
    f_lo, f_hi = measure(lo), measure(hi)
    if not f_lo <= target_force <= f_hi:
        raise InerterValueError(
            f"no effective area ratio in (0, 1] gives {target_force:g} N by the {basis} "
            f"basis (it spans {f_lo:.0f}-{f_hi:.0f} N).")
    xi = brentq(lambda x: measure(x) - target_force, lo, hi, xtol=1e-6)
    out = replace(device, effective_area_ratio=xi)
    return out, {"basis": basis, "target_force_N": float(target_force), "current_A": cur,
                 "effective_area_ratio_before": xi0, "effective_area_ratio": xi,
                 "measure_before_N": measure(xi0),
                 "field_force_before_N": float(device.field_force(cur)),
                 "field_force_N": float(out.field_force(cur)), "measure_N": measure(xi)}


def _device_bound(setup, device: SAIDevice) -> None:
    """Fill a setup's ``f_max`` left None with ``device``'s field force at max current
    (one device chain for the force and the current command)."""
    if setup.f_max is None:
        object.__setattr__(setup, "f_max", device.max_field_force)


# ------------------------------------------------------------------ inertance tracking
@dataclass(frozen=True)
class TrackSetup:
    """Equivalent-inertance control on the rig (paper Figs. 9–12).

    The driven end follows a sine; the controller sets the MR force (directly, or as a
    current through the coil with ``current_drive``) and, with ``compensator``, a
    parallel force element, so that the device force approaches ``b*(t)·Δa``.
    ``compensator`` is False (none), True or ``"ideal"`` (the paper's: a force source),
    ``"dissipative"`` (a semi-active damper: it can only absorb power) or ``"active"``
    (an actuator rated ``compensator_max`` [N] and ``compensator_power_max`` [W]); see
    :class:`~inerter.controllers.InertanceTracking`.

    ``f_max`` [N], the MR force's bound, defaults to ``device``'s field force at its
    coil's ``max_current`` (3603 N for the prototype), so a force command and a current
    command reach the same force; the paper's "about 4 kN" (the report's reproduction)
    is ``f_max=4000``.  With ``current_drive`` the coil is driven by a current loop on
    a ``supply_voltage`` [V] supply (default
    :data:`~inerter.controllers.DEFAULT_SUPPLY_VOLTAGE`; None: the coil's bare L/R lag).
    """

    target: object = None  # controllers.Target; default 3000 kg
    amplitude: float = 0.02
    frequency: float = 1.0
    sai: SAIModel = field(default_factory=lambda: SAIModel(friction=50.0))
    compensator: bool | str = False
    f_max: float | None = None  # default: device.max_field_force
    compensator_max: float = 4000.0
    sample_period: float = 1e-3
    current_drive: bool = False
    device: SAIDevice = PROTOTYPE
    compensator_power_max: float = math.inf
    supply_voltage: float | None = DEFAULT_SUPPLY_VOLTAGE  # the coil driver's [V] (None: L/R)

    def __post_init__(self):
        from .controllers import COMPENSATORS, Target

        _device_bound(self, self.device)
        if self.target is None:
            object.__setattr__(self, "target", Target(3000.0))
        comp = self.compensator
        if comp is True:
            comp = "ideal"
        elif comp is False or comp is None:
            comp = False
        elif comp not in COMPENSATORS:
            raise InerterValueError(f"`compensator` must be False, True or one of "
                                    f"{COMPENSATORS}, got {comp!r}.")
        object.__setattr__(self, "compensator", comp)
        if not self.compensator_power_max > 0:
            raise InerterValueError("`compensator_power_max` must be > 0, got "
                                    f"{self.compensator_power_max!r}.")
        if self.supply_voltage is not None and not (
                math.isfinite(self.supply_voltage) and self.supply_voltage > 0):
            raise InerterValueError("`supply_voltage` must be finite and > 0 (or None: the "
                                    f"coil's bare lag), got {self.supply_voltage!r}.")
        _pos("amplitude", self.amplitude, allow_zero=False)
        if self.amplitude < 1e-6:
            raise InerterValueError(f"`amplitude` must be at least 1 µm, got {self.amplitude!r} m "
                                    "(below it F/Δa is friction over nothing).")
        _pos("frequency", self.frequency, allow_zero=False)
        _pos("f_max", self.f_max)
        _pos("compensator_max", self.compensator_max)
        _pos("sample_period", self.sample_period, allow_zero=False)


@dataclass(eq=False)
class TrackResult:
    """A tracking run: engine result, the controller's log and derived quantities."""

    setup: TrackSetup
    result: SimulationResult
    log: dict

    @property
    def time(self):
        return self.result.time

    @property
    def relative_velocity(self):
        return self.result.node("x1")[1]

    @property
    def relative_acceleration(self):
        return self.result.node("x1")[2]

    @property
    def force(self):
        """Device force at the fixed end, compensator included [N]."""
        return self.result.transmitted_force(GROUND)

    def _sample(self, key):
        """A controller-log quantity held (ZOH) onto the output grid."""
        ts = np.asarray(self.log["time_s"])
        vals = np.asarray(self.log[key], dtype=float)
        idx = np.clip(np.searchsorted(ts, self.time + 1e-12, side="right") - 1, 0, len(ts) - 1)
        return vals[idx]

    @property
    def target(self):
        return self.setup.target(self.time)

    @property
    def mr_force(self):
        """Signed MR share of the Coulomb element (its bound is f + u) [N]."""
        return _coulomb_shares(self.result, self.setup.sai.friction)[0]

    @property
    def compensator_force(self):
        """F_com of eq. 9 (F = F_b + F_MR + f − F_com) [N]; zero without compensator."""
        if "compensator" in self.result.forces:
            return -self.result.forces["compensator"]
        return np.zeros_like(self.time)

    def equivalent_inertance(self):
        from .analysis import equivalent_inertance

        return equivalent_inertance(self.force, self.relative_acceleration)

    def to_frame(self):
        import pandas as pd

        data = {
            "time_s": self.time,
            "target_inertance_kg": self.target,
            "relative_acceleration_m_s2": self.relative_acceleration,
            "relative_velocity_m_s": self.relative_velocity,
            "force_N": self.force,
            "mr_force_N": self.mr_force,
            "compensator_force_N": self.compensator_force,
            "equivalent_inertance_kg": self.equivalent_inertance(),
        }
        if self.setup.current_drive:
            data["current_command_A"] = self._sample("current_command_A")
            data["current_A"] = self._sample("current_A")
        return pd.DataFrame(data)

    def summary(self):
        """Per-cycle table: target, fitted inertance, reachable fraction, energies."""
        import pandas as pd

        from .analysis import cycle_inertance, cycle_slices, energy_split

        f = self.setup.frequency
        t = self.time
        slices = cycle_slices(t, f)
        b_fit = cycle_inertance(t, self.force, self.relative_acceleration, f)
        el = self.result.system.network.elements["sai.friction"]
        w = self.result.relative(el.i, el.j)[1]
        mr = energy_split(t, self.mr_force, w, f)
        fr = energy_split(t, self.result.forces["sai.friction"] - self.mr_force, w, f)
        comp = energy_split(t, -self.compensator_force, self.relative_velocity, f)
        ts = np.asarray(self.log["time_s"])
        need = np.asarray(self.log["mr_need_N"])
        rows = []
        for k, s in enumerate(slices):
            lo, hi = t[s][0], t[s][-1]
            sel = (ts >= lo - 1e-12) & (ts <= hi + 1e-12)
            reach = float(np.mean((need[sel] > 0) & (need[sel] <= self.setup.f_max))) if sel.any() else float("nan")
            rows.append({
                "cycle": k + 1,
                "target_inertance_kg": float(np.mean(self.target[s])),
                "fitted_inertance_kg": float(b_fit[k]),
                "reachable_fraction": reach,
                "mr_absorbed_J": float(mr["absorbed_J"][k]),
                "mr_supplied_J": float(mr["supplied_J"][k]),
                "friction_absorbed_J": float(fr["absorbed_J"][k]),
                "compensator_absorbed_J": float(comp["absorbed_J"][k]),
                "compensator_supplied_J": float(comp["supplied_J"][k]),
                "compensator_net_supplied_J": float(-comp["net_absorbed_J"][k]),
                "compensator_peak_power_W": float(comp["peak_supplied_W"][k]),
            })
        return pd.DataFrame(rows)


def track_network(setup: TrackSetup) -> Network:
    """The rig network, plus the compensator's force element when asked."""
    sai = coulomb_sai(setup.sai, "inertance tracking")
    net = rig_network(RigSetup(amplitude=setup.amplitude, frequency=setup.frequency, sai=sai))
    if setup.compensator:
        net.add_force_element("compensator", "x1", GROUND, 0.0)
    return net


def run_track(setup: TrackSetup | None = None, *, duration: float = 10.0, dt: float = 1e-3,
              **kwargs) -> TrackResult:
    """Simulate inertance tracking (see :class:`TrackSetup`); ``kwargs`` go to
    :func:`~inerter.engine.core.simulate` (``method``, ``substeps``)."""
    from .controllers import CoilDrive, InertanceTracking

    setup = setup or TrackSetup()
    ctrl = InertanceTracking(
        target=setup.target, inertance=setup.sai.inertance, friction=setup.sai.friction,
        ends=("x1", GROUND), mr_element="sai.friction",
        compensator="compensator" if setup.compensator else None, f_max=setup.f_max,
        compensator_max=setup.compensator_max,
        drive=CoilDrive(setup.device, supply_voltage=setup.supply_voltage)
        if setup.current_drive else None,
        sample_period=setup.sample_period,
        compensator_kind=setup.compensator or "ideal",
        compensator_power_max=setup.compensator_power_max, viscous=setup.sai.viscous,
    )
    res = simulate(track_network(setup), duration=duration, dt=dt, controller=ctrl, **kwargs)
    return TrackResult(setup, res, res.controller_log)


# ------------------------------------------------------------------ SDOF isolation
DEVICES = ("none", "sai")


@dataclass(frozen=True)
class IsolatorSetup:
    """The paper's single-degree-of-freedom isolator (eq. 10, Fig. 13).

    A payload ``mass`` on a spring and a damper over a base driven by
    ``amplitude·sin(2π·frequency·t)``, with (``device="sai"``) the SAI between base and
    payload: its own inertance and friction at 0 A, or at a constant ``current``, or
    under inertance tracking to ``target`` (with the compensator when asked).

    The default SAI is ``sai_device`` (the prototype) at 0 A through its chain,
    :meth:`SAIModel.from_device` with the ideal model: b = 600 kg, f = 310 N and the
    off-state viscous term c_vis = 760 N·s/m.  The paper's eq. 10 leaves c_vis out
    (``SAIModel(friction=310, model="ideal")``, the report's Fig. 14); ``f_max``
    defaults to the device's field force at max current, as in :class:`TrackSetup`.
    """

    mass: float = 557.0
    stiffness: float = 22000.0
    damping: float = 1500.0
    amplitude: float = 0.05
    frequency: float = 1.0
    device: str = "sai"
    sai: SAIModel = None  # default: SAIModel.from_device(device, model="ideal")
    target: object = None  # controllers.Target for inertance tracking; None: passive
    compensator: bool = False
    f_max: float | None = None  # default: device.max_field_force
    compensator_max: float = 4000.0
    sample_period: float = 1e-3
    sai_device: SAIDevice = PROTOTYPE

    def __post_init__(self):
        if self.sai is None:
            object.__setattr__(self, "sai", SAIModel.from_device(self.sai_device, model="ideal"))
        _device_bound(self, self.sai_device)
        _pos("f_max", self.f_max)
        _pos("mass", self.mass, allow_zero=False)
        _pos("stiffness", self.stiffness)
        _pos("damping", self.damping)
        _pos("amplitude", self.amplitude, allow_zero=False)
        _pos("frequency", self.frequency, allow_zero=False)
        if self.device not in DEVICES:
            raise InerterValueError(f"`device` must be one of {DEVICES}, got {self.device!r}.")
        if self.compensator and self.target is None:
            raise InerterValueError("the compensator needs a target inertance (a controller).")


def isolator_network(setup: IsolatorSetup) -> Network:
    """Base (driven) – payload, with spring ``k``, damper ``c`` and the SAI ``sai.*``."""
    net = Network()
    net.add_node("base")
    net.add_node("payload", mass=setup.mass)
    if setup.stiffness > 0:
        net.add_spring("k", "payload", "base", setup.stiffness)
    if setup.damping > 0:
        net.add_damper("c", "payload", "base", setup.damping)
    if setup.device == "sai":
        net.insert(sai_network(coulomb_sai(setup.sai, "the isolator")), {"a": "payload", "b": "base"},
                   prefix="sai")
        if setup.compensator:
            net.add_force_element("compensator", "payload", "base", 0.0)
    net.prescribe("base", Sine(amplitude=setup.amplitude, frequency=setup.frequency))
    return net


@dataclass(eq=False)
class IsolatorResult:
    setup: IsolatorSetup
    result: SimulationResult
    log: dict | None = None

    @property
    def time(self):
        return self.result.time

    @property
    def payload_acceleration(self):
        """Absolute payload acceleration [m/s²]."""
        return self.result.node("payload")[2]

    @property
    def device_force(self):
        """Force of the device (SAI and compensator) on the base [N]; 0 without one."""
        total = np.zeros_like(self.time)
        for el in self.result.system.network.elements.values():
            if el.name.startswith("sai.") or el.name == "compensator":
                if el.j == "base":
                    total = total + self.result.forces[el.name]
                if el.i == "base":
                    total = total - self.result.forces[el.name]
        return total

    def steady_amplitude(self, cycles: int = 2, metric: str = "peak") -> float:
        """The payload acceleration over the last ``cycles`` periods [m/s²]: its ``"peak"``
        ``|a|``, its ``"rms"`` times √2 (a sine's amplitude), or the amplitude of its
        ``"fundamental"`` (least squares at the drive frequency)."""
        from .analysis import harmonic_amplitude

        t = self.time
        m = t >= t[-1] - cycles / self.setup.frequency - 1e-12
        a = self.payload_acceleration[m]
        if metric == "peak":
            return float(np.max(np.abs(a)))
        if metric == "rms":  # (one sample per period dropped: the window's two ends)
            return float(np.sqrt(2.0 * np.mean(a[:-1] ** 2)))
        if metric == "fundamental":
            return float(abs(harmonic_amplitude(t[m][:-1], a[:-1], self.setup.frequency)))
        raise InerterValueError(f"`metric` must be peak, rms or fundamental, got {metric!r}.")

    def to_frame(self):
        import pandas as pd

        xb = self.result.node("base")[0]
        xp, vp, ap = self.result.node("payload")
        return pd.DataFrame({
            "time_s": self.time,
            "base_displacement_m": xb,
            "payload_displacement_m": xp,
            "payload_velocity_m_s": vp,
            "payload_acceleration_m_s2": ap,
            "device_force_N": self.device_force,
        })


def run_isolator(setup: IsolatorSetup | None = None, *, duration: float = 20.0,
                 dt: float = 1e-3) -> IsolatorResult:
    """Simulate the SDOF isolator (see :class:`IsolatorSetup`)."""
    from .controllers import InertanceTracking

    setup = setup or IsolatorSetup()
    ctrl = None
    if setup.device == "sai" and setup.target is not None:
        ctrl = InertanceTracking(
            target=setup.target, inertance=setup.sai.inertance, friction=setup.sai.friction,
            ends=("payload", "base"), mr_element="sai.friction",
            compensator="compensator" if setup.compensator else None, f_max=setup.f_max,
            compensator_max=setup.compensator_max, sample_period=setup.sample_period,
            viscous=setup.sai.viscous)
    res = simulate(isolator_network(setup), duration=duration, dt=dt, controller=ctrl)
    return IsolatorResult(setup, res, res.controller_log if ctrl else None)
