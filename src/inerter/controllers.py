"""Controllers that run inside the engine's loop (zero-order hold at their sample rate).

A controller reads only what a real one could measure or estimate: the relative
displacement, velocity and acceleration of the device's two ends (and the forces it
commands itself), and returns the new bounds / forces of the elements it drives.  Every
command goes through the physical limits: an MR element only opposes the relative
velocity with a magnitude in ``[0, F_max]``; through a coil, the command is a current
(inverse of the device chain), the current follows it with the coil's first-order lag,
and the MR force follows the current.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ._errors import InerterValueError
from .device import SAIDevice

__all__ = ["Target", "CoilDrive", "DEFAULT_SUPPLY_VOLTAGE", "SemiActive", "InertanceTracking", "Skyhook", "Groundhook",
           "Hybrid", "ClippedOptimal", "ClippedVoltage", "COMPENSATORS"]

#: the kinds of compensator of :class:`InertanceTracking`
COMPENSATORS = ("ideal", "dissipative", "active")


@dataclass(frozen=True)
class Target:
    """A target inertance b*(t) [kg]: constant, or a linear ramp over ``[t0, t1]``."""

    start: float
    end: float | None = None
    t0: float = 0.0
    t1: float = 1.0

    def __post_init__(self):
        for name in ("start", "end"):
            v = getattr(self, name)
            if v is not None and (not math.isfinite(v) or v < 0):
                raise InerterValueError(f"target inertance `{name}` must be finite and >= 0, got {v!r}.")
        if self.end is not None and not self.t1 > self.t0:
            raise InerterValueError(f"ramp needs t1 > t0, got {self.t0!r}, {self.t1!r}.")

    @classmethod
    def parse(cls, text: str, duration: float) -> "Target":
        """``"3000"`` (constant) or ``"START:END"`` (ramp over the whole run)."""
        try:
            parts = [float(p) for p in str(text).split(":")]
        except ValueError:
            raise InerterValueError(f"target inertance must be B or START:END in kg, got {text!r}.") from None
        if len(parts) == 1:
            return cls(parts[0])
        if len(parts) == 2:
            return cls(parts[0], parts[1], 0.0, duration)
        raise InerterValueError(f"target inertance must be B or START:END in kg, got {text!r}.")

    def __call__(self, t):
        if isinstance(t, float):  # the controller's per-sample call
            if self.end is None:
                return float(self.start)
            s = min(max((t - self.t0) / (self.t1 - self.t0), 0.0), 1.0)
            return self.start + (self.end - self.start) * s
        if self.end is None:
            return np.full(np.shape(t), float(self.start)) if np.ndim(t) else float(self.start)
        s = np.clip((np.asarray(t, dtype=float) - self.t0) / (self.t1 - self.t0), 0.0, 1.0)
        out = self.start + (self.end - self.start) * s
        return out if np.ndim(t) else float(out)


#: The coil driver's supply [V] unless told otherwise: a common industrial rail, six
#: times the prototype coil's 4 V at 1 A.
DEFAULT_SUPPLY_VOLTAGE = 24.0


@dataclass
class CoilDrive:
    """Current command → MR force through the coil's lag and the device chain.

    ``step(force_command, dt, current)`` converts the wanted field force to a current
    command (clipped to ``[0, max_current]``), advances the coil's ``current`` [A] exactly
    over one held sample, and returns the MR force to hold over that sample (the device
    chain's force at the current of the interval's midpoint: second-order accurate in
    the sample period against a continuously varying bound), the command, that midpoint
    current and the current at the end of the sample.  The drive holds no state: the
    current is the caller's (a controller keeps it in the run's ``memory``), so one
    drive serves many runs.

    The driver is a current loop of time constant ``loop_time_constant`` [s] limited by
    its supply ``supply_voltage`` [V] (default :data:`DEFAULT_SUPPLY_VOLTAGE`,
    :meth:`inerter.coil.Coil.driven_current`): while the voltage saturates the current
    rises at the coil's own ``L/R`` towards ``V/R`` (the prototype, 2.16 H and 4 Ω on
    24 V: 0 to 1 A in 0.1 s).  ``supply_voltage=None`` is the bare coil behind a
    voltage equal to ``R`` times the command: the first-order lag ``L/R``.
    """

    device: SAIDevice
    supply_voltage: float | None = None
    loop_time_constant: float = 1e-3

    def _advance(self, current: float, cmd: float, dt: float) -> float:
        coil = self.device.coil
        if self.supply_voltage is None:
            return float(coil.step_current(current, cmd, dt))
        return coil.driven_current(current, cmd, dt, supply_voltage=self.supply_voltage,
                                   loop_time_constant=self.loop_time_constant)

    def step(self, force_command: float, dt: float,
             current: float = 0.0) -> tuple[float, float, float, float]:
        coil = self.device.coil
        fmax = float(self.device.field_force(coil.max_current))
        cmd = float(self.device.current_for_force(min(max(force_command, 0.0), fmax), clip=True))
        mid = self._advance(current, cmd, 0.5 * dt)
        end = self._advance(current, cmd, dt)
        return float(self.device.field_force(mid)), cmd, mid, end


#: the columns a semi-active law records per sample (its ``controller_log``, time aside)
_SEMI_LOG = ("target_inertance_kg", "desired_force_N", "mr_need_N", "mr_command_N",
             "mr_force_N", "compensator_force_N", "current_command_A", "current_A")


def _sign(v: float) -> float:
    return 1.0 if v > 0 else (-1.0 if v < 0 else 0.0)


@dataclass
class SemiActive:
    """Base of the semi-active laws: a desired force through the dissipative constraint.

    A law says which tension ``T_d`` the device's Coulomb element should carry
    (:meth:`desired_force`).  The element already gives the inherent friction ``f`` in
    the direction of the relative velocity ``Δv`` of ``ends``; the MR part can add
    ``u ∈ [0, F_max]`` in that same direction only.  So ``u = clip(T_d·sgn(Δv) − f, 0,
    F_max)``: where the law asks for a force along the motion (active), ``u = 0``.
    Through a coil (``drive``), ``u`` becomes a current command that the current follows
    with the coil's lag (its current kept in the run's ``m.memory["current_A"]``).

    Each sample is recorded in the run's ``controller_log``: ``target_inertance_kg``,
    ``desired_force_N``, ``mr_need_N`` (the MR force the law asks for, before clipping),
    ``mr_command_N``, ``mr_force_N`` (held), ``compensator_force_N``,
    ``current_command_A`` and ``current_A`` (NaN without a coil).  The law itself keeps
    no run state, so one object serves many runs.

    Parameters
    ----------
    friction : float
        Inherent friction f of the element [N].
    ends : (str, str)
        The device's end nodes, in the element's orientation (Δ = first − second).
    mr_element : str
        The friction element whose bound is set to ``f + u``.
    f_max : float
        Bound of the MR force [N].
    drive : CoilDrive, optional
    sample_period : float
        [s].
    """

    friction: float = 0.0
    ends: tuple = ("x1", "ground")
    mr_element: str = "sai.friction"
    f_max: float = 4000.0
    drive: CoilDrive | None = None
    sample_period: float = 1e-3

    def __post_init__(self):
        for name in ("friction", "f_max", "sample_period"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0 or (name == "sample_period" and v == 0):
                raise InerterValueError(f"`{name}` must be finite and >= 0, got {v!r}.")

    def desired_force(self, m) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def extra_commands(self, m, u: float, sgn: float) -> tuple[dict, float]:
        """Commands for other elements (the compensator) and its F_com; none here."""
        return {}, 0.0

    def target(self, t):
        return float("nan")

    def _kernel_params(self) -> tuple | None:
        """``(kind, parameters after friction and f_max)`` of the compiled law (None:
        the law has no compiled form)."""
        return None

    def kernel_law(self, sys):
        """The law compiled for ``sys`` (:class:`inerter.engine.control.KernelLaw`), or
        None where only the Python path can run it: with a coil drive, or in a subclass
        that changes what the law computes."""
        from .engine import _laws
        from .engine.control import KernelLaw, coordinate, element

        owner = next((c for c in type(self).__mro__ if "_kernel_params" in c.__dict__), None)
        if self.drive is not None or owner is None or any(
                getattr(type(self), n) is not getattr(owner, n)
                for n in ("__call__", "desired_force", "extra_commands", "target")):
            return None
        got = self._kernel_params()
        if got is None:
            return None
        kind, params = got
        comp = getattr(self, "compensator", None)
        index = [coordinate(sys, self.ends[0]), coordinate(sys, self.ends[1]),
                 element(sys, self.mr_element, "friction"),
                 -1 if comp is None else element(sys, comp, "actuators"),
                 COMPENSATORS.index(getattr(self, "compensator_kind", "ideal")),
                 coordinate(sys, self.road) if kind == _laws.LAW_CLIPPED_OPTIMAL else -1]
        return KernelLaw(kind, [self.friction, self.f_max, *params], index, _SEMI_LOG)

    def __call__(self, m) -> dict:
        _, dv, _ = m.relative(*self.ends)
        sgn = _sign(dv)
        t_d = float(self.desired_force(m))
        extra = t_d * sgn - self.friction if sgn else 0.0
        u_cmd = min(max(extra, 0.0), self.f_max)
        if self.drive is not None:
            u, icmd, icur, m.memory["current_A"] = self.drive.step(
                u_cmd, self.sample_period, m.memory.get("current_A", 0.0))
            u = min(u, self.f_max)
        else:
            u, icmd, icur = u_cmd, float("nan"), float("nan")
        out = {self.mr_element: self.friction + u}
        more, fcom = self.extra_commands(m, u, sgn)
        out.update(more)
        m.record(target_inertance_kg=self.target(m.t), desired_force_N=t_d, mr_need_N=extra,
                 mr_command_N=u_cmd, mr_force_N=u, compensator_force_N=fcom,
                 current_command_A=icmd, current_A=icur)
        return out


@dataclass
class InertanceTracking(SemiActive):
    """Make the device act as an inerter of inertance b*(t) by setting its MR force.

    The wanted device force is ``F* = b*·Δa``.  The SAI alone gives
    ``b·Δa + c_vis·Δv + (f + u)·sgn(Δv)``, so the Coulomb element should carry
    ``(b* − b)·Δa − c_vis·Δv`` (reachable only where that opposes the relative velocity).
    With a compensator (a force element in parallel, bound ``compensator_max``) the
    compensator supplies what remains, ``F_com = b·Δa + c_vis·Δv + (f + u)·sgn(Δv) − F*``
    (paper eq. 9, clipped to its bound), so the sum follows F* continuously.

    Parameters
    ----------
    target : callable
        b*(t) [kg], e.g. a :class:`Target`.
    inertance : float
        The device's own b [kg] (known to the controller).
    viscous : float
        The device's off-state viscous coefficient c_vis [N·s/m] (known to the
        controller; 0 in the paper's eq. 9).
    compensator : str or None
        The compensator's force element, if any.
    compensator_max : float
        Bound of the compensator force [N].
    compensator_kind : {"ideal", "dissipative", "active"}
        ``"ideal"``: a force source within its bound (what the paper simulates; it must
        supply power).  ``"dissipative"``: a realisable semi-active damper, which can only
        absorb power: where the wanted force would push along the relative velocity it
        gives none (its tension × Δv is never negative at a sample).  ``"active"``: an
        actuator rated ``compensator_max`` [N] and ``compensator_power_max`` [W], the
        force cut where its power would exceed the rating.
    compensator_power_max : float
        The active compensator's power rating [W] (default: unlimited).
    """

    target_inertance: Callable = None
    inertance: float = 0.0
    compensator: str | None = None
    compensator_max: float = 4000.0
    compensator_kind: str = "ideal"
    compensator_power_max: float = math.inf
    viscous: float = 0.0

    def __init__(self, target, inertance, friction, *, ends=("x1", "ground"),
                 mr_element="sai.friction", compensator=None, f_max=4000.0,
                 compensator_max=4000.0, drive=None, sample_period=1e-3,
                 compensator_kind="ideal", compensator_power_max=math.inf, viscous=0.0):
        super().__init__(friction=friction, ends=ends, mr_element=mr_element, f_max=f_max,
                         drive=drive, sample_period=sample_period)
        self.target_inertance = target
        self.inertance = float(inertance)
        self.compensator = compensator
        self.compensator_max = float(compensator_max)
        self.compensator_kind = compensator_kind
        self.compensator_power_max = float(compensator_power_max)
        self.viscous = float(viscous)
        for name in ("inertance", "compensator_max", "viscous"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0:
                raise InerterValueError(f"`{name}` must be finite and >= 0, got {v!r}.")
        if compensator_kind not in COMPENSATORS:
            raise InerterValueError(f"`compensator_kind` must be one of {COMPENSATORS}, got "
                                    f"{compensator_kind!r}.")
        if not self.compensator_power_max > 0:
            raise InerterValueError("`compensator_power_max` must be > 0, got "
                                    f"{compensator_power_max!r}.")

    def target(self, t):
        return float(self.target_inertance(t))

    def _kernel_params(self):
        from .engine._laws import LAW_TRACKING

        tg = self.target_inertance
        if type(tg) is not Target:
            return None  # a callable target: the Python path
        end = math.nan if tg.end is None else tg.end
        return LAW_TRACKING, (self.inertance, self.viscous, tg.start, end, tg.t0, tg.t1,
                              self.compensator_max, self.compensator_power_max)

    def desired_force(self, m) -> float:
        _, dv, da = m.relative(*self.ends)
        return (self.target(m.t) - self.inertance) * da - self.viscous * dv

    def extra_commands(self, m, u, sgn):
        if self.compensator is None:
            return {}, 0.0
        _, dv, da = m.relative(*self.ends)
        want = self.target(m.t) * da
        sai_force = self.inertance * da + self.viscous * dv + (self.friction + u) * sgn
        fcom = min(max(sai_force - want, -self.compensator_max), self.compensator_max)
        tension = -fcom  # of the force element: F = F_SAI − F_com
        if self.compensator_kind == "dissipative" and tension * sgn <= 0.0:
            tension = 0.0  # it would push along Δv (supply power): a damper cannot
        elif self.compensator_kind == "active" and abs(tension * dv) > self.compensator_power_max:
            tension = math.copysign(self.compensator_power_max / abs(dv), tension)
        return {self.compensator: tension}, -tension


# ----------------------------------------------------------------------------- ride laws
@dataclass
class Skyhook(SemiActive):
    """Skyhook: a damper ``c_sky`` from the body to an inertial "sky".

    Continuous: ``T_d = c_sky·v_body``.  On-off (``on_off=True``): the full damping
    ``c_sky·Δv`` when ``v_body·Δv > 0``, none otherwise.  ``ends = (body, wheel)``.
    """

    c_sky: float = 2500.0
    on_off: bool = False

    def _kernel_params(self):
        from .engine._laws import LAW_SKYHOOK, LAW_SKYHOOK_ON_OFF

        return (LAW_SKYHOOK_ON_OFF if self.on_off else LAW_SKYHOOK), (self.c_sky,)

    def desired_force(self, m):
        vb = m.v(self.ends[0])
        _, dv, _ = m.relative(*self.ends)
        if self.on_off:
            return self.c_sky * dv if vb * dv > 0 else 0.0
        return self.c_sky * vb


@dataclass
class Groundhook(SemiActive):
    """Groundhook: a damper ``c_ground`` from the wheel to the ground, ``T_d = −c·v_wheel``."""

    c_ground: float = 2500.0

    def _kernel_params(self):
        from .engine._laws import LAW_GROUNDHOOK

        return LAW_GROUNDHOOK, (self.c_ground,)

    def desired_force(self, m):
        return -self.c_ground * m.v(self.ends[1])


@dataclass
class Hybrid(SemiActive):
    """Hybrid skyhook–groundhook: ``T_d = α·c_sky·v_body − (1 − α)·c_ground·v_wheel``."""

    c_sky: float = 2500.0
    c_ground: float = 2500.0
    alpha: float = 0.7

    def _kernel_params(self):
        from .engine._laws import LAW_HYBRID

        return LAW_HYBRID, (self.c_sky, self.c_ground, self.alpha)

    def desired_force(self, m):
        return (self.alpha * self.c_sky * m.v(self.ends[0])
                - (1.0 - self.alpha) * self.c_ground * m.v(self.ends[1]))


@dataclass
class ClippedOptimal(SemiActive):
    """Clipped-optimal: an LQR state feedback ``T_d = −K·x`` designed for an ideal active
    force, clipped by the dissipative constraint.  ``x = [z_b − z_w, v_b, z_w − z_r,
    v_w]`` with ``road`` the road node; ``gain`` from :func:`inerter.ride.lqr_gain`."""

    gain: tuple = (0.0, 0.0, 0.0, 0.0)
    road: str = "road"

    def _kernel_params(self):
        from .engine._laws import LAW_CLIPPED_OPTIMAL

        return LAW_CLIPPED_OPTIMAL, tuple(float(g) for g in self.gain)

    def desired_force(self, m):
        b, w = self.ends
        x = (m.x(b) - m.x(w), m.v(b), m.x(w) - m.x(self.road), m.v(w))
        g = self.gain  # (summed in order, as the compiled law does)
        return -(g[0] * x[0] + g[1] * x[1] + g[2] * x[2] + g[3] * x[3])


@dataclass(frozen=True)
class ClippedVoltage:
    """Dyke et al.'s (1996) clipped-optimal law for an MR damper with its own dynamics
    (a hysteretic element ``element``): the full voltage where the damper's measured
    tension ``T`` should grow towards the desired ``T_c``, none otherwise,
    ``v = v_max · H((T_c − T)·T)``; ``T_c = −gain · [x, v]`` over ``states``, a sequence of
    ``(node, "x" | "v")`` (``gain`` e.g. from :func:`inerter.structures.frame_lqr_gain`,
    over the floors' displacements then velocities).  The voltage then reaches the
    damper through its own filter ``u̇ = −η (u − v)``."""

    element: str = "mr"
    gain: tuple = ()
    states: tuple = ()
    v_max: float = 2.25
    sample_period: float = 1e-3

    def __post_init__(self):
        if len(self.gain) != len(self.states):
            raise InerterValueError(f"`gain` has {len(self.gain)} entries for "
                                    f"{len(self.states)} states.")
        if not (self.v_max >= 0 and math.isfinite(self.v_max)):
            raise InerterValueError(f"`v_max` must be finite and >= 0, got {self.v_max!r}.")

    def kernel_law(self, sys):
        """The law compiled for ``sys`` (see :meth:`SemiActive.kernel_law`)."""
        from .engine._laws import LAW_CLIPPED_VOLTAGE
        from .engine.control import KernelLaw, coordinate, element

        if type(self).__call__ is not ClippedVoltage.__call__:
            return None
        index = [element(sys, self.element, "hysteretic")]
        for n, q in self.states:
            index += [coordinate(sys, n), 0 if q == "x" else 1]
        return KernelLaw(LAW_CLIPPED_VOLTAGE, [self.v_max, *map(float, self.gain)], index,
                         ("desired_force_N", "damper_force_N", "voltage_V"))

    def __call__(self, m) -> dict:
        x = [m.x(n) if q == "x" else m.v(n) for n, q in self.states]
        tc = 0.0  # (summed in order, as the compiled law does)
        for g, s in zip(self.gain, x):
            tc += g * s
        tc = -tc
        t = m.hysteretic_force[self.element]
        v = self.v_max if (tc - t) * t > 0.0 else 0.0
        m.record(desired_force_N=tc, damper_force_N=t, voltage_V=v)
        return {self.element: v}
