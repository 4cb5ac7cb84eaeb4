"""Files in and out.

Every write is atomic: a temporary file beside its target, then a rename, so an
interrupted run never leaves a half-written result and an existing file is only replaced
by a complete one.  Inside :func:`output_transaction` (every command of the CLI runs in
one) the renames wait until the whole command has succeeded: a command that fails late
leaves every old file as it was.  ``-`` is standard output and a device file (e.g.
``/dev/null``) is written to, never replaced.  Files get the permissions the umask gives.
"""
from __future__ import annotations

import contextlib
import contextvars
import os
import shutil
import signal
import sys
import tempfile
from pathlib import Path

from ._errors import InerterValueError

__all__ = ["atomic_path", "output_transaction", "check_paths", "after_commit", "dumps_json",
           "write_csv",
           "write_text", "save_figure", "Record", "read_record", "write_record"]

_ACTIVE: contextvars.ContextVar = contextvars.ContextVar("inerter_outputs", default=None)


def _umask_mode() -> int:
    """The mode a new regular file gets under the process's umask (0644 under 022)."""
    old = os.umask(0o022)
    os.umask(old)
    return 0o666 & ~old


def _special(path: Path) -> bool:
    """``-`` (standard output) or an existing non-regular file (a device, a FIFO)."""
    if str(path) == "-":
        return True
    try:
        return path.exists() and not path.is_file() and not path.is_dir()
    except OSError:
        return False


def _place(tmp: str, path: Path) -> None:
    """Put a finished temporary onto its target: a rename, or a copy into standard
    output or a device (which must not be replaced by a regular file)."""
    if str(path) == "-":
        with open(tmp, "rb") as src:
            sys.stdout.flush()
            shutil.copyfileobj(src, sys.stdout.buffer)
            sys.stdout.buffer.flush()
        os.unlink(tmp)
    elif _special(path):
        with open(tmp, "rb") as src, open(path, "wb") as dst:
            shutil.copyfileobj(src, dst)
        os.unlink(tmp)
    else:
        os.replace(tmp, path)


class _Transaction:
    """The writes of one command: finished temporaries waiting for their rename."""

    def __init__(self):
        self.pending: list[tuple[str, Path]] = []
        self.after: list = []
        self.stack = None  # (holds the SIGTERM handler once a temporary waits)
        self.armed = False

    def hold(self, tmp: str, path: Path) -> None:
        """Keep a finished temporary for the commit (SIGTERM now unwinds)."""
        if not self.armed and self.stack is not None:
            self.stack.enter_context(_sigterm_unwinds())
            self.armed = True
        self.pending.append((tmp, path))

    def commit(self) -> None:
        for tmp, path in self.pending:
            _place(tmp, path)
        self.pending.clear()
        for fn in self.after:
            fn()

    def discard(self) -> None:
        for tmp, _ in self.pending:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
        self.pending.clear()


def after_commit(fn) -> None:
    """Run ``fn()`` once the current command's outputs are in place (now, outside an
    :func:`output_transaction`): e.g. removing what a result was assembled from."""
    tx = _ACTIVE.get()
    if tx is None:
        fn()
    else:
        tx.after.append(fn)


def _terminate(signum, frame):  # SIGTERM: unwind like Ctrl-C, so temporaries are removed
    raise SystemExit(128 + signum)


_UNWIND_DEPTH = 0  # nesting of _sigterm_unwinds (the handler is set at 0 -> 1)
_UNWIND_OLD: list = []  # the handler it replaced


@contextlib.contextmanager
def _sigterm_unwinds():
    """While temporaries exist, SIGTERM unwinds the stack (removing them) instead of
    killing the process on the spot.  Only then: a handler cannot run inside a compiled
    kernel, and a kill must still stop a long computation that has written nothing."""
    global _UNWIND_DEPTH
    if _UNWIND_DEPTH == 0:
        with contextlib.suppress(ValueError):  # (only the main thread may set handlers)
            _UNWIND_OLD[:] = [signal.signal(signal.SIGTERM, _terminate)]
    _UNWIND_DEPTH += 1
    try:
        yield
    finally:
        _UNWIND_DEPTH -= 1
        if _UNWIND_DEPTH == 0 and _UNWIND_OLD:
            signal.signal(signal.SIGTERM, _UNWIND_OLD.pop())


