"""Files in and out.  Every write is atomic: a temporary file in the target's folder,
then a rename, so an interrupted run never leaves a half-written result and an
existing file is only replaced by a complete one."""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from ._errors import InerterValueError

__all__ = ["atomic_path", "write_csv", "write_text", "save_figure", "Record", "read_record",
           "write_record"]


@contextlib.contextmanager
def atomic_path(path, suffix: str | None = None):
    """Yield a temporary path beside ``path``; rename it onto ``path`` on success."""
    path = Path(path)
    parent = path.parent if str(path.parent) else Path(".")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InerterValueError(f"cannot create folder {str(parent)!r}: {exc.strerror}.") from None
    if path.is_dir():
        raise InerterValueError(f"output {str(path)!r} is a folder, not a file.")
    fd, tmp = tempfile.mkstemp(dir=parent, prefix=f".{path.name}.", suffix=suffix or path.suffix)
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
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


def write_text(text: str, path) -> Path:
    """Write text (UTF-8), atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_figure(fig, path, **kwargs) -> Path:
    """Save a matplotlib figure, atomically; the format follows the suffix."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    known = fig.canvas.get_supported_filetypes()
    if fmt not in known:
        raise InerterValueError(f"{path}: unknown image format {fmt!r} (use one of "
                                f"{', '.join(sorted(known))}).")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, **kwargs)
    return path


# --------------------------------------------------------------------------- records
import csv as _csv
import math as _math
from dataclasses import dataclass as _dataclass

import numpy as _np

REQUIRED_COLUMNS = ("time_s", "x1_m", "force_N")
MIN_SAMPLES = 50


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
    """

    name: str
    time: _np.ndarray
    x1: _np.ndarray
    force: _np.ndarray
    current: float | None = None

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0])

    @property
    def sample_rate(self) -> float:
        """Mean sampling rate [Hz]."""
        return (self.time.size - 1) / self.duration


def _bad(path, msg):
    return InerterValueError(f"{path}: {msg}")


def read_record(path, *, min_samples: int = MIN_SAMPLES) -> Record:
    """Read a rig record (CSV) as a data logger writes it.

    Columns ``time_s``, ``x1_m`` and ``force_N`` are required, ``current_A`` optional;
    other columns are ignored, lines starting with ``#`` and blank lines skipped.
    Every problem is an :class:`InerterValueError` naming the file (and the line and
    column where it applies).
    """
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
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise _bad(p, f"line {hline}: missing required column(s) {', '.join(missing)} "
                   f"(found {', '.join(header) or 'none'}).")
    dup = sorted({h for h in header if header.count(h) > 1})
    if dup:
        raise _bad(p, f"line {hline}: duplicated column(s) {', '.join(dup)}.")
    cols = [c for c in (*REQUIRED_COLUMNS, "current_A") if c in header]
    idx = {c: header.index(c) for c in cols}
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
                raise _bad(p, f"line {n}, column {c}: {cell!r} is not a number.") from None
            if not _math.isfinite(v):
                raise _bad(p, f"line {n}, column {c}: {cell!r} is not finite.")
            data[c].append(v)
    t = _np.array(data["time_s"])
    if t.size < min_samples:
        raise _bad(p, f"has {t.size} samples; at least {min_samples} are needed.")
    dt = _np.diff(t)
    if _np.any(dt <= 0):
        k = int(_np.argmax(dt <= 0))
        raise _bad(p, f"line {rows[k + 1][0]}: time_s is not strictly increasing "
                   f"({t[k]!r} then {t[k + 1]!r}).")
    current = None
    if "current_A" in data:
        cur = _np.array(data["current_A"])
        lo, hi = float(cur.min()), float(cur.max())
        if hi - lo > 1e-3 * max(1.0, abs(hi)):
            raise _bad(p, f"column current_A: mixed currents within one record ({lo:g} to {hi:g} "
                       "A); split the record by current.")
        if lo < 0:
            raise _bad(p, f"column current_A: negative current {lo:g} A.")
        current = float(_np.median(cur))
    return Record(name=p.name, time=t, x1=_np.array(data["x1_m"]), force=_np.array(data["force_N"]),
                  current=current)


def write_record(record: Record, path) -> Path:
    """Write a :class:`Record` as CSV in the format :func:`read_record` reads."""
    import pandas as pd

    df = pd.DataFrame({"time_s": record.time, "x1_m": record.x1, "force_N": record.force})
    if record.current is not None:
        df["current_A"] = record.current
    return write_csv(df, path, float_format="%.10g")
