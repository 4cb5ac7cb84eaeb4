"""Sample data shipped with the package, so that every example runs from an empty folder.

``inerter samples --output DIR`` (or :func:`copy_samples`) puts them into a folder;
:func:`sample_path` gives one file's place inside the installed package.  The files are
small (about 1.5 MB in all) and made by :func:`make_samples`, which regenerates each one
from the package's own models with fixed seeds (``tests/test_samples.py`` checks that the
shipped files are what it makes):

==============================  ============================================================
file                            what it is
==============================  ============================================================
``rig_friction_0.1Hz_0A.csv``   a slow 0 A rig record (friction first, as in the paper's
                                identification), 1.5 cycles of 10 mm at 0.1 Hz, 250 Hz
``rig_0.5Hz_0.5A.csv``          rig records at 20 mm: 0.5 Hz and 1 Hz at 0.5 A, 1 Hz at
``rig_1Hz_0.5A.csv``            1 A (three cycles each, 1 kHz); columns ``time_s``,
``rig_1Hz_1A.csv``              ``x1_m``, ``force_N``, ``current_A``
``elcentro_1940_ns.AT2``        the shipped 1940 El Centro NS record in PEER's AT2 format
                                (in g), for ``--record FILE`` and ``--records PATTERN``
``ride.csv``                    20 s of ``inerter ride --controller skyhook`` (class C road,
                                20 m/s, seed 1) written at 500 Hz, the columns of
                                ``inerter ride --timeseries``
``mr_damper_spencer.csv``       6 s of an MR damper under band-limited (0–25 Hz) random motion and a
                                randomly switched 0/2.25 V command, made by the Spencer et
                                al. (1997) model at their published parameters with 1 %
                                force noise, in the layout and units of Dyke's real record
                                (NEES-2012-1158: ``t, A, D`` [cm], ``Y`` [V], ``fs``, ``V``
                                [cm/s], ``F`` [N]), so the same ``--columns`` map reads both
==============================  ============================================================

The rig records are the model's, not measurements: the paper publishes no data, so they
are eq. 7 at the prototype's values (b, f, k_s, c_s and F_MR(I) of
:data:`inerter.PROTOTYPE`, without the off-state viscous term: c_vis = 0, as in the
paper's eq. 7 and eq. 8, so ``SAIModel(..., viscous=0)`` reproduces them, while
``SAIModel.from_device`` adds c_vis) with what a real logger adds (1 % force noise, 2 µm
displacement noise, an 8 N load-cell offset, 20 % sampling jitter, a 2 % third harmonic
in the servo motion), exactly the records of the report's identification section.  The
real MR-damper record itself (S. Dyke, NEES-2012-1158, DOI 10.4231/D3V11VM6X) is not
shipped: get it from its publisher; ``mr_damper_spencer.csv`` stands in for it wherever an
example needs a file of that kind.
"""
from __future__ import annotations

import hashlib
from importlib import resources
from pathlib import Path

import numpy as np

from ._errors import InerterValueError

__all__ = ["SAMPLES", "sample_path", "copy_samples", "make_samples"]

#: name -> one line on what it is
SAMPLES = {
    "rig_friction_0.1Hz_0A.csv": "slow 0 A rig record (10 mm, 0.1 Hz) for the friction stage of identify",
    "rig_0.5Hz_0.5A.csv": "rig record, 20 mm at 0.5 Hz, 0.5 A (eq. 7 + logger effects)",
    "rig_1Hz_0.5A.csv": "rig record, 20 mm at 1 Hz, 0.5 A",
    "rig_1Hz_1A.csv": "rig record, 20 mm at 1 Hz, 1 A",
    "elcentro_1940_ns.AT2": "1940 El Centro NS ground acceleration, PEER AT2 format (g)",
    "ride.csv": "20 s skyhook quarter-car time series (class C, 20 m/s, seed 1), 500 Hz",
    "mr_damper_spencer.csv": "6 s MR-damper record by the Spencer (1997) model, Dyke's columns (cm, V, N)",
}

#: the rig records: name -> (current [A], amplitude [m], frequency [Hz], cycles, sample
#: rate [Hz], seed, third-harmonic fraction)
_RIG = {
    "rig_friction_0.1Hz_0A.csv": (0.0, 0.01, 0.1, 1.5, 250.0, 11, 0.0),
    "rig_0.5Hz_0.5A.csv": (0.5, 0.02, 0.5, 3.0, 1000.0, 20, 0.02),
    "rig_1Hz_0.5A.csv": (0.5, 0.02, 1.0, 3.0, 1000.0, 21, 0.02),
    "rig_1Hz_1A.csv": (1.0, 0.02, 1.0, 3.0, 1000.0, 22, 0.02),
}


def sample_path(name: str) -> Path:
    """The installed file of sample ``name`` (one of :data:`SAMPLES`)."""
    if name not in SAMPLES:
        raise InerterValueError(f"unknown sample {name!r} (choose from {', '.join(SAMPLES)}).")
    return Path(str(resources.files("inerter") / "data" / "samples" / name))