@contextlib.contextmanager
def output_transaction():
    """Defer the renames of every :func:`atomic_path` inside until the block has
    succeeded; on any failure (an exception, Ctrl-C, SIGTERM once a temporary exists)
    remove the temporaries and leave every target as it was."""
    tx = _Transaction()
    token = _ACTIVE.set(tx)
    try:
        with contextlib.ExitStack() as stack:
            tx.stack = stack
            yield tx
            tx.commit()
    except BaseException:
        tx.discard()
        raise
    finally:
        _ACTIVE.reset(token)


def _real(path) -> str:
    return os.path.realpath(os.fspath(path))


def check_paths(outputs: dict, inputs: dict | None = None, *, folders=(), figures=()) -> None:
    """Refuse, before any work, outputs that would clobber an input or each other.

    ``outputs`` and ``inputs`` map an option's name (``"--output"``) to a path, a list of
    paths or None.  An output is refused when it is (after resolving links) one of the
    inputs or another output, when it is an existing folder (except the names in
    ``folders``, which are folders), when a folder output is an existing file, and, for
    the names in ``figures``, when its suffix is not an image format matplotlib writes.
    ``-`` and device files are exempt from the sameness checks.
    """
    def items(mapping):
        for name, value in (mapping or {}).items():
            if value is None:
                continue
            for p in (value if isinstance(value, (list, tuple)) else [value]):
                yield name, Path(p)

    seen: dict[str, str] = {}
    ins = {_real(p): (name, p) for name, p in items(inputs)}
    for name, p in items(outputs):
        if _special(p):
            continue
        real = _real(p)
        if real in ins:
            iname, ip = ins[real]
            raise InerterValueError(f"{name} {str(p)!r} is the input {iname} "
                                    f"{str(ip)!r}: an output never replaces an input.")
        if real in seen:
            raise InerterValueError(f"{seen[real]} and {name} are the same file {str(p)!r}.")
        seen[real] = name
        if name in folders:
            if p.exists() and not p.is_dir():
                raise InerterValueError(f"{name} {str(p)!r} is a file, not a folder.")
        elif p.is_dir():
            raise InerterValueError(f"{name} {str(p)!r} is a folder, not a file.")
        if name in figures:
            _figure_format(p, name)


