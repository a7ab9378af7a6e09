"""The one numba decorator of the compiled core.

``error_model="numpy"`` lets a float division by zero give inf/nan (caught by
the simulation's divergence check and reported as a status) instead of
raising ZeroDivisionError, and spares the kernel the per-division branch.
With ``NUMBA_DISABLE_JIT=1`` the decorated functions run as plain Python.
"""

from __future__ import annotations

from typing import Any, TypeVar

from numba import njit

__all__ = ["jit", "jit_inline"]

F = TypeVar("F")


def jit(func: F) -> F:
    """Compile ``func`` with numba (``njit``, cached, numpy error model)."""
    compiled: Any = njit(cache=True, error_model="numpy")(func)
    return compiled


def jit_inline(func: F) -> F:
    """Like :func:`jit`, and inlined into its callers by numba (at the IR level): for the
    small per-sample functions of the kernel, whose call overhead with many array
    arguments would otherwise be paid at every sample."""
    compiled: Any = njit(cache=True, error_model="numpy", inline="always")(func)
    return compiled
