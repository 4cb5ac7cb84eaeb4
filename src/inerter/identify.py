"""Identification of the SAI's nonlinear model (paper eq. 8) from rig records.

Steps, as the paper does them:

1. **Kinematics of the driven end.**  A rig test is a servo-controlled periodic motion,
   so the measured displacement is fitted with a Fourier series of the test frequency
   (the fundamental refined by variable projection, ``harmonics`` overtones for the
   servo's distortion).  This gives velocity and acceleration analytically, without the
   lag and end effects of filtered differentiation and with the noise averaged over the
   whole record; it does not assume a perfect sine.  When the record is not periodic
   (fit residual above 2 % of the stroke) a Savitzky–Golay derivative filter is used
   instead and the result says so.
2. **Friction** from a slow 0 A test: ``F − b·a = f·sign(v) + c·v + F0`` by linear least
   squares on the samples away from the reversals (``|v| > 0.3 max|v|``).
3. **The joint fit** of eq. 7 against all records with ``scipy.optimize.least_squares``:
   k_s and c_s shared, F_MR per current level, a load-cell offset, friction fixed from
   step 2 (or fitted), inertance optionally.  Each residual evaluation simulates every
   record with the exact stick–slip engine, which keeps the cost function smooth in the
   parameters.  The first ``transient`` seconds of every record (default: one period,
   at least 1 s) are excluded: the model starts from rest at the record's first sample.

Standard errors come from the Jacobian at the solution scaled by the residual variance,
``cov = s² (JᵀJ)⁻¹``, which assumes white measurement noise; low-pass filtered records
have correlated residuals and the errors are then optimistic.
"""
from __future__ import annotations

import json
import math
import time as _time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from scipy import optimize, signal

from ._errors import InerterValueError
from .device import PROTOTYPE
from .excitation import MultiSine, Recorded
from .io import Record, dumps_json
from .network import GROUND
from .engine.core import simulate
from .systems import RigSetup, SAIModel, rig_network

__all__ = [
    "Kinematics",
    "fit_kinematics",
    "FrictionEstimate",
    "identify_friction",
    "FitResult",
    "fit_rig",
    "level_key",
    "synthesize_record",
    "load_params",
    "apply_params",
    "RigIdentification",
    "identify_rig",
]


def level_key(record: Record) -> str:
    """The key of a record's current level: ``"0.5"`` from ``current_A``, else the file name."""
    if record.current is not None:
        return _current_key(record.current)
    return record.name


def _current_key(current: float) -> str:
    """A current [A] as the key of its level in a fit (``"0.5"``)."""
    return str(float(round(current, 6)))


# --------------------------------------------------------------------------- kinematics
@dataclass(frozen=True, eq=False)
class Kinematics:
    """Displacement model of a record's driven end."""

    method: str  # "harmonic" or "savgol"
    signal: object  # an excitation Signal for the engine
    frequency: float  # fundamental [Hz] (nan when not periodic)
    residual_rms: float  # of the displacement fit [m]
    x: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    a: np.ndarray = field(repr=False)


def _uniform(t, x):
    n = t.size
    tu = np.linspace(t[0], t[-1], n)
    return tu, np.interp(tu, t, x)


def _harmonic_basis(t, omega, harmonics):
    cols = [np.ones_like(t)]
    for k in range(1, harmonics + 1):
        cols.append(np.cos(k * omega * t))
        cols.append(np.sin(k * omega * t))
    return np.column_stack(cols)


