"""Parameter sweeps and Monte Carlo of the rig, in process or on a Dask cluster.

A sweep samples named parameters over ranges (a design of experiments: uniform random,
Latin hypercube, Sobol, or a full grid, with scipy.stats.qmc), runs the rig for each
sample with the batched exact kernel (:func:`inerter.engine.core.steady_cycle`, runs
side by side in vectorised lanes on every core, no time series kept), and keeps per run
the steady-state results over the last full excitation cycle, integrated on the exact
flow: ``peak_force_N``, ``rms_force_N``, ``dissipated_energy_J`` and
``equivalent_inertance_kg`` (least-squares F ≈ b·ẍ1 over the cycle).

Work is split in chunks; every finished chunk is saved atomically beside the output
(``OUTPUT.parts/``), so a killed sweep resumes from its finished chunks with nothing lost
or duplicated.  The same seed gives the same samples and results, in process or on Dask.
"""
from __future__ import annotations

import hashlib
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ._errors import InerterValueError
from .device import PROTOTYPE
from .io import after_commit, atomic_path, write_csv

__all__ = ["PARAMETERS", "RESULTS", "SweepSpec", "parse_range", "samples", "run_chunk",
           "run_sweep", "load_config"]

#: Sweepable parameters: name -> (column name, unit, default value).
PARAMETERS = {
    "amplitude": ("amplitude_m", "m", 0.02),
    "frequency": ("frequency_Hz", "Hz", 1.0),
    "mr_force": ("mr_force_N", "N", 1000.0),
    "friction": ("friction_N", "N", PROTOTYPE.friction),
    "current": ("current_A", "A", None),
    "inertance": ("inertance_kg", "kg", PROTOTYPE.inertance),
    "screw_stiffness": ("screw_stiffness_N_per_m", "N/m", PROTOTYPE.screw_stiffness),
    "screw_damping": ("screw_damping_Ns_per_m", "N s/m", PROTOTYPE.screw_damping),
}
RESULTS = {"peak_force_N": "N", "rms_force_N": "N", "dissipated_energy_J": "J",
           "equivalent_inertance_kg": "kg", "status": "1"}
DESIGNS = ("random", "lhs", "sobol", "grid")


def parse_range(name: str, text) -> tuple[float, float]:
    """``"lo:hi"`` or a single value ``"v"`` (lo = hi)."""
    if isinstance(text, (int, float)):
        lo = hi = float(text)
    else:
        parts = str(text).split(":")
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise InerterValueError(f"`{name}` must be a number or LO:HI, got {text!r}.") from None
        if len(vals) == 1:
            lo = hi = vals[0]
        elif len(vals) == 2:
            lo, hi = vals
        else:
            raise InerterValueError(f"`{name}` must be a number or LO:HI, got {text!r}.")
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise InerterValueError(f"`{name}` must be finite, got {text!r}.")
    if hi < lo:
        raise InerterValueError(f"`{name}`: empty range {text!r} (high below low).")
    if lo < 0:
        raise InerterValueError(f"`{name}` must be >= 0, got {text!r}.")
    if name in ("amplitude", "frequency", "screw_stiffness", "inertance") and lo <= 0:
        raise InerterValueError(f"`{name}` must be > 0, got {text!r}.")
    if name == "current" and hi > PROTOTYPE.coil.max_current:
        raise InerterValueError(f"`current` must be <= {PROTOTYPE.coil.max_current} A, got {text!r}.")
    return lo, hi


@dataclass(frozen=True)
class SweepSpec:
    """What to sweep.  ``ranges`` maps parameter names to ``(lo, hi)``."""

    ranges: dict
    samples: int = 1000
    duration: float = 10.0
    seed: int = 1
    design: str = "random"
    dt: float = 1e-3
    chunk_size: int = 10000
    model: str = "nonlinear"

    def __post_init__(self):
        unknown = sorted(set(self.ranges) - set(PARAMETERS))
        if unknown:
            raise InerterValueError(f"unknown sweep parameter(s) {unknown}; known: {sorted(PARAMETERS)}.")
        if "current" in self.ranges and "mr_force" in self.ranges:
            raise InerterValueError("sweep either `current` or `mr_force`, not both.")
        if not isinstance(self.samples, (int, np.integer)) or self.samples <= 0:
            raise InerterValueError(f"`samples` must be a positive integer, got {self.samples!r}.")
        if self.design not in DESIGNS:
            raise InerterValueError(f"`design` must be one of {DESIGNS}, got {self.design!r}.")
        if not (math.isfinite(self.duration) and self.duration > 0):
            raise InerterValueError(f"`duration` must be finite and positive, got "
                                    f"{self.duration!r}.")
        if not (isinstance(self.seed, (int, np.integer)) and self.seed >= 0):
            raise InerterValueError(f"`seed` must be an integer >= 0, got {self.seed!r}.")
        if not (isinstance(self.chunk_size, (int, np.integer)) and self.chunk_size > 0):
            raise InerterValueError(f"`chunk_size` must be a positive integer, got {self.chunk_size!r}.")
        fixed = {k: parse_range(k, v) for k, v in self.ranges.items()}
        object.__setattr__(self, "ranges", fixed)
        if "frequency" in fixed and self.duration * fixed["frequency"][0] < 1.0:
            raise InerterValueError("`duration` must hold at least one cycle of the lowest frequency.")

    def fingerprint(self) -> str:
        d = asdict(self)
        d.pop("chunk_size")
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]


