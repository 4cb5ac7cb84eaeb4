"""Parameter sweeps and Monte Carlo of every system, in process or on a Dask cluster.

A sweep samples named parameters over ranges (a design of experiments: uniform random,
Latin hypercube, Sobol, or a full grid, with scipy.stats.qmc) and, for the systems with a
random excitation (``ride``, ``structure``: :mod:`inerter.sweep_systems`), runs every
sample once per seed.  The rig (``system="rig"``, the default) runs each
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
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ._errors import InerterValueError
from .device import PROTOTYPE
from .io import after_commit, atomic_path, write_csv

__all__ = ["PARAMETERS", "RESULTS", "SweepSpec", "parse_range", "parse_seeds", "samples",
           "run_chunk", "run_sweep", "load_config"]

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
    """What to sweep.

    ``system``: ``"rig"`` (default), ``"isolate"``, ``"track"``, ``"ride"`` or
    ``"structure"`` (:mod:`inerter.sweep_systems`).  ``ranges`` maps the system's numeric options to
    ``(lo, hi)`` or ``"lo:hi"`` (a single value: fixed); ``fixed`` its choices and whole
    numbers (``{"controller": "skyhook", "road_class": "C"}``).  ``seeds``: ``(first,
    last)`` inclusive, one random excitation per seed (roads, ground motions): every
    sample of the design is run once per seed, row ``i`` being sample ``i // n_seeds``
    and seed ``first + i % n_seeds``.  ``records`` (the structure only, instead of
    seeds): ground-motion files (two columns, or PEER ``.AT2``), every sample run once
    under each, for as long as the record lasts (as ``inerter structure --record``).  ``samples`` defaults to 1000 where something is
    ranged and 1 otherwise; ``duration``, ``chunk_size`` and ``model`` to the system's
    own.
    """

    ranges: dict = field(default_factory=dict)
    samples: int | None = None
    duration: float | None = None
    seed: int = 1
    design: str = "random"
    dt: float = 1e-3
    chunk_size: int | None = None
    model: str | None = None
    system: str = "rig"
    fixed: dict = field(default_factory=dict)
    seeds: tuple | None = None
    records: tuple | None = None

    def __post_init__(self):
        from .sweep_systems import resolve, system

        sys_ = system(self.system)
        if not isinstance(self.ranges, dict) or not isinstance(self.fixed, dict):
            raise InerterValueError("`ranges` and `fixed` must be mappings of option -> value.")
        ranges, fixed = resolve(self.system, self.ranges, self.fixed)
        if "current" in ranges and "mr_force" in ranges:
            raise InerterValueError("sweep either `current` or `mr_force`, not both.")
        varied = [k for k, (lo, hi) in ranges.items() if hi > lo]
        if self.samples is None:
            object.__setattr__(self, "samples", 1000 if varied else 1)
        if not isinstance(self.samples, (int, np.integer)) or self.samples <= 0:
            raise InerterValueError(f"`samples` must be a positive integer, got {self.samples!r}.")
        if self.design not in DESIGNS:
            raise InerterValueError(f"`design` must be one of {DESIGNS}, got {self.design!r}.")
        d = len(ranges)  # (the resolved ranges: those samples() lays the grid over)
        if self.design == "grid" and d and round(self.samples ** (1.0 / d)) ** d != self.samples:
            per = max(1, int(self.samples ** (1.0 / d)))
            near = sorted({per ** d, (per + 1) ** d} - {0})
            raise InerterValueError(
                f"`samples` {self.samples} is not a full grid over {d} ranges: a grid has "
                f"points-per-axis^{d} samples (e.g. {' or '.join(map(str, near))}).")
        if self.duration is None:
            object.__setattr__(self, "duration", sys_.duration)
        if not (isinstance(self.duration, (int, float)) and math.isfinite(self.duration)
                and self.duration > 0):
            raise InerterValueError(f"`duration` must be finite and positive, got "
                                    f"{self.duration!r}.")
        if not (isinstance(self.seed, (int, np.integer)) and self.seed >= 0):
            raise InerterValueError(f"`seed` must be an integer >= 0, got {self.seed!r}.")
        if self.chunk_size is None:
            object.__setattr__(self, "chunk_size", sys_.chunk_size)
        if not (isinstance(self.chunk_size, (int, np.integer)) and self.chunk_size > 0):
            raise InerterValueError(f"`chunk_size` must be a positive integer, got {self.chunk_size!r}.")
        if self.model is None:
            object.__setattr__(self, "model", sys_.models[0] if sys_.models else "ideal")
        elif sys_.models and self.model not in sys_.models:
            raise InerterValueError(f"`model` must be one of {', '.join(sys_.models)} for "
                                    f"--system {self.system}, got {self.model!r}.")
        elif not sys_.models:
            raise InerterValueError(f"--system {self.system} has no `model` option.")
        if self.seeds is not None:
            if not sys_.seeded:
                raise InerterValueError(f"--system {self.system} has no random excitation: "
                                        "`seeds` is for ride and structure.")
            object.__setattr__(self, "seeds", parse_seeds(self.seeds))
        if self.records is not None:
            if self.system != "structure":
                raise InerterValueError("`records` (ground-motion files) are for --system "
                                        "structure.")
            if self.seeds is not None:
                raise InerterValueError("give `seeds` (Kanai-Tajimi motions) or `records`, "
                                        "not both.")
            recs = [self.records] if isinstance(self.records, (str, Path)) else list(self.records)
            if not recs:
                raise InerterValueError("`records`: no ground-motion file given (an empty "
                                        "pattern?).")
            for r in recs:
                if not Path(r).is_file():
                    raise InerterValueError(f"{r}: no such ground-motion file.")
            object.__setattr__(self, "records", tuple(str(Path(r).resolve()) for r in recs))
            # (the contents, read once: the fingerprint keys every chunk's cache)
            object.__setattr__(self, "_records_sha256", [
                hashlib.sha256(Path(r).read_bytes()).hexdigest() for r in self.records])
        object.__setattr__(self, "ranges", ranges)
        object.__setattr__(self, "fixed", fixed)
        if "frequency" in ranges and self.duration * ranges["frequency"][0] < 1.0:
            raise InerterValueError("`duration` must hold at least one cycle of the lowest frequency.")
        sys_.check(self)

    @property
    def n_seeds(self) -> int:
        """Excitations per sample: the seeds, or the records (1 without either)."""
        if self.records is not None:
            return len(self.records)
        return 1 if self.seeds is None else self.seeds[1] - self.seeds[0] + 1

    @property
    def n_rows(self) -> int:
        """Rows of the sweep: every sample once per seed."""
        return self.samples * self.n_seeds

    def draws(self, rows: np.ndarray):
        """Rows ``rows`` as ``(sample, excitation)``: the design sample of each, and its
        seed, or its index into ``records`` (None: neither is swept)."""
        rows = np.asarray(rows)
        which = rows // self.n_seeds
        if self.records is not None:
            return which, rows % self.n_seeds
        if self.seeds is not None:
            return which, self.seeds[0] + rows % self.n_seeds
        return which, None

    def fingerprint(self) -> str:
        d = asdict(self)
        d.pop("chunk_size")
        for k, default in (("system", "rig"), ("fixed", {}), ("seeds", None),
                           ("records", None)):
            if d[k] == default:  # (a rig sweep's print as it was before systems)
                d.pop(k)
        if self.records:  # (the records' contents, not only their names)
            d["records_sha256"] = self._records_sha256
        return hashlib.sha256(json.dumps(d, sort_keys=True, default=list).encode()).hexdigest()[:16]


def parse_seeds(text) -> tuple[int, int]:
    """``"A:B"`` (A to B inclusive), ``"A"`` or ``(A, B)``: the seeds of a sweep."""
    if isinstance(text, (tuple, list)) and len(text) == 2:
        parts = [str(v) for v in text]
    else:
        parts = str(text).split(":")
    try:
        vals = [int(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) == 1:
        vals = vals * 2
    if len(vals) != 2:
        raise InerterValueError(f"`seeds` must be A:B (whole numbers, A to B inclusive), got "
                                f"{text!r}.")
    a, b = vals
    if a < 0 or b < a:
        raise InerterValueError(f"`seeds` {text!r} is an empty or reversed range (A:B with "
                                "0 <= A <= B).")
    return a, b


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
    """Run rows ``start .. stop-1`` of the sweep; returns the result columns.

    ``threads``: compiled threads to use (on a Dask worker: its own thread count, so that
    workers sharing a machine do not oversubscribe its cores).  Row ``i`` is sample
    ``i // n_seeds`` of the design with seed ``seeds[0] + i % n_seeds``; each system
    runs its rows as :mod:`inerter.sweep_systems` says.
    """
    from .sweep_systems import system

    if threads:
        from .engine._jit import JIT_ENABLED

        if JIT_ENABLED:
            import numba

            numba.set_num_threads(max(1, min(int(threads), numba.config.NUMBA_NUM_THREADS)))
    sys_ = system(spec.system)
    n = stop - start
    if n <= 0:
        return {k: np.zeros(0) for k in sys_.result_columns(spec)}
    allv = _cached_samples(spec)
    which, seeds = spec.draws(np.arange(start, stop))  # (record indices where seeds would be)
    vals = {k: v[which] for k, v in allv.items()}
    if seeds is None and sys_.seeded:  # (a seeded system without --seeds: the seed 1)
        seeds = np.ones(n, dtype=np.int64)
    return sys_.run(spec, vals, seeds, n)


def run_rig_rows(spec: SweepSpec, vals: dict, seeds, n: int) -> dict:
    """The rig's rows (``vals``: sampled values per row).

    The nonlinear model goes through :func:`inerter.engine.core.steady_cycle` (the
    batched exact kernel, results integrated exactly over the last cycle): one packed
    network with the sampled amplitude, frequency, Coulomb bound and (when swept) the
    device's inertance and screw parameters written in, no network built per sample.  The
    ideal model (no free node) runs on the Runge-Kutta batch and the recorded series.
    """
    from .engine.core import simulate_batch, steady_cycle
    from .systems import RigSetup, rig_network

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
    n = spec.n_rows
    return [(s, min(n, s + spec.chunk_size)) for s in range(0, n, spec.chunk_size)]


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
    from .sweep_systems import system

    sys_ = system(spec.system)
    results = sys_.result_columns(spec)
    n_rows = spec.n_rows
    per_run = spec.duration / spec.dt
    check_steps(per_run * (spec.chunk_size if scheduler else n_rows),
                f"a sweep of {n_rows} runs of {spec.duration:g} s" if not scheduler else
                f"a chunk of {spec.chunk_size} runs of {spec.duration:g} s",
                "fewer samples or a shorter duration" + ("" if scheduler else
                                                         ", or a Dask cluster (--scheduler)"))

    # the assembled table: every sample's parameters and results, about three copies
    check_memory(3.0 * 8.0 * n_rows * (len(results) + len(sys_.options) + 2),
                 f"a sweep of {n_rows} rows",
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
    # assemble in row order
    res = {k: [] for k in results}
    for a, _ in chunks:
        with np.load(parts / f"chunk_{a:09d}.npz") as z:
            for k in results:
                res[k].append(z[k])
    vals = samples(spec)
    which, draw = spec.draws(np.arange(n_rows))
    cols = {sys_.options[n].column: vals[n][which] for n in sorted(vals)}
    lead = {"sample": which}
    if spec.seeds is not None:
        lead["seed"] = draw
    if spec.records is not None:
        lead["record_index"] = draw
        if out.suffix.lower() == ".csv":
            lead["record"] = [Path(spec.records[k]).name for k in draw]
    if out.suffix.lower() == ".csv":  # (the fixed choices too: the file says what it ran)
        cols.update({sys_.options[k].column: [v] * n_rows for k, v in sorted(spec.fixed.items())})
    df = pd.DataFrame({**lead, **cols, **{k: np.concatenate(v) for k, v in res.items()}})
    if out.suffix.lower() == ".csv":
        write_csv(df, out, float_format="%.10g")
    else:
        _write_netcdf(df, spec, out, results)
    def drop_parts():  # once the result is in place
        for f in parts.iterdir():
            f.unlink()
        parts.rmdir()

    after_commit(drop_parts)
    df.attrs["wall_time_s"] = wall
    return df


def _write_netcdf(df, spec, path, results):
    """The sweep as netCDF: results as variables with units, the sampled options (and the
    sample and seed of each row) as coordinates, the fixed choices as attributes.  A rig
    sweep's dimension is ``sample``; a seeded system's ``row``."""
    import xarray as xr

    from .sweep_systems import system

    sys_ = system(spec.system)
    dim = "sample" if spec.seeds is None and spec.records is None else "row"
    coords = {dim: df["sample"].to_numpy() if dim == "sample" else np.arange(len(df))}
    if dim == "row":
        coords["sample"] = (dim, df["sample"].to_numpy())
        for key in ("seed", "record_index"):
            if key in df:
                coords[key] = (dim, df[key].to_numpy())
    for n in sorted(spec.ranges):
        o = sys_.options[n]
        coords[o.column] = (dim, df[o.column].to_numpy(), {"units": o.unit})
    ds = xr.Dataset(
        {k: (dim, df[k].to_numpy(), {"units": u}) for k, u in results.items()},
        coords=coords,
        attrs={"title": f"inerter {spec.system} sweep", "system": spec.system,
               "design": spec.design, "seed": spec.seed, "duration_s": spec.duration,
               "model": spec.model, "results": sys_.what,
               **({"records": "; ".join(Path(r).name for r in spec.records)}
                  if spec.records else {}),
               **{sys_.options[k].column: v for k, v in sorted(spec.fixed.items())}},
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
    from .sweep_systems import systems

    allowed = {"samples", "duration", "seed", "design", "scheduler", "output", "chunk_size",
               "model", "system", "seeds", "records"}
    for sys_ in systems().values():  # (whether the system has it: SweepSpec says)
        allowed |= set(sys_.options)
    unknown = sorted(set(sw) - allowed)
    if unknown:
        raise InerterValueError(f"{p}: unknown key(s) in [sweep]: {unknown}.")
    return sw