def fit_kinematics(record: Record, *, harmonics: int = 5) -> Kinematics:
    """Fit the driven-end displacement (see the module docstring)."""
    t, x = record.time, record.x1
    tu, xu = _uniform(t, x)
    dt = tu[1] - tu[0]
    spec = np.abs(np.fft.rfft((xu - xu.mean()) * np.hanning(xu.size)))
    freq = np.fft.rfftfreq(xu.size, dt)
    spec[0] = 0.0
    k = int(np.argmax(spec))
    if 0 < k < spec.size - 1:  # parabolic interpolation of the peak
        y0, y1, y2 = np.log(spec[k - 1:k + 2] + 1e-300)
        k = k + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    f0 = max(k * (freq[1] - freq[0]), 1.0 / (t[-1] - t[0]))
    tc = t - t[0]

    def resid(f):
        B = _harmonic_basis(tc, 2 * math.pi * f, harmonics)
        coef, *_ = np.linalg.lstsq(B, x, rcond=None)
        return np.sum((B @ coef - x) ** 2), coef

    df = 0.5 / (t[-1] - t[0])
    sol = optimize.minimize_scalar(lambda f: resid(f)[0], bounds=(max(f0 - df, 1e-6), f0 + df),
                                   method="bounded", options={"xatol": 1e-10})
    f = float(sol.x)
    ss, coef = resid(f)
    rms = math.sqrt(ss / t.size)
    stroke = np.ptp(x)
    if stroke > 0 and rms < 0.02 * stroke:
        comps = []
        w = 2 * math.pi * f
        # a cos(kw tc) + b sin(kw tc) = R sin(kw t + phi),  tc = t - t0
        for h in range(1, harmonics + 1):
            a_, b_ = coef[2 * h - 1], coef[2 * h]
            R = math.hypot(a_, b_)
            if R == 0:
                continue
            phi = math.atan2(a_, b_) - h * w * t[0]
            comps.append((R, h * f, phi))
        sig = MultiSine(components=tuple(comps), offset=float(coef[0]))
        xs, vs, as_ = sig.evaluate(t)
        return Kinematics("harmonic", sig, f, rms, xs, vs, as_)
    # not periodic: Savitzky-Golay on the uniform grid, window ~ 1/50 of the record, odd
    win = max(7, int(xu.size / 50) | 1)
    xs = signal.savgol_filter(xu, win, 3)
    vs = signal.savgol_filter(xu, win, 3, deriv=1, delta=dt)
    as_ = signal.savgol_filter(xu, win, 3, deriv=2, delta=dt)
    sig = Recorded(tu, xs)
    return Kinematics("savgol", sig, float("nan"), float(np.sqrt(np.mean((xs - xu) ** 2))),
                      np.interp(t, tu, xs), np.interp(t, tu, vs), np.interp(t, tu, as_))


# --------------------------------------------------------------------------- friction
@dataclass(frozen=True)
class FrictionEstimate:
    """Friction from a slow test: value and standard error of f [N], c [N·s/m], F0 [N]."""

    friction: float
    friction_stderr: float
    viscous: float
    viscous_stderr: float
    offset: float
    offset_stderr: float
    samples: int


def identify_friction(record: Record, *, inertance: float = PROTOTYPE.inertance,
                      velocity_fraction: float = 0.3) -> FrictionEstimate:
    """Inherent friction from a slow 0 A record (the paper's 0.1 Hz, 10 mm test)."""
    kin = fit_kinematics(record)
    vmax = np.max(np.abs(kin.v))
    use = np.abs(kin.v) > velocity_fraction * vmax
    if use.sum() < 20:
        raise InerterValueError(f"{record.name}: too few samples away from the reversals to "
                                "identify friction.")
    y = record.force[use] - inertance * kin.a[use]
    X = np.column_stack([np.sign(kin.v[use]), kin.v[use], np.ones(use.sum())])
    coef, *_ = np.linalg.lstsq(X, y, rcond=None)
    r = y - X @ coef
    s2 = float(r @ r) / max(1, y.size - 3)
    cov = s2 * np.linalg.inv(X.T @ X)
    se = np.sqrt(np.diag(cov))
    return FrictionEstimate(float(coef[0]), float(se[0]), float(coef[1]), float(se[1]),
                            float(coef[2]), float(se[2]), int(use.sum()))