def _figure_format(path: Path, name: str = "") -> str:
    from matplotlib.backend_bases import FigureCanvasBase

    fmt = path.suffix.lstrip(".").lower() or "png"
    known = FigureCanvasBase.get_supported_filetypes()
    if fmt not in known:
        raise InerterValueError(f"{name + ' ' if name else ''}{path}: unknown image format "
                                f"{fmt!r} (use one of "
                                f"{', '.join(sorted(known))}).")
    return fmt


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None, *, defer: bool = True):
    """Yield a temporary path beside ``path``; put it onto ``path`` on success.

    Inside an :func:`output_transaction` (and with ``defer``) the rename waits for the
    transaction's end.  ``-`` and device files are copied into, not replaced."""
    path = Path(path)
    special = _special(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not special:
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InerterValueError(f"cannot create folder {str(parent)!r}: "
                                    f"{exc.strerror}.") from None
        if path.is_dir():
            raise InerterValueError(f"output {str(path)!r} is a folder, not a file.")
    name = "stdout" if str(path) == "-" else path.name
    with _sigterm_unwinds():
        fd, tmp = tempfile.mkstemp(dir=None if special else parent, prefix=f".{name}.",
                                   suffix=suffix or path.suffix)
        os.close(fd)
        try:
            yield Path(tmp)
            os.chmod(tmp, _umask_mode())
            tx = _ACTIVE.get()
            if tx is not None and defer:
                tx.hold(tmp, path)
            else:
                _place(tmp, path)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise


def write_csv(frame, path, *, float_format: str = "%.9g") -> Path:
    """Write a DataFrame as CSV (no index), atomically.

    The text is pandas' ``to_csv(index=False, float_format=...)`` (NaN as an empty
    field); a frame of numbers only is formatted row by row with one ``%`` format,
    about 2.5 times faster (a 10⁶-run sweep spends seconds here)."""
    with atomic_path(path) as tmp:
        if (isinstance(float_format, str) and frame.columns.nlevels == 1
                and frame.columns.is_unique
                and all(frame[c].dtype.kind in "fiu" for c in frame.columns)):
            _numeric_csv(frame, tmp, float_format)
        else:
            frame.to_csv(tmp, index=False, float_format=float_format)
    return Path(path)


_CSV_ROWS = 65536  # rows formatted at a time (bounded memory for any length)


def _numeric_csv(frame, path, float_format):
    """:func:`write_csv` for numeric columns: the header from pandas, then the rows."""
    header = frame.head(0).to_csv(index=False)
    nl = header[len(header.rstrip("\r\n")):] or "\n"
    arrays = [frame[c].to_numpy() for c in frame.columns]
    floats = [a.dtype.kind == "f" for a in arrays]
    na = '""' if len(arrays) == 1 else ""  # (a lone empty field is quoted, as pandas does)
    with open(path, "w", encoding="utf-8", newline="") as f:
        f.write(header)
        for i in range(0, len(frame), _CSV_ROWS):
            cols, fmts = [], []
            for a, is_f in zip(arrays, floats):
                part = a[i:i + _CSV_ROWS]
                if is_f and _np.isnan(part).any():  # pandas writes NaN as an empty field
                    cols.append([na if v != v else float_format % v for v in part.tolist()])
                    fmts.append("%s")
                else:
                    cols.append(part.tolist())
                    fmts.append(float_format if is_f else "%d")
            fmt = ",".join(fmts) + nl
            f.writelines([fmt % row for row in zip(*cols)])


def _nonfinite(obj, where=""):
    """The first key path whose value is a float that is not finite (None if none)."""
    import math

    if isinstance(obj, float):
        return None if math.isfinite(obj) else (where or "the value", obj)
    if isinstance(obj, dict):
        for k, v in obj.items():
            hit = _nonfinite(v, f"{where}.{k}" if where else str(k))
            if hit:
                return hit
    if isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            hit = _nonfinite(v, f"{where}[{i}]")
            if hit:
                return hit
    return None


def dumps_json(obj, what: str = "the result", default=None) -> str:
    """``obj`` as indented JSON; a NaN or infinity anywhere is an error naming its key
    (a number that overflowed or is undefined is never written as a result; a value that
    can be undefined is written as ``null`` with a note by its producer).  ``default``
    as in :func:`json.dumps` (e.g. numpy scalars to numbers)."""
    import json

    hit = _nonfinite(obj)
    if hit:
        raise InerterValueError(f"{what}: {hit[0]} is {hit[1]!r}, not a finite number; "
                                "check the inputs that produce it.")
    return json.dumps(obj, indent=2, allow_nan=False, default=default)


def write_text(text: str, path) -> Path:
    """Write text (UTF-8), atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_figure(fig, path, **kwargs) -> Path:
    """Save a matplotlib figure, atomically; the format follows the suffix."""
    path = Path(path)
    fmt = _figure_format(path)
    held = _idle_layout_engine(fig)
    try:
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, **kwargs)
    finally:
        if held is not None:
            fig.set_layout_engine(held)
    return path


def _idle_layout_engine(fig):
    """Take off (and return, to put back) the do-nothing layout engine ``tight_layout``
    leaves on a figure: with any engine set ``savefig`` draws the whole figure once more
    before it draws it for the file (the same bytes, in 0.85 of the time without it)."""
    import matplotlib as mpl
    from matplotlib.layout_engine import PlaceHolderLayoutEngine

    engine = fig.get_layout_engine()
    if (not isinstance(engine, PlaceHolderLayoutEngine) or mpl.rcParams["figure.autolayout"]
            or mpl.rcParams["figure.constrained_layout.use"]):
        return None  # (with those set, no engine would mean a new one)
    fig.set_layout_engine(None)
    return engine


# --------------------------------------------------------------------------- records
import csv as _csv
import math as _math
from dataclasses import dataclass as _dataclass

import numpy as _np

REQUIRED_COLUMNS = ("time_s", "x1_m", "force_N")
MIN_SAMPLES = 50
#: The canonical columns of a record (what ``columns=`` maps a file's columns onto):
#: name -> what it is.  ``displacement_m`` is another name of ``x1_m``.
RECORD_COLUMNS = {
    "time_s": "time [s]",
    "x1_m": "displacement of the driven end [m]",
    "velocity_m_s": "its velocity [m/s]",
    "force_N": "measured force [N]",
    "current_A": "coil current [A], constant within a record",
    "voltage_V": "command voltage [V], a time series",
}
_COLUMN_ALIASES = {"displacement_m": "x1_m"}


def parse_column_map(text: str, *, what: str = "--columns") -> dict:
    """``"time_s=t,displacement_m=D*0.01,force_N=F"`` -> ``{canonical: (column, scale)}``.

    Each entry is ``NAME=COLUMN`` or ``NAME=COLUMN*SCALE`` with ``NAME`` one of
    :data:`RECORD_COLUMNS` (or ``displacement_m``), ``COLUMN`` the file's column and
    ``SCALE`` the factor to SI (``D*0.01``: centimetres to metres).  ``what`` names the
    argument in the errors.
    """
    out = {}
    if not isinstance(text, str) or not text.strip():
        raise InerterValueError(f"{what}: empty; give NAME=COLUMN[*SCALE],... .")
    for item in text.split(","):
        item = item.strip()
        name, eq, src = item.partition("=")
        name, src = name.strip(), src.strip()
        if not eq or not name or not src:
            raise InerterValueError(f"{what}: {item!r} is not NAME=COLUMN[*SCALE].")
        canon = _COLUMN_ALIASES.get(name, name)
        if canon not in RECORD_COLUMNS:
            raise InerterValueError(
                f"{what}: unknown name {name!r} (use {', '.join([*RECORD_COLUMNS, *_COLUMN_ALIASES])}).")
        if canon in out:
            raise InerterValueError(f"{what}: {name!r} is given twice.")
        col, star, scale = src.rpartition("*") if "*" in src else (src, "", "")
        col = col.strip()
        factor = 1.0
        if star:
            try:
                factor = float(scale)
            except ValueError:
                raise InerterValueError(f"{what}: scale {scale.strip()!r} of {name!r} is not a "
                                        "number.") from None
            if not _math.isfinite(factor) or factor == 0.0:
                raise InerterValueError(f"{what}: scale of {name!r} must be finite and nonzero, "
                                        f"got {scale.strip()!r}.")
        if not col:
            raise InerterValueError(f"{what}: {item!r} names no column.")
        out[canon] = (col, factor)
    return out


@_dataclass(frozen=True, eq=False)
class Record:
    """A measured rig record.

    Attributes
    ----------
    name : str
        The file name (or a label).
    time : ndarray
        Sample times [s], strictly increasing (any start, any spacing).
    x1 : ndarray
        Driven-end displacement [m].
    force : ndarray
        Load-cell force at the fixed end [N].
    current : float or None
        Coil current [A] from the ``current_A`` column (constant within a record).
    velocity : ndarray or None
        Measured velocity of the driven end [m/s], where the record has one.
    voltage : ndarray or None
        Command voltage [V] per sample, where the record has one.
    """

    name: str
    time: _np.ndarray
    x1: _np.ndarray
    force: _np.ndarray
    current: float | None = None
    velocity: _np.ndarray | None = None
    voltage: _np.ndarray | None = None

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    @property
    def sample_rate(self) -> float:
        """Mean sampling rate [Hz]."""
        return (self.time.size - 1) / self.duration


def _bad(path, msg):
    return InerterValueError(f"{path}: {msg}")


def read_record(path, *, columns: dict | str | None = None,
                min_samples: int = MIN_SAMPLES, require_force: bool = True) -> Record:
    """Read a rig record (CSV) as a data logger writes it.

    Columns ``time_s``, ``x1_m`` and ``force_N`` are required, ``current_A`` optional;
    other columns are ignored, lines starting with ``#`` and blank lines skipped, and a
    trailing comma on every line (an empty last field) is allowed.

    ``columns`` maps a file of any column names and units onto these (a
    :func:`parse_column_map` string or its dict): then ``time_s`` and ``force_N`` are
    required, and ``x1_m`` or ``velocity_m_s`` (a displacement integrated from the
    velocity when only that is given, starting at 0); ``velocity_m_s`` and ``voltage_V``
    are kept as time series.

    With ``require_force=False`` (a record to predict the force of) ``force_N`` may be
    absent; the record's ``force`` is then NaN.

    Every problem is an :class:`InerterValueError` naming the file (and the line and
    column where it applies).
    """
    cmap = parse_column_map(columns) if isinstance(columns, str) else columns
    p = Path(path)
    if not p.exists():
        raise _bad(p, "no such file.")
    if p.is_dir():
        raise _bad(p, "is a folder, not a CSV file.")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise _bad(p, "is not a UTF-8 text file.") from None
    except OSError as exc:
        raise _bad(p, f"cannot be read ({exc.strerror}).") from None
    lines = [(n, line) for n, line in enumerate(text.splitlines(), 1)
             if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise _bad(p, "is empty.")
    hline, header_text = lines[0]
    header = [h.strip() for h in next(_csv.reader([header_text]))]
    if len(header) == 1:
        for sep, name in ((";", "semicolons"), ("\t", "tabs"), ("|", "bars")):
            if sep in header_text:
                raise _bad(p, f"line {hline}: columns are separated by {name}; use commas.")
    if cmap is None:  # the package's own names, in SI
        cmap = {c: (c, 1.0) for c in (*REQUIRED_COLUMNS, "current_A") if c in header}
        required = REQUIRED_COLUMNS
        missing = [c for c in REQUIRED_COLUMNS if c not in header]
    else:
        required = ("time_s", "force_N") if require_force else ("time_s",)
        missing = [f"{c} (mapped to none)" for c in required if c not in cmap]
        if "x1_m" not in cmap and "velocity_m_s" not in cmap:
            missing.append("x1_m or velocity_m_s (mapped to none)")
        missing += [f"{src} (for {c})" for c, (src, _) in cmap.items() if src not in header]
    if missing:
        raise _bad(p, f"line {hline}: missing required column(s) {', '.join(missing)} "
                   f"(found {', '.join(h for h in header if h) or 'none'}).")
    dup = sorted({h for h in header if h and header.count(h) > 1})
    if dup:
        raise _bad(p, f"line {hline}: duplicated column(s) {', '.join(dup)}.")
    cols = list(cmap)
    idx = {c: header.index(cmap[c][0]) for c in cols}
    data = {c: [] for c in cols}
    rows = lines[1:]
    if not rows:
        raise _bad(p, "has a header but no data.")
    for (n, line), fields in zip(rows, _csv.reader([ln for _, ln in rows])):
        if len(fields) != len(header):
            raise _bad(p, f"line {n}: {len(fields)} fields, the header has {len(header)}.")
        for c in cols:
            cell = fields[idx[c]].strip()
            try:
                v = float(cell)
            except ValueError:
                raise _bad(p, f"line {n}, column {cmap[c][0]}: {cell!r} is not a number."
                           ) from None
            if not _math.isfinite(v):
                raise _bad(p, f"line {n}, column {cmap[c][0]}: {cell!r} is not finite.")
            data[c].append(v)
    data = {c: _np.array(v) * cmap[c][1] if cmap[c][1] != 1.0 else _np.array(v)
            for c, v in data.items()}
    t = data["time_s"]
    if t.size < min_samples:
        raise _bad(p, f"has {t.size} samples; at least {min_samples} are needed.")
    dt = _np.diff(t)
    if _np.any(dt <= 0):
        k = int(_np.argmax(dt <= 0))
        raise _bad(p, f"line {rows[k + 1][0]}: time_s is not strictly increasing "
                   f"({t[k]!r} then {t[k + 1]!r}).")
    current = None
    if "current_A" in data:
        cur = data["current_A"]
        lo, hi = float(cur.min()), float(cur.max())
        if hi - lo > 1e-3 * max(1.0, abs(hi)):
            raise _bad(p, f"column current_A: mixed currents within one record ({lo:g} to {hi:g} "
                       "A); split the record by current.")
        if lo < 0:
            raise _bad(p, f"column current_A: negative current {lo:g} A.")
        current = float(_np.median(cur))
    vel = data.get("velocity_m_s")
    if "x1_m" in data:
        x1 = data["x1_m"]
    else:  # (the trapezoidal integral of the velocity, from 0)
        x1 = _np.concatenate([[0.0], _np.cumsum(0.5 * (vel[1:] + vel[:-1]) * _np.diff(t))])
    force = data["force_N"] if "force_N" in data else _np.full(t.size, _np.nan)
    return Record(name=p.name, time=t, x1=x1, force=force, current=current,
                  velocity=vel, voltage=data.get("voltage_V"))


def write_record(record: Record, path) -> Path:
    """Write a :class:`Record` as CSV in the format :func:`read_record` reads."""
    import pandas as pd

    df = pd.DataFrame({"time_s": record.time, "x1_m": record.x1, "force_N": record.force})
    if record.current is not None:
        df["current_A"] = record.current
    return write_csv(df, path, float_format="%.10g")
