"""Atomic file writes: every file heliafc writes goes through :func:`atomic_write`.

A file is written to a temporary file in the same directory, flushed and
fsynced, given the permissions the user's umask allows, and renamed into
place with :func:`os.replace`: a reader (or a resumed campaign) sees either
the old file or the complete new one, never a half-written one. Several
threads may write at once (their fsyncs then share the file system's journal
commits).
"""

from __future__ import annotations

import json
import math
import os
import tempfile
import threading
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import numpy as np

__all__ = ["atomic_write", "clean_json", "umask", "write_json", "write_text"]


_UMASK_LOCK = threading.Lock()


def umask() -> int:
    """The process's current umask (read without changing it for long; threads that
    write at once read it one at a time, so none sees the 0 set while it is read)."""
    with _UMASK_LOCK:
        mask = os.umask(0)
        os.umask(mask)
    return mask


def atomic_write(
    path: str | Path, write: Callable[[IO[Any]], object], binary: bool = False
) -> None:
    """Write ``path`` atomically: ``write(fh)`` fills a temporary file that replaces it.

    The parent directory is created when missing. On any exception the
    temporary file is removed and ``path`` is left as it was.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb" if binary else "w", encoding=None if binary else "utf-8") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    """Write a text file atomically (UTF-8)."""
    atomic_write(path, lambda fh: fh.write(text))


def clean_json(x: Any) -> Any:
    """``x`` with numpy scalars and arrays as Python values and non-finite floats as None."""
    if isinstance(x, dict):
        return {str(k): clean_json(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [clean_json(v) for v in x]
    if isinstance(x, np.ndarray):
        return clean_json(x.tolist())
    if isinstance(x, bool | np.bool_):
        return bool(x)
    if isinstance(x, int | np.integer):
        return int(x)
    if isinstance(x, float | np.floating):
        v = float(x)
        return v if math.isfinite(v) else None
    return x


def write_json(path: str | Path, data: Any, indent: int | None = 2) -> None:
    """Write JSON atomically (non-finite numbers as null, a final newline)."""
    text = json.dumps(clean_json(data), indent=indent, allow_nan=False) + "\n"
    write_text(path, text)