# --------------------------------------------------------------------------- joint fit
@dataclass(eq=False)
class FitResult:
    """The identified model.  ``values`` and ``stderr`` are keyed by parameter name:
    ``screw_stiffness_N_per_m``, ``screw_damping_Ns_per_m``, ``friction_N``,
    ``force_offset_N``, ``inertance_kg`` and ``mr_force_N[<level>]``."""

    values: dict
    stderr: dict
    correlation: dict
    rms_residual: dict
    levels: dict  # record name -> level key
    fitted: tuple  # names of the fitted parameters
    fit_time_s: float
    nfev: int
    kinematics: dict  # record name -> method
    message: str
    predictions: dict = field(default_factory=dict, repr=False)  # name -> (time, model force)

    def mr_force(self, level: str) -> float:
        return self.values[f"mr_force_N[{level}]"]

    def to_dict(self) -> dict:
        """The ``fit.json`` layout (see ``inerter identify --help``)."""
        def entry(name):
            return {"value": self.values[name], "stderr": self.stderr.get(name)}

        out = {
            "screw_stiffness_N_per_m": entry("screw_stiffness_N_per_m"),
            "screw_damping_Ns_per_m": entry("screw_damping_Ns_per_m"),
            "friction_N": entry("friction_N"),
            "mr_force_N": {lvl: entry(f"mr_force_N[{lvl}]") for lvl in sorted(set(self.levels.values()))},
            "force_offset_N": entry("force_offset_N"),
            "inertance_kg": entry("inertance_kg"),
            "rms_residual_N": dict(self.rms_residual),
            "fitted": list(self.fitted),
            "correlation": self.correlation,
            "records": dict(self.levels),
            "kinematics": dict(self.kinematics),
            "fit_time_s": self.fit_time_s,
            "nfev": self.nfev,
            "message": self.message,
        }
        return out

    def to_markdown(self, truth: dict | None = None) -> str:
        """A table of values ± standard errors (and the truth, for synthetic records)."""
        head = "| parameter | value | std. error |" + (" truth | error / stderr |" if truth else "")
        sep = "|---|---|---|" + ("---|---|" if truth else "")
        lines = [head, sep]
        for name in (*self.fitted, *(k for k in self.values if k not in self.fitted)):
            v, se = self.values[name], self.stderr.get(name)
            row = f"| {name} | {v:.6g} | {'fixed' if se is None else f'{se:.3g}'} |"
            if truth:
                tv = truth.get(name)
                if tv is None:
                    row += " | |"
                else:
                    z = "" if not se else f"{(v - tv) / se:+.2f}"
                    row += f" {tv:.6g} | {z} |"
            lines.append(row)
        lines += ["", "| record | level | kinematics | RMS residual [N] |", "|---|---|---|---|"]
        for name, rms in self.rms_residual.items():
            lines.append(f"| {name} | {self.levels[name]} | {self.kinematics[name]} | {rms:.2f} |")
        lines += ["", f"{self.nfev} model evaluations, {self.fit_time_s:.2f} s; {self.message}"]
        return "\n".join(lines)

    def to_json(self) -> str:
        return dumps_json(self.to_dict(), "the fit", default=_json_default)


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    raise TypeError(type(o).__name__)


def _simulate_record(rec: Record, kin: Kinematics, sai: SAIModel, dt: float):
    net = rig_network(RigSetup(sai=sai), drive=kin.signal)
    t0 = float(rec.time[0])
    n = int(math.ceil((rec.time[-1] - t0) / dt)) + 1
    res = simulate(net, duration=n * dt, dt=dt, t0=t0)
    F = res.transmitted_force(GROUND)
    return np.interp(rec.time, res.time, F)


