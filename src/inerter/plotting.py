"""Figures.  Each function takes ``ax=None`` (or ``axes=None``) and returns what it drew."""
from __future__ import annotations

import numpy as np

__all__ = ["rig_loops", "force_time", "fit_overlay", "tracking_figure",
           "isolator_figure", "transmissibility_figure", "road_figure", "ride_figure",
           "model_comparison_figure", "liveliest_window"]


def _mpl():
    """pyplot, in whatever backend the user has (a script's ``plt.show()`` opens its
    windows; the command line picks the non-interactive Agg itself, :func:`inerter.cli.main`)."""
    import matplotlib.pyplot as plt

    return plt


def force_time(t, curves: dict, *, ax=None, title: str | None = None):
    """Force [N] against time [s] for several labelled curves."""
    plt = _mpl()
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.5))
    for label, (f, style) in curves.items():
        ax.plot(t, f, style, label=label, lw=1.2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title, fontsize=10)
    return ax


def rig_loops(rig, *, ideal=None, cycles: int = 2, axes=None, title: str | None = None):
    """Force–time, force–displacement and force–velocity of a rig run.

    Parameters
    ----------
    rig : RigResult
        The run (drawn solid, "nonlinear model").
    ideal : RigResult, optional
        The ideal model of the same case (drawn dashed).
    cycles : int
        How many of the last excitation cycles to show.
    axes : sequence of 3 Axes, optional
        Where to draw (e.g. a row of a grid); ``title`` then titles the row.

    Returns
    -------
    (fig, axes)
    """
    plt = _mpl()
    own = axes is None
    if own:
        fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    else:
        fig = axes[0].figure
    runs = [(rig, "-", rig.setup.sai.model + " model")]
    if ideal is not None:
        runs.append((ideal, "--", ideal.setup.sai.model + " model"))
    for run, style, label in runs:
        m = run.steady(cycles)
        t = run.time[m] - run.time[m][0]
        axes[0].plot(t, run.force[m] / 1e3, style, lw=1.1, label=label)
        axes[1].plot(run.displacement[m] * 1e3, run.force[m] / 1e3, style, lw=1.1, label=label)
        axes[2].plot(run.velocity[m], run.force[m] / 1e3, style, lw=1.1, label=label)
    axes[0].set_xlabel("time in the last cycles [s]")
    axes[1].set_xlabel("displacement x1 [mm]")
    axes[2].set_xlabel("velocity [m/s]")
    for ax in axes:
        ax.set_ylabel("force [kN]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    if title and own:
        fig.suptitle(title, fontsize=11)
    elif title:  # (a row of a grid: the row's title, not the figure's, which others share)
        axes[0].set_title(title, loc="left", fontsize=9)
    fig.tight_layout()
    return fig, np.asarray(axes)


def fit_overlay(records, fit, *, axes=None):
    """Measured vs fitted force per record: force–time and force–displacement.

    Returns ``(fig, axes)`` with one row per record.
    """
    plt = _mpl()
    n = len(records)
    if axes is None:
        fig, axes = plt.subplots(n, 2, figsize=(11, 2.8 * n), squeeze=False)
    else:
        axes = np.atleast_2d(axes)
        fig = axes[0, 0].figure
    for row, rec in zip(axes, records):
        t, model = fit.predictions[rec.name]
        row[0].plot(rec.time, rec.force / 1e3, ".", ms=1.0, color="0.6", label="measured")
        row[0].plot(t, model / 1e3, "-", lw=1.0, label="fitted model")
        row[0].set_xlabel("time [s]")
        row[1].plot(rec.x1 * 1e3, rec.force / 1e3, ".", ms=1.0, color="0.6", label="measured")
        row[1].plot(rec.x1 * 1e3, model / 1e3, "-", lw=0.8, label="fitted model")
        row[1].set_xlabel("displacement x1 [mm]")
        lvl = fit.levels[rec.name]
        row[0].set_title(f"{rec.name} (level {lvl}), RMS residual "
                         f"{fit.rms_residual[rec.name]:.1f} N", fontsize=9)
        for ax in row:
            ax.set_ylabel("force [kN]")
            ax.grid(alpha=0.3)
        row[0].legend(fontsize=7, markerscale=6)
    fig.tight_layout()
    return fig, axes


def tracking_figure(track, *, axes=None):
    """Inertance tracking: b' and the per-cycle fit against b*, forces, compensator power."""
    plt = _mpl()
    from .analysis import cycle_inertance, cycle_slices

    if axes is None:
        fig, axes = plt.subplots(3, 1, figsize=(9, 8.5), sharex=True)
    else:
        fig = axes[0].figure
    t = track.time
    ax = axes[0]
    ax.plot(t, track.equivalent_inertance(), ".", ms=1.2, color="0.55", label="b' = F/Δa (masked near Δa = 0)")
    ax.plot(t, track.target, "k-", lw=1.2, label="target b*")
    f = track.setup.frequency
    sl = cycle_slices(t, f)
    bc = cycle_inertance(t, track.force, track.relative_acceleration, f)
    ax.step([t[s][0] for s in sl] + [t[sl[-1]][-1]] if sl else [], list(bc) + [bc[-1]] if sl else [],
            where="post", color="C3", lw=1.5, label="per-cycle least-squares b'")
    top = 1.5 * max(float(np.nanmax(track.target)), 1.0)
    ax.set_ylim(-0.5 * top, top)
    ax.set_ylabel("inertance [kg]")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    ax = axes[1]
    ax.plot(t, track.force / 1e3, lw=0.8, label="device force F")
    ax.plot(t, track.target * track.relative_acceleration / 1e3, "k--", lw=0.8, label="b*·Δa")
    ax.plot(t, track.mr_force / 1e3, lw=0.8, label="MR force")
    if track.setup.compensator:
        ax.plot(t, track.compensator_force / 1e3, lw=0.8, label="compensator F_com")
    ax.set_ylabel("force [kN]")
    ax.legend(fontsize=7, loc="upper left", ncol=2)
    ax.grid(alpha=0.3)
    ax = axes[2]
    p_mr = track.mr_force * track.relative_velocity
    ax.plot(t, p_mr, lw=0.8, label="power absorbed by MR (≥ 0)")
    if track.setup.compensator:
        ax.plot(t, track.compensator_force * track.relative_velocity, lw=0.8,
                label="power supplied by compensator")
    ax.set_ylabel("power [W]")
    ax.set_xlabel("time [s]")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig, np.asarray(axes)


def isolator_figure(runs: dict, *, cycles: int = 3, axes=None):
    """Payload acceleration (and device force) over the last cycles of several runs."""
    plt = _mpl()
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    else:
        fig = axes[0].figure
    for label, r in runs.items():
        t = r.time
        m = t >= t[-1] - cycles / r.setup.frequency - 1e-12
        axes[0].plot(t[m], r.payload_acceleration[m], lw=1.0,
                     label=f"{label}: {r.steady_amplitude():.2f} m/s²")
        axes[1].plot(t[m], r.device_force[m] / 1e3, lw=1.0, label=label)
    axes[0].set_ylabel("payload acceleration [m/s²]")
    axes[1].set_ylabel("device force [kN]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")  # (not over the curves where it can help it)
    fig.tight_layout()
    return fig, np.asarray(axes)


def transmissibility_figure(df, *, axes=None):
    """Magnitude and phase of a transmissibility table (``inerter transmissibility``)."""
    plt = _mpl()
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    else:
        fig = axes[0].figure
    f = df["frequency_Hz"]
    axes[0].loglog(f, df["transmissibility"], lw=1.3, label="linear part")
    axes[1].semilogx(f, df["phase_deg"], lw=1.3)
    if "stepped_sine_transmissibility" in df:
        m = df["stepped_sine_transmissibility"].notna()
        axes[0].loglog(f[m], df["stepped_sine_transmissibility"][m], "o", ms=4,
                       label="stepped sine (with friction)")
        axes[1].semilogx(f[m], df["stepped_sine_phase_deg"][m], "o", ms=4)
    if "envelope_transmissibility" in df:
        m = df["envelope_transmissibility"].notna()
        for c in [c for c in df.columns if c.startswith("rms_transmissibility_")]:
            axes[0].loglog(f[m], df[c][m], "-", lw=0.6, color="0.75")
        axes[0].loglog(f[m], df["conventional_transmissibility"][m], "k--", lw=1.0,
                       label="conventional (no device)")
        axes[0].loglog(f[m], df["envelope_transmissibility"][m], "C3-", lw=1.8,
                       label="semi-active envelope (RMS; grey: fixed currents)")
    axes[0].set_ylabel("|a_payload / a_base|")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_xlabel("frequency [Hz]")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig, np.asarray(axes)


def road_figure(profile, x, z, *, axes=None):
    """A road profile and its Welch PSD against the ISO 8608 class level."""
    plt = _mpl()
    from scipy.signal import welch

    from .excitation import ISO8608_CLASSES, N0

    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    else:
        fig = axes[0].figure
    axes[0].plot(x, z * 1e3, lw=0.6)
    axes[0].set_xlabel("distance [m]")
    axes[0].set_ylabel("height [mm]")
    dx = x[1] - x[0]
    f, P = welch(z, fs=1.0 / dx, nperseg=min(z.size, 8192))
    m = f > 0
    axes[1].loglog(f[m], P[m], lw=0.8, label="generated (Welch)")
    n = np.geomspace(max(f[m][0], 0.011), min(f[-1], 2.83), 50)
    axes[1].loglog(n, ISO8608_CLASSES[profile.road_class] * (n / N0) ** -2, "k--",
                   label=f"ISO 8608 class {profile.road_class}")
    axes[1].set_xlabel("spatial frequency [cycle/m]")
    axes[1].set_ylabel("G_d [m³]")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig, np.asarray(axes)


def ride_figure(ride, *, seconds: float = 5.0, axes=None):
    """Body acceleration, suspension travel and tyre load over the last seconds of a ride."""
    plt = _mpl()
    if axes is None:
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    else:
        fig = axes[0].figure
    t = ride.time
    m = t >= t[-1] - seconds
    axes[0].plot(t[m], ride.body_acceleration[m], lw=0.8)
    axes[0].set_ylabel("body acc. [m/s²]")
    axes[1].plot(t[m], ride.suspension_travel[m] * 1e3, lw=0.8)
    axes[1].set_ylabel("travel [mm]")
    axes[2].plot(t[m], ride.tyre_load[m], lw=0.8)
    axes[2].set_ylabel("dyn. tyre load [N]")
    axes[2].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title(f"quarter car, controller {ride.controller}", fontsize=10)
    fig.tight_layout()
    return fig, np.asarray(axes)


def liveliest_window(time, force, *, length: float = 1.0, within: tuple | None = None):
    """``(start, end)`` [s]: the ``length`` seconds of a record whose ``force`` [N] varies
    most (largest variance), among the samples ``within`` (``(first, stop)`` indices,
    default all) -- the part worth looking at, not a pause at the record's end.  The
    whole range where it is shorter than ``length``."""
    t = np.asarray(time, dtype=float)
    f = np.asarray(force, dtype=float)
    i0, i1 = within if within is not None else (0, t.size)
    t, f = t[i0:i1], f[i0:i1]
    if t.size < 2 or t[-1] - t[0] <= length:
        return (float(t[0]), float(t[-1])) if t.size else (0.0, length)
    d = f - f.mean()  # (centred: the running sums keep their digits)
    c1 = np.concatenate([[0.0], np.cumsum(d)])
    c2 = np.concatenate([[0.0], np.cumsum(d * d)])
    end = np.searchsorted(t, t + length, side="right")  # (window k: samples k .. end[k]-1)
    ok = end < t.size
    k = np.arange(t.size)[ok]
    n = end[ok] - k
    var = (c2[end[ok]] - c2[k]) / n - ((c1[end[ok]] - c1[k]) / n) ** 2
    best = int(k[np.argmax(var)])
    return float(t[best]), float(t[best] + length)


def model_comparison_figure(record, predictions: dict, *, window: tuple | None = None,
                            axes=None, within: tuple | None = None):
    """Measured against predicted force for several models (``predictions``: name ->
    force [N] on ``record.time``): a time trace over ``window`` (s; default the second
    of the liveliest measured force among the samples ``within``, :func:`liveliest_window`),
    and the force-velocity and force-displacement loops over it."""
    plt = _mpl()
    if axes is None:
        fig, axes = plt.subplots(1, 3, figsize=(14, 3.8))
    else:
        fig = axes[0].figure
    t = record.time
    lo, hi = window if window is not None else liveliest_window(t, record.force, within=within)
    sel = (t >= lo) & (t <= hi)
    axes[0].plot(t[sel], record.force[sel] / 1e3, color="0.55", lw=1.6, label="measured")
    axes[1].plot(record.velocity[sel], record.force[sel] / 1e3, ".", ms=1.0, color="0.6")
    axes[2].plot(record.x1[sel] * 1e3, record.force[sel] / 1e3, ".", ms=1.0, color="0.6")
    for name, f in predictions.items():
        axes[0].plot(t[sel], f[sel] / 1e3, lw=0.8, label=name)
        axes[1].plot(record.velocity[sel], f[sel] / 1e3, lw=0.5)
        axes[2].plot(record.x1[sel] * 1e3, f[sel] / 1e3, lw=0.5)
    axes[0].set_xlabel("time [s]")
    axes[1].set_xlabel("velocity [m/s]")
    axes[2].set_xlabel("displacement [mm]")
    for ax in axes:
        ax.set_ylabel("force [kN]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"{record.name}: {lo:.2f}-{hi:.2f} s", fontsize=9)
    fig.tight_layout()
    return fig, axes