def samples(spec: SweepSpec) -> dict:
    """The sampled parameter values (``{name: array}``), reproducible from the seed."""
    names = sorted(spec.ranges)
    d = len(names)
    n = spec.samples
    if d == 0:
        u = np.zeros((n, 0))
    elif spec.design == "random":
        u = np.random.default_rng(spec.seed).random((n, d))
    elif spec.design == "lhs":
        from scipy.stats import qmc  # (scipy.stats takes 1.5 s to import: only when used)

        u = qmc.LatinHypercube(d=d, seed=spec.seed).random(n)
    elif spec.design == "sobol":
        import warnings

        from scipy.stats import qmc

        with warnings.catch_warnings():  # balance needs n = 2^m; any n is still a valid design
            warnings.simplefilter("ignore", UserWarning)
            u = qmc.Sobol(d=d, scramble=True, seed=spec.seed).random(n)
    else:
        per = max(1, int(round(n ** (1.0 / d))))
        axes = [np.linspace(0, 1, per) if per > 1 else np.array([0.5]) for _ in range(d)]
        u = np.array(np.meshgrid(*axes, indexing="ij")).reshape(d, -1).T
    out = {}
    for k, name in enumerate(names):
        lo, hi = spec.ranges[name]
        out[name] = lo + (hi - lo) * u[:, k]
    return out


def _sai_for(values: dict, k: int, model: str):
    from .systems import SAIModel

    def get(name):
        if name in values:
            return float(values[name][k])
        return PARAMETERS[name][2]

    if "current" in values:
        sai = SAIModel.from_device(PROTOTYPE, current=get("current"), model=model)
        return SAIModel(inertance=get("inertance"), friction=get("friction"), mr_force=sai.mr_force,
                        viscous=sai.viscous, screw_stiffness=get("screw_stiffness"),
                        screw_damping=get("screw_damping"), model=model)
    return SAIModel(inertance=get("inertance"), friction=get("friction"), mr_force=get("mr_force"),
                    screw_stiffness=get("screw_stiffness"), screw_damping=get("screw_damping"),
                    model=model)


def _metrics(res, frequency: float) -> tuple:
    """Results over the last full cycle of one run."""
    t = res.time
    period = 1.0 / frequency
    m = t >= t[-1] - period - 1e-9
    idx = np.flatnonzero(m)
    F = res.transmitted_force()[m]
    a = res.node("x1")[2][m]
    e = res.energy
    diss = (e["damping_J"][idx[-1]] + e["friction_J"][idx[-1]]) - (e["damping_J"][idx[0]] + e["friction_J"][idx[0]])
    den = float(a[:-1] @ a[:-1])
    beq = float(F[:-1] @ a[:-1]) / den if den > 0 else float("nan")
    return (float(np.max(np.abs(F))), float(np.sqrt(np.mean(F[:-1] ** 2))), float(diss), beq,
            int(res.status))


#: device parameters that enter the structural matrices, and their ``vary`` names
_STRUCTURAL = {"inertance": "sai.inerter.b", "screw_stiffness": "sai.screw_k.k",
               "screw_damping": "sai.screw_c.c"}
_SAMPLES: dict = {}


def _cached_samples(spec: SweepSpec) -> dict:
    """The design, made once per process (a Dask worker or this one) and reused by every
    chunk: a 10^6-sample Latin hypercube takes a good fraction of a second."""
    key = spec.fingerprint()
    if key not in _SAMPLES:
        if len(_SAMPLES) >= 4:
            _SAMPLES.pop(next(iter(_SAMPLES)))
        _SAMPLES[key] = samples(spec)
    return _SAMPLES[key]