def fit_rig(
    records,
    *,
    friction: float | None = None,
    fit_friction: bool = False,
    fit_inertance: bool = False,
    inertance: float = PROTOTYPE.inertance,
    initial: dict | None = None,
    transient: float | None = None,
    dt: float | None = None,
    harmonics: int = 5,
) -> FitResult:
    """Least-squares fit of eq. 7 to several records jointly (paper eq. 8).

    Parameters
    ----------
    records : sequence of Record
    friction : float, optional
        Inherent friction f [N] to hold fixed (from :func:`identify_friction`).  Without
        it (or with ``fit_friction=True``) f is fitted jointly.  Eq. 7 contains f and F_MR
        only as their sum, so that needs a 0 A level, whose F_MR is then held at 0.
    fit_inertance : bool
        Also fit b (else held at ``inertance``).
    initial : dict, optional
        Starting values (``screw_stiffness``, ``screw_damping``, ``mr_force`` dict by level).
    transient : float, optional
        Seconds excluded at the start of each record (default one period, ≥ 1 s).
    dt : float, optional
        Engine output step [s] (default: the records' sampling interval, ≤ 1 ms).
    """
    records = list(records)
    if not records:
        raise InerterValueError("no records to fit.")
    names = [r.name for r in records]
    if len(set(names)) != len(names):
        raise InerterValueError("records must have distinct names.")
    t_start = _time.perf_counter()
    kins = [fit_kinematics(r, harmonics=harmonics) for r in records]
    levels = {r.name: level_key(r) for r in records}
    level_list = sorted(set(levels.values()))
    init = dict(initial or {})
    fit_f = fit_friction or friction is None
    f_fixed = 0.0 if friction is None else float(friction)
    zero_levels = [lvl for lvl in level_list if lvl == "0.0"]
    if fit_f and not zero_levels:
        raise InerterValueError(
            "friction is not identifiable from these records (eq. 7 holds only f + F_MR): give "
            "the friction (from a slow 0 A record), or include a 0 A record."
        )
    free_levels = [lvl for lvl in level_list if not (fit_f and lvl == "0.0")]
    # parameter vector: ks, cs, [f], [b], F0, F_MR per level
    pnames = ["screw_stiffness_N_per_m", "screw_damping_Ns_per_m"]
    x0 = [float(init.get("screw_stiffness", PROTOTYPE.screw_stiffness)),
          float(init.get("screw_damping", PROTOTYPE.screw_damping))]
    lo = [1e3, 0.0]
    if fit_f:
        pnames.append("friction_N")
        x0.append(float(init.get("friction", f_fixed if friction is not None else PROTOTYPE.friction)))
        lo.append(0.0)
    if fit_inertance:
        pnames.append("inertance_kg")
        x0.append(float(inertance))
        lo.append(1.0)
    pnames.append("force_offset_N")
    x0.append(float(np.mean([np.mean(r.force) for r in records])))
    lo.append(-np.inf)
    mr0 = init.get("mr_force", {})
    for lvl in free_levels:
        pnames.append(f"mr_force_N[{lvl}]")
        # starting value: the mean |F| of that level's records minus friction
        recs = [r for r in records if levels[r.name] == lvl]
        guess = np.median([np.percentile(np.abs(r.force - np.mean(r.force)), 60) for r in recs])
        x0.append(float(mr0.get(lvl, max(0.0, guess - (x0[2] if fit_f else f_fixed)))))
        lo.append(0.0)
    x0 = np.array(x0)
    lo = np.array(lo)
    fin = np.isfinite(lo)
    x0[fin] = np.maximum(x0[fin], lo[fin] + 1e-9 * np.maximum(1.0, np.abs(lo[fin])))
    masks = []
    for r, k in zip(records, kins):
        period = 1.0 / k.frequency if math.isfinite(k.frequency) else 0.0
        tr = transient if transient is not None else max(1.0, period)
        m = r.time >= r.time[0] + tr
        if m.sum() < 20:
            raise InerterValueError(f"{r.name}: after excluding the first {tr:g} s as transient, "
                                    f"too few samples remain (record lasts {r.duration:g} s).")
        masks.append(m)
    steps = [min(1e-3, 1.0 / r.sample_rate) for r in records]
    if dt is not None:
        steps = [float(dt)] * len(records)

    def unpack(p):
        d = dict(zip(pnames, p))
        return d

    def model(p):
        d = unpack(p)
        out = []
        for r, k, h in zip(records, kins, steps):
            sai = SAIModel(inertance=d.get("inertance_kg", inertance),
                           friction=d.get("friction_N", f_fixed),
                           mr_force=d.get(f"mr_force_N[{levels[r.name]}]", 0.0), viscous=0.0,
                           screw_stiffness=d["screw_stiffness_N_per_m"],
                           screw_damping=d["screw_damping_Ns_per_m"], model="nonlinear")
            out.append(_simulate_record(r, k, sai, h) + d["force_offset_N"])
        return out

    def residuals(p):
        preds = model(p)
        return np.concatenate([(pr - r.force)[m] for pr, r, m in zip(preds, records, masks)])

    sol = optimize.least_squares(residuals, x0, bounds=(lo, np.full_like(lo, np.inf)),
                                 x_scale="jac", method="trf", diff_step=1e-6, xtol=1e-10,
                                 ftol=1e-12, gtol=1e-10)
    J = sol.jac
    nres = sol.fun.size
    s2 = float(sol.fun @ sol.fun) / max(1, nres - len(pnames))
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
        se = np.sqrt(np.clip(np.diag(cov), 0, None))
        corr = cov / np.outer(se, se)
    except np.linalg.LinAlgError:
        se = np.full(len(pnames), np.nan)
        corr = np.full((len(pnames), len(pnames)), np.nan)
    values = dict(zip(pnames, map(float, sol.x)))
    stderr = dict(zip(pnames, map(float, se)))
    if not fit_f:
        values["friction_N"] = f_fixed
        stderr["friction_N"] = None
    if not fit_inertance:
        values["inertance_kg"] = float(inertance)
        stderr["inertance_kg"] = None
    for lvl in level_list:
        if lvl not in free_levels:
            values[f"mr_force_N[{lvl}]"] = 0.0
            stderr[f"mr_force_N[{lvl}]"] = None
    preds = model(sol.x)
    rms = {r.name: float(np.sqrt(np.mean((pr - r.force)[m] ** 2)))
           for pr, r, m in zip(preds, records, masks)}
    correlation = {a: {b: float(corr[i, j]) for j, b in enumerate(pnames)} for i, a in enumerate(pnames)}
    return FitResult(
        values=values, stderr=stderr, correlation=correlation, rms_residual=rms, levels=levels,
        fitted=tuple(pnames), fit_time_s=_time.perf_counter() - t_start, nfev=int(sol.nfev),
        kinematics={r.name: k.method for r, k in zip(records, kins)}, message=sol.message,
        predictions={r.name: (r.time, pr) for r, pr in zip(records, preds)},
    )


