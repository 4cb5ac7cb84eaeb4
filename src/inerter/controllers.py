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
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from ._errors import InerterValueError
from .device import SAIDevice

__all__ = ["Target", "CoilDrive", "InertanceTracking"]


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
        if self.end is None:
            return np.full(np.shape(t), float(self.start)) if np.ndim(t) else float(self.start)
        s = np.clip((np.asarray(t, dtype=float) - self.t0) / (self.t1 - self.t0), 0.0, 1.0)
        out = self.start + (self.end - self.start) * s
        return out if np.ndim(t) else float(out)


@dataclass
class CoilDrive:
    """Current command → MR force through the coil's lag and the device chain.

    ``step(force_command, dt)`` converts the wanted field force to a current command
    (clipped to ``[0, max_current]``), advances the current exactly over one held
    sample, and returns the MR force to hold over that sample: the device chain's force
    at the current of the interval's midpoint (second-order accurate in the sample
    period against a continuously varying bound).
    """

    device: SAIDevice
    current: float = 0.0

    def step(self, force_command: float, dt: float) -> tuple[float, float, float]:
        coil = self.device.coil
        fmax = float(self.device.field_force(coil.max_current))
        cmd = float(self.device.current_for_force(min(max(force_command, 0.0), fmax), clip=True))
        mid = float(coil.step_current(self.current, cmd, 0.5 * dt))
        self.current = float(coil.step_current(self.current, cmd, dt))
        return float(self.device.field_force(mid)), cmd, mid


@dataclass
class InertanceTracking:
    """Make the device act as an inerter of inertance b*(t) by setting its MR force.

    The wanted device force is ``F* = b*·Δa``.  The SAI alone gives
    ``b·Δa + (f + u)·sgn(Δv)`` with the MR force magnitude ``u ∈ [0, F_max]``, so
    ``u = clip((F* − b·Δa)·sgn(Δv) − f, 0, F_max)``: reachable only where the wanted
    extra force opposes the relative velocity.  With a compensator (a force element in
    parallel, bound ``compensator_max``), the compensator supplies what remains,
    ``F_com = b·Δa + (f + u)·sgn(Δv) − F*`` (paper eq. 9, clipped to its bound), so the
    sum follows F* continuously.

    Parameters
    ----------
    target : callable
        b*(t) [kg], e.g. a :class:`Target`.
    inertance, friction : float
        The device's own b [kg] and inherent friction f [N] (known to the controller).
    ends : (str, str)
        Nodes of the device's two ends (Δ = first − second).
    mr_element : str
        The friction element whose bound is f + u.
    compensator : str or None
        The compensator's force element, if any.
    f_max, compensator_max : float
        Bounds of the MR force and of the compensator force [N].
    drive : CoilDrive or None
        Through a coil (current command and lag) instead of setting the force directly.
    sample_period : float
        [s], default 1 ms.
    """

    target: Callable
    inertance: float
    friction: float
    ends: tuple = ("x1", "ground")
    mr_element: str = "sai.friction"
    compensator: str | None = None
    f_max: float = 4000.0
    compensator_max: float = 4000.0
    drive: CoilDrive | None = None
    sample_period: float = 1e-3
    history: dict = field(default_factory=lambda: {k: [] for k in (
        "time_s", "target_inertance_kg", "mr_need_N", "mr_command_N", "mr_force_N",
        "compensator_force_N",
        "current_command_A", "current_A")}, repr=False)

    def __post_init__(self):
        for name in ("inertance", "friction", "f_max", "compensator_max", "sample_period"):
            v = getattr(self, name)
            if not math.isfinite(v) or v < 0 or (name == "sample_period" and v == 0):
                raise InerterValueError(f"`{name}` must be finite and >= 0, got {v!r}.")

    def __call__(self, m) -> dict:
        _, dv, da = m.relative(*self.ends)
        bstar = float(self.target(m.t))
        want = bstar * da
        sgn = 1.0 if dv > 0 else (-1.0 if dv < 0 else 0.0)
        extra = (want - self.inertance * da) * sgn - self.friction if sgn else 0.0
        u_cmd = min(max(extra, 0.0), self.f_max)
        if self.drive is not None:
            u, icmd, icur = self.drive.step(u_cmd, self.sample_period)
            u = min(u, self.f_max)
        else:
            u, icmd, icur = u_cmd, float("nan"), float("nan")
        out = {self.mr_element: self.friction + u}
        fcom = 0.0
        if self.compensator is not None:
            sai_force = self.inertance * da + (self.friction + u) * sgn
            fcom = min(max(sai_force - want, -self.compensator_max), self.compensator_max)
            out[self.compensator] = -fcom  # tension of the force element: F = F_SAI − F_com
        h = self.history
        h["time_s"].append(m.t)
        h["target_inertance_kg"].append(bstar)
        h["mr_need_N"].append(extra)
        h["mr_command_N"].append(u_cmd)
        h["mr_force_N"].append(u)
        h["compensator_force_N"].append(fcom)
        h["current_command_A"].append(icmd)
        h["current_A"].append(icur)
        return out
