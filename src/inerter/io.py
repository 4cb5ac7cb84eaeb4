"""Files in and out.  Every write is atomic: a temporary file in the target's folder,
then a rename, so an interrupted run never leaves a half-written result and an
existing file is only replaced by a complete one."""
from __future__ import annotations

import contextlib
import os
import tempfile
from pathlib import Path

from ._errors import InerterValueError

__all__ = ["atomic_path", "write_csv", "write_text", "save_figure"]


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
    """Write a DataFrame as CSV (no index), atomically."""
    with atomic_path(path) as tmp:
        frame.to_csv(tmp, index=False, float_format=float_format)
    return Path(path)


def write_text(text: str, path) -> Path:
    """Write text (UTF-8), atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def save_figure(fig, path, **kwargs) -> Path:
    """Save a matplotlib figure, atomically; the format follows the suffix."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=fmt, **kwargs)
    return path