# --------------------------------------------------------------------------- synthesis
def synthesize_record(
    sai: SAIModel,
    *,
    amplitude: float,
    frequency: float,
    cycles: float = 4.0,
    sample_rate: float = 1000.0,
    start: float = 2.0,
    noise: float = 0.01,
    displacement_noise: float = 2e-6,
    offset: float = 0.0,
    jitter: float = 0.0,
    current: float | None = None,
    name: str = "synthetic.csv",
    seed: int = 0,
    harmonic_distortion: float = 0.0,
) -> Record:
    """A rig record made by the model, with what a real logger adds.

    The rig runs from rest; the record starts ``start`` seconds later (mid-motion) and
    lasts ``cycles`` periods, sampled at ``sample_rate`` with Gaussian timing ``jitter``
    (as a fraction of the sampling interval), force noise ``noise`` (fraction of the
    peak force), displacement noise [m], a load-cell ``offset`` [N] and optional 3rd
    harmonic distortion of the servo's motion (fraction of the amplitude).
    """
    rng = np.random.default_rng(seed)
    comps = [(amplitude, frequency, 0.0)]
    if harmonic_distortion:
        comps.append((harmonic_distortion * amplitude, 3 * frequency, 0.4))
    exc = MultiSine(components=tuple(comps))
    net = rig_network(RigSetup(amplitude=amplitude, frequency=frequency, sai=sai), drive=exc)
    dt_fine = 2.5e-4
    total = start + cycles / frequency
    n = int(math.ceil(total / dt_fine))
    res = simulate(net, duration=n * dt_fine, dt=dt_fine)
    F = res.transmitted_force(GROUND)
    ns = int(round(cycles / frequency * sample_rate))
    t = start + np.arange(ns) / sample_rate
    if jitter:
        t = t + rng.normal(0.0, jitter / sample_rate, ns)
        t = np.sort(t)
        t[1:] = np.maximum(t[1:], t[:-1] + 1e-9)
    from scipy.interpolate import CubicSpline

    Ft = CubicSpline(res.time, F)(t)
    xt = exc.evaluate(t)[0]
    Fn = Ft + rng.normal(0.0, noise * np.max(np.abs(F)), ns) + offset
    xn = xt + rng.normal(0.0, displacement_noise, ns)
    return Record(name=name, time=t, x1=xn, force=Fn, current=current)


