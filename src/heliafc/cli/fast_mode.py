"""``--fast``: a command started again in the fast mode (docs/architecture.md, "The fast mode")."""

from __future__ import annotations

import os
import sys
from collections.abc import Sequence

__all__ = ["enter_fast_mode"]


def enter_fast_mode(args: Sequence[str], in_process: bool) -> str | None:
    """Run the command ``heliafc ARGS`` in the fast mode.

    The mode is fixed when heliafc is imported, so the command starts again in a new Python
    with ``HELIAFC_FAST=1``, in the same process (``os.execve``: the same process id, so a
    signal sent to it still reaches the command). Returns None when this process runs the
    fast mode already; with ``in_process`` (a caller of :func:`heliafc.cli.main.main` with
    its own ``argv``, whose Python must not be replaced) the one-line reason it cannot;
    otherwise it does not return.
    """
    from heliafc._jit import FAST, FAST_ENV

    if FAST:
        return None
    if in_process:
        return (
            f"--fast: this Python imported heliafc without {FAST_ENV}=1 (the mode is fixed at "
            f"import); run the heliafc command, or set {FAST_ENV}=1 before Python starts"
        )
    sys.stdout.flush()
    sys.stderr.flush()
    env = {**os.environ, FAST_ENV: "1"}
    os.execve(sys.executable, [sys.executable, "-m", "heliafc.cli", *args], env)