def run_chunk(spec: SweepSpec, start: int, stop: int, *, threads: int | None = None) -> dict:
    """Run samples ``start .. stop-1`` of the sweep; returns the result columns.

    ``threads``: compiled threads to use (on a Dask worker: its own thread count, so that
    workers sharing a machine do not oversubscribe its cores).

    The nonlinear model goes through :func:`inerter.engine.core.steady_cycle` (the
    batched exact kernel, results integrated exactly over the last cycle): one packed
    network with the sampled amplitude, frequency, Coulomb bound and (when swept) the
    device's inertance and screw parameters written in, no network built per sample.  The
    ideal model (no free node) runs on the Runge-Kutta batch and the recorded series.
    """
    from .engine.core import simulate_batch, steady_cycle
    from .systems import RigSetup, rig_network

    if threads:
        from .engine._jit import JIT_ENABLED

        if JIT_ENABLED:
            import numba

            numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    allv = _cached_samples(spec)
    vals = {k: v[start:stop] for k, v in allv.items()}
    n = stop - start
    if n <= 0:
        return {k: np.zeros(0) for k in RESULTS}

    def col(name):
        if name in vals:
            return np.asarray(vals[name], dtype=float)
        return np.full(n, float(PARAMETERS[name][2]))

    amp, freq = col("amplitude"), col("frequency")
    if spec.model == "ideal":
        nets = [rig_network(RigSetup(amplitude=float(amp[k]), frequency=float(freq[k]),
                                     sai=_sai_for(vals, k, spec.model))) for k in range(n)]
        out = {k: [] for k in RESULTS}
        for b0 in range(0, n, 64):
            batch = simulate_batch(nets[b0:b0 + 64], duration=spec.duration, dt=spec.dt)
            for res, fr in zip(batch, freq[b0:b0 + 64]):
                for key, v in zip(RESULTS, _metrics(res, float(fr))):
                    out[key].append(v)
        return {k: np.asarray(v) for k, v in out.items()}
    # one network, the sampled values written into its packed arrays (structural ones
    # too: no network is built per sample)
    fixed = {k: v for k, v in vals.items() if k not in _STRUCTURAL}
    template = rig_network(RigSetup(amplitude=float(amp[0]), frequency=float(freq[0]),
                                    sai=_sai_for(fixed, 0, spec.model)))
    if "current" in vals:
        mr = np.asarray(PROTOTYPE.field_force(col("current")), dtype=float)
    else:
        mr = col("mr_force")
    vary = {"x1.amplitude": amp, "x1.frequency": freq, "sai.friction.bound": col("friction") + mr}
    vary.update({key: col(p) for p, key in _STRUCTURAL.items() if p in vals})
    res = steady_cycle(template, vary=vary, duration=spec.duration, dt=spec.dt,
                       window=1.0 / freq, reference="x1")
    return {k: np.asarray(res[k], dtype=float if k != "status" else np.int64) for k in RESULTS}


def _chunks(spec):
    return [(s, min(spec.samples, s + spec.chunk_size)) for s in range(0, spec.samples, spec.chunk_size)]