# --------------------------------------------------------------------------- feeding back
def load_params(path) -> dict:
    """Read a ``fit.json`` into plain values: ``screw_stiffness``, ``screw_damping``,
    ``friction``, ``inertance``, ``mr_force`` (dict level -> N)."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise InerterValueError(f"{p}: no such file.") from None
    except (OSError, ValueError) as exc:  # (JSON and UTF-8 errors are ValueErrors)
        raise InerterValueError(f"{p}: not a readable JSON fit file "
                                f"({' '.join(str(exc).split())[:120]}).") from None

    def val(key, required=True):
        try:
            v = data[key]["value"]
        except (KeyError, TypeError):
            if required:
                raise InerterValueError(f"{p}: missing {key}.value.") from None
            return None
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
            raise InerterValueError(f"{p}: {key}.value must be a finite number >= 0, got {v!r}.")
        return float(v)

    out = {
        "screw_stiffness": val("screw_stiffness_N_per_m"),
        "screw_damping": val("screw_damping_Ns_per_m"),
        "friction": val("friction_N"),
        "inertance": val("inertance_kg", required=False),
        "mr_force": {},
    }
    mr = data.get("mr_force_N", {})
    if not isinstance(mr, dict):
        raise InerterValueError(f"{p}: mr_force_N must be an object keyed by current.")
    for k, v in mr.items():
        try:
            out["mr_force"][k] = float(v["value"])
        except (KeyError, TypeError, ValueError):
            raise InerterValueError(f"{p}: mr_force_N[{k!r}] has no numeric value.") from None
    return out


def apply_params(sai: SAIModel, path, current: float | None = None) -> SAIModel:
    """``sai`` with a fit file's parameters (``inerter identify``'s ``fit.json``): k_s, c_s,
    friction, b when fitted, and F_MR of ``current`` [A] when that level was identified
    (then with no separate viscous part).  A nonzero ``current`` the fit does not know is
    an error."""

    p = load_params(path)
    sai = replace(sai, screw_stiffness=p["screw_stiffness"], screw_damping=p["screw_damping"],
                  friction=p["friction"])
    if p["inertance"] is not None:
        sai = replace(sai, inertance=p["inertance"])
    key = _current_key(current or 0.0)
    if key in p["mr_force"]:
        sai = replace(sai, mr_force=p["mr_force"][key], viscous=0.0)
    elif current:
        raise InerterValueError(f"{path} has no F_MR for a current of {current:g} A "
                                f"(identified: {', '.join(sorted(p['mr_force'])) or 'none'}).")
    return sai


@dataclass
class RigIdentification:
    """The paper's identification of rig records (:func:`identify_rig`).

    ``friction_source`` says where the inherent friction came from: ``"fixed"`` (given),
    ``"record"`` (a slow 0 A record, ``friction_record``, fitted first as the paper does,
    with its standard error ``friction_stderr``) or ``"joint"`` (fitted with the rest,
    with F_MR(0 A) = 0).  ``records`` are the records of the joint fit.
    """

    fit: FitResult
    records: list
    friction_source: str
    friction_record: str | None = None
    friction_stderr: float | None = None

    @property
    def friction_note(self) -> str:
        """The friction's origin in words (for reports)."""
        if self.friction_source == "record":
            f = self.fit.values["friction_N"]
            return f"from {self.friction_record}: {f:.2f} ± {self.friction_stderr:.2f} N"
        if self.friction_source == "fixed":
            return "fixed by --friction"
        return "fitted jointly with F_MR(0 A) = 0"

    def to_dict(self) -> dict:
        data = self.fit.to_dict()
        if self.friction_source == "record":
            data["friction_N"]["stderr"] = self.friction_stderr
            data["friction_record"] = self.friction_record
        data["friction_source"] = self.friction_note
        return data

    def to_json(self) -> str:
        return dumps_json(self.to_dict(), "the fit", default=_json_default)

    def to_markdown(self) -> str:
        return (f"# Identification\n\nFriction {self.friction_note}.\n\n"
                + self.fit.to_markdown() + "\n")


