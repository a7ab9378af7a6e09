"""Where a result came from: package version and git revision (with ``-dirty``)."""

from __future__ import annotations

import platform
import subprocess
from functools import lru_cache
from pathlib import Path

__all__ = ["fast_mode_entry", "git_revision", "machine", "package_version"]


def package_version() -> str:
    """Installed version of heliafc (``"unknown"`` when not installed)."""
    try:
        from importlib.metadata import version

        return version("heliafc")
    except Exception:
        return "unknown"


@lru_cache(maxsize=1)
def git_revision() -> str | None:
    """``git rev-parse HEAD`` of the source tree, with ``-dirty`` if modified; else None."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "."],
            cwd=here.parent,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    if not rev:
        return None
    return rev + ("-dirty" if dirty else "")


def machine() -> str:
    """A one-line description of this machine (CPU count, processor, Python)."""
    import os

    cpu = platform.processor() or platform.machine()
    return f"{os.cpu_count()} cores, {cpu}, {platform.system()}, Python {platform.python_version()}"


def fast_mode_entry() -> dict[str, bool]:
    """``{"fast_mode": True}`` in a process of the fast mode (:data:`heliafc._jit.FAST`), else
    ``{}``: the entry a manifest gets, so that default-mode manifests keep their content."""
    from heliafc._jit import FAST

    return {"fast_mode": True} if FAST else {}