def run_sweep(spec: SweepSpec, output, *, scheduler: str | None = None, progress=None):
    """Run the sweep and write ``output`` (``.csv`` or ``.nc``); returns a DataFrame.

    ``scheduler``: a Dask scheduler address (``tcp://host:port``) to run the chunks on
    a cluster; in process otherwise.  ``progress(done, total)`` is called per chunk.
    """
    import pandas as pd

    out = Path(output)
    if out.suffix.lower() not in (".csv", ".nc"):
        raise InerterValueError(f"output {str(out)!r} must end in .csv or .nc.")
    from ._limits import check_memory, check_steps

    per_run = spec.duration / spec.dt
    check_steps(per_run * (spec.chunk_size if scheduler else spec.samples),
                f"a sweep of {spec.samples} runs of {spec.duration:g} s" if not scheduler else
                f"a chunk of {spec.chunk_size} runs of {spec.duration:g} s",
                "fewer samples or a shorter duration" + ("" if scheduler else
                                                         ", or a Dask cluster (--scheduler)"))

    # the assembled table: every sample's parameters and results, about three copies
    check_memory(3.0 * 8.0 * spec.samples * (len(RESULTS) + len(PARAMETERS) + 1),
                 f"a sweep of {spec.samples} samples",
                 "split it into several sweeps (each its own --output), or run the chunks "
                 "on a Dask cluster and keep the parts")
    parts = out.with_name(out.name + ".parts")
    meta = parts / "spec.json"
    fp = spec.fingerprint()
    if meta.exists():
        old = json.loads(meta.read_text()).get("fingerprint")
        if old != fp:
            raise InerterValueError(f"{parts} holds chunks of a different sweep; remove it or "
                                    "use another output name.")
    client = None
    if scheduler:  # (reached before anything is written: a sweep that cannot start
        try:       # leaves no .parts/ behind)
            from distributed import Client, as_completed
        except ImportError:  # pragma: no cover
            raise InerterValueError("a --scheduler needs dask.distributed (pip install 'dask[distributed]').") from None
        try:
            client = Client(scheduler, timeout="5s")
        except (OSError, TimeoutError) as exc:
            raise InerterValueError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}.") from None
    if not meta.exists():
        parts.mkdir(parents=True, exist_ok=True)
        with atomic_path(meta, defer=False) as tmp:
            tmp.write_text(json.dumps({"fingerprint": fp, "spec": asdict(spec)}, default=list))
    chunks = _chunks(spec)
    todo = [c for c in chunks if not (parts / f"chunk_{c[0]:09d}.npz").exists()]
    done = len(chunks) - len(todo)
    if progress:
        progress(done, len(chunks))

    def save(c, res):  # (each chunk lands at once, transaction or not: it is the resume)
        with atomic_path(parts / f"chunk_{c[0]:09d}.npz", suffix=".npz", defer=False) as tmp:
            np.savez(tmp, **res)

    t0 = time.perf_counter()
    if client is not None:
        try:
            info = client.scheduler_info().get("workers", {})
            per = min((w.get("nthreads", 1) for w in info.values()), default=1)
            futs = {client.submit(run_chunk, spec, a, b, threads=per, pure=False): (a, b)
                    for a, b in todo}
            for fut in as_completed(futs):
                save(futs[fut], fut.result())
                done += 1
                if progress:
                    progress(done, len(chunks))
        finally:
            client.close()
    else:
        for c in todo:
            save(c, run_chunk(spec, *c))
            done += 1
            if progress:
                progress(done, len(chunks))
    wall = time.perf_counter() - t0
    # assemble in sample order
    res = {k: [] for k in RESULTS}
    for a, _ in chunks:
        with np.load(parts / f"chunk_{a:09d}.npz") as z:
            for k in RESULTS:
                res[k].append(z[k])
    vals = samples(spec)
    cols = {PARAMETERS[n][0]: vals[n] for n in sorted(vals)}
    df = pd.DataFrame({"sample": np.arange(spec.samples), **cols,
                       **{k: np.concatenate(v) for k, v in res.items()}})
    if out.suffix.lower() == ".csv":
        write_csv(df, out, float_format="%.10g")
    else:
        _write_netcdf(df, spec, out)
    def drop_parts():  # once the result is in place
        for f in parts.iterdir():
            f.unlink()
        parts.rmdir()

    after_commit(drop_parts)
    df.attrs["wall_time_s"] = wall
    return df


def _write_netcdf(df, spec, path):
    import xarray as xr

    ds = xr.Dataset(
        {k: ("sample", df[k].to_numpy(), {"units": u}) for k, u in RESULTS.items()},
        coords={"sample": df["sample"].to_numpy(),
                **{PARAMETERS[n][0]: ("sample", df[PARAMETERS[n][0]].to_numpy(),
                                      {"units": PARAMETERS[n][1]}) for n in sorted(spec.ranges)}},
        attrs={"title": "inerter rig sweep", "design": spec.design, "seed": spec.seed,
               "duration_s": spec.duration, "model": spec.model,
               "results": "over the last full excitation cycle"},
    )
    with atomic_path(path, suffix=".nc") as tmp:
        ds.to_netcdf(tmp, engine="scipy")


def load_config(path) -> dict:
    """Read the ``[sweep]`` table of a TOML file, strictly (unknown keys are errors)."""
    import tomllib

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise InerterValueError(f"{p}: no such file.") from None
    except (OSError, ValueError) as exc:  # (TOML and UTF-8 errors are ValueErrors)
        raise InerterValueError(f"{p}: not valid TOML ({' '.join(str(exc).split())}).") from None
    if set(data) != {"sweep"}:
        extra = sorted(set(data) - {"sweep"})
        raise InerterValueError(f"{p}: expected one [sweep] table" + (f", found {extra}" if extra else "") + ".")
    sw = dict(data["sweep"])
    allowed = set(PARAMETERS) | {"samples", "duration", "seed", "design", "scheduler", "output",
                                 "chunk_size", "model"}
    unknown = sorted(set(sw) - allowed)
    if unknown:
        raise InerterValueError(f"{p}: unknown key(s) in [sweep]: {unknown}.")
    return sw