#: a fit whose residual RMS exceeds this share of the force's RMS explains too little
POOR_FIT = 0.5


def check_record(rec) -> None:
    """Refuse a record with nothing to fit (a constant force or displacement), before
    any fitting."""
    for what, values in (("force_N", rec.force), ("x1_m", rec.x1)):
        if not np.ptp(np.asarray(values, dtype=float)) > 0:
            raise InerterValueError(f"{rec.name}: {what} is constant ({float(values[0]):g}): "
                                    "nothing to fit; is it the right column?")


def fit_problem(fit: FitResult, records) -> str | None:
    """Why a fit must not be reported as a result (None when it may): a residual large
    against the force it explains, a singular or ill-conditioned Jacobian (standard
    errors not finite), or a standard error larger than its value."""
    scales = {r.name: float(np.std(r.force)) for r in records}  # (RMS about the mean)
    for name, scale in scales.items():
        share = fit.rms_residual[name] / scale if scale > 0 else math.inf
        if not share <= POOR_FIT:
            return (f"{name}: the fit leaves {share:.0%} of the force's RMS unexplained "
                    "(more than half): check the columns' units and scales (--columns "
                    "NAME=COLUMN*SCALE) and that force_N is the measured force")
    scale = max(scales.values())
    for name in fit.fitted:
        v, se = fit.values[name], fit.stderr.get(name)
        if se is None:
            continue
        if not math.isfinite(se):
            return (f"the fit is ill-conditioned: {name} has no finite standard error (the "
                    "records do not determine it; add records at other currents or "
                    "frequencies, or hold it fixed)")
        if name == "force_offset_N":  # (its value may well be 0: judged on the force scale)
            if se > 0.1 * scale:
                return (f"the force offset is undetermined (± {se:.3g} N against a force RMS of "
                        f"{scale:.3g} N)")
        elif se > abs(v):
            return (f"{name} = {v:.4g} ± {se:.3g}: its standard error exceeds its value, so the "
                    "records do not determine it (add records, or hold it fixed)")
    return None


def identify_rig(records, *, friction: float | None = None, fit_inertance: bool = False,
                 inertance: float | None = None, transient: float | None = None,
                 slow_frequency: float = 0.2, check: bool = True) -> RigIdentification:
    """Identify eq. 7 from rig ``records`` the way the paper does.

    Without ``friction`` [N], a slow (<= ``slow_frequency`` Hz) record at 0 A, if there is
    one, gives the friction first (:func:`identify_friction`) and is left out of the
    joint fit (:func:`fit_rig`); otherwise the friction is fitted jointly with
    F_MR(0 A) = 0.  ``inertance`` [kg] defaults to the prototype's.  With ``check``
    (default) a degenerate record is refused before fitting and a fit that does not
    explain its records (:func:`fit_problem`) raises instead of being returned.
    """
    recs = list(records)
    if check:
        for r in recs:
            check_record(r)
    b = inertance if inertance is not None else PROTOTYPE.inertance
    source, name, stderr = ("fixed" if friction is not None else "joint"), None, None
    if friction is None:
        slow = [r for r in recs if r.current == 0.0
                and fit_kinematics(r).frequency <= slow_frequency]
        if slow:
            fe = identify_friction(slow[0], inertance=b)
            friction, source, name, stderr = fe.friction, "record", slow[0].name, fe.friction_stderr
            recs = [r for r in recs if r is not slow[0]]
            if not recs:
                raise InerterValueError("only a friction record was given; add records to fit.")
    fit = fit_rig(recs, friction=friction, fit_inertance=fit_inertance, inertance=b,
                  transient=transient)
    problem = fit_problem(fit, recs) if check else None
    if problem:
        raise InerterValueError(f"no fit reported: {problem}.")
    return RigIdentification(fit, recs, source, name, stderr)