def _digest(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def copy_samples(folder, names=None) -> list:
    """Copy the sample files ``names`` (default: all) into ``folder`` (created if need
    be); return the paths written (not those already there with the same content).

    A file of the same name already there is left alone when it has the same content and
    refused otherwise (an :class:`InerterValueError` naming it, before anything is
    written).  All the files are renamed into place together
    (:func:`inerter.io.output_transaction`).
    """
    from .io import atomic_path, output_transaction

    names = list(SAMPLES) if not names else list(dict.fromkeys(names))
    sources = [sample_path(n) for n in names]
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise InerterValueError(f"--output {str(folder)!r} is a file, not a folder.")
    todo = []
    for name, src in zip(names, sources):
        dest = folder / name
        if dest.exists():
            if dest.is_dir() or _digest(dest) != _digest(src):
                raise InerterValueError(f"{dest}: exists and differs from the sample; "
                                        "move it or choose another --output.")
            continue
        todo.append((src, dest))
    with output_transaction():
        for src, dest in todo:
            with atomic_path(dest) as tmp:
                tmp.write_bytes(src.read_bytes())
    return [dest for _, dest in todo]


# ------------------------------------------------------------------ generation
def _rig_records():
    from .device import PROTOTYPE
    from .identify import synthesize_record
    from .systems import SAIModel

    d = PROTOTYPE
    out = {}
    for name, (cur, amp, freq, cycles, rate, seed, harm) in _RIG.items():
        sai = SAIModel(inertance=d.inertance, friction=d.friction,
                       mr_force=float(d.field_force(cur)), screw_stiffness=d.screw_stiffness,
                       screw_damping=d.screw_damping)
        rec = synthesize_record(sai, amplitude=amp, frequency=freq, cycles=cycles,
                                start=2.0 if freq < 0.2 else 1.3, sample_rate=rate,
                                current=cur, name=name, seed=seed, offset=8.0, jitter=0.2,
                                harmonic_distortion=harm)
        out[name] = rec
    return out


def _write_at2(path: Path) -> None:
    from .structures import el_centro

    gm = el_centro()
    acc_g = gm.acceleration / 9.80665
    dt = float(gm.time[1] - gm.time[0])
    head = ["PEER NGA STRONG MOTION DATABASE RECORD (as shipped with inerter)",
            "IMPERIAL VALLEY 05/19/40, EL CENTRO ARRAY #9, 180 (RSN 6, public domain)",
            "ACCELERATION TIME SERIES IN UNITS OF G",
            f"NPTS= {acc_g.size:7d}, DT= {dt:.4f} SEC"]
    rows = ["".join(f"{a:15.7E}" for a in acc_g[i:i + 5]) for i in range(0, acc_g.size, 5)]
    path.write_text("\n".join(head + rows) + "\n")


def _write_ride(path: Path) -> None:
    from .io import write_csv
    from .ride import run_ride

    res = run_ride(controller="skyhook", road_class="C", speed=20.0, duration=20.0, seed=1)
    df = res.to_frame().iloc[::2]  # (the run's 1 ms grid, every other sample: 500 Hz)
    write_csv(df, path, float_format="%.6g")


def _write_mr_damper(path: Path) -> None:
    from scipy.signal import butter, sosfiltfilt

    from .mrmodels import model_force

    fs, seconds = 1000.0, 6.0
    t = np.arange(int(seconds * fs)) / fs
    rng = np.random.default_rng(2019)
    # band-limited random motion as on Dyke's rig: white noise through a 4th-order
    # Butterworth low pass at 25 Hz (forward and back), 1.7 mm RMS (about 13 cm/s RMS)
    raw = sosfiltfilt(butter(4, 25.0, fs=fs, output="sos"), rng.standard_normal(t.size))
    x = 0.0017 * raw / np.std(raw)
    v = np.gradient(x, t)
    # the command switches between 0 and 2.25 V at random instants (hold 50-400 ms)
    volt = np.zeros_like(t)
    k, level = 0, 0.0
    while k < t.size:
        hold = int(rng.uniform(0.05, 0.4) * fs)
        volt[k:k + hold] = level
        k, level = k + hold, 2.25 - level
    F = model_force("spencer", {}, t, x, v, volt)
    F = F + rng.normal(0.0, 0.01 * np.max(np.abs(F)), t.size)
    lines = ['"t","A","D","Y","fs","V","F",']
    lines += [f"{t[i]:.6f},0,{x[i] * 100:.7g},{volt[i]:.4g},{fs if i == 0 else ''},"
              f"{v[i] * 100:.7g},{F[i]:.7g}," for i in range(t.size)]
    path.write_text("\n".join(lines) + "\n")


def make_samples(folder) -> list:
    """Regenerate every sample file into ``folder`` from the package's models (fixed
    seeds); return the paths.  The maintainers' way to refresh ``inerter/data/samples``
    after a model changes: ``python -c "from inerter.samples import make_samples;
    make_samples('src/inerter/data/samples')"``."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    from .io import write_record

    for name, rec in _rig_records().items():
        write_record(rec, folder / name)
    _write_at2(folder / "elcentro_1940_ns.AT2")
    _write_ride(folder / "ride.csv")
    _write_mr_damper(folder / "mr_damper_spencer.csv")
    return [folder / n for n in SAMPLES]
