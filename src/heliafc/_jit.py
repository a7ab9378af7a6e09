"""The numba decorators of the compiled core.

``error_model="numpy"`` lets a float division by zero give inf/nan (caught by
the simulation's divergence check and reported as a status) instead of
raising ZeroDivisionError, and spares the kernel the per-division branch.
With ``NUMBA_DISABLE_JIT=1`` the decorated functions run as plain Python.

Cache. numba's on-disk cache checks only the source file of the function it
compiled, not those of the functions it calls from other modules; a kernel
compiled before a controller module changed would keep the old controller.
Every heliafc function is therefore cached in a directory named by a hash of
all of the package's sources (``<package>/__pycache__/numba/<hash>``, or
``<root>/<hash>`` with the root ``$HELIAFC_NUMBA_CACHE`` or numba's own
``$NUMBA_CACHE_DIR``): any source change starts a fresh cache, and
caches of other versions unused for an hour are removed.

The fast mode. With ``HELIAFC_FAST=1`` in the environment when heliafc is first imported,
every function is compiled with the floating-point relaxations of :data:`FASTMATH` and
with polynomial trigonometry (:mod:`heliafc._trig`), cached apart from the default
compilation; results differ from the default ones by rounding (docs/architecture.md,
"The fast mode"). Off by default; the mode of a process is fixed at its import.
"""

from __future__ import annotations

import hashlib
import importlib
import os
import types
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

from numba import __version__ as numba_version
from numba import njit

__all__ = [
    "CACHE_DIR",
    "FAST",
    "FASTMATH",
    "inline_twin",
    "jit",
    "jit_exact",
    "jit_inline",
    "jit_unmanaged",
]

F = TypeVar("F")

_PACKAGE = Path(__file__).resolve().parent
numba_config: Any = importlib.import_module("numba.core.config")

#: The environment variable that turns the fast mode on (``1``) or off (``0``, unset).
FAST_ENV = "HELIAFC_FAST"


def _fast_mode() -> bool:
    value = os.environ.get(FAST_ENV, "").strip()
    if value not in ("", "0", "1"):
        raise ValueError(f"environment variable {FAST_ENV}={value!r}: allowed are 0 and 1")
    return value == "1"


#: Whether this process runs the fast mode (see the module docstring).
FAST = _fast_mode()
#: numba's ``fastmath`` flags of the fast mode: contraction to fused multiply-adds (``contract``),
#: reciprocals (``arcp``), approximate functions (``afn``), no signed zeros (``nsz``). Not
#: ``nnan``/``ninf`` (the kernels test for NaN and inf) nor ``reassoc`` (the error-free sums
#: of :mod:`heliafc._trig`'s reductions would be folded away). ``False`` by default.
FASTMATH: Any = {"contract", "arcp", "afn", "nsz"} if FAST else False


def _source_hash() -> str:
    digest = hashlib.sha256(numba_version.encode() + (b" fast" if FAST else b""))
    for path in sorted(_PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(_PACKAGE).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


_CACHE_ROOT = Path(
    os.environ.get("HELIAFC_NUMBA_CACHE")
    or os.environ.get("NUMBA_CACHE_DIR")
    or _PACKAGE / "__pycache__" / "numba"
)
#: Where the compiled functions are cached (see the module docstring).
CACHE_DIR = str(_CACHE_ROOT / _source_hash())
#: Caches of other source versions untouched for this long are removed, s.
STALE_AFTER = 3600.0


def _prune_stale_caches() -> None:
    """Remove the caches of other source versions not used for :data:`STALE_AFTER`
    seconds (each source edit leaves one behind)."""
    import shutil
    import time

    try:
        entries = list(_CACHE_ROOT.iterdir())
    except OSError:
        return
    for entry in entries:
        try:
            if entry.is_dir() and str(entry) != CACHE_DIR:
                if time.time() - entry.stat().st_mtime > STALE_AFTER:
                    shutil.rmtree(entry, ignore_errors=True)
        except OSError:
            continue


_prune_stale_caches()


@contextmanager
def _cache_dir() -> Iterator[None]:
    """numba's cache directory set to :data:`CACHE_DIR` while a function is decorated (the
    location is fixed at decoration), and the user's setting restored after."""
    previous = numba_config.CACHE_DIR
    numba_config.CACHE_DIR = CACHE_DIR
    try:
        yield
    finally:
        numba_config.CACHE_DIR = previous


def jit(func: F) -> F:
    """Compile ``func`` with numba (``njit``, cached, numpy error model)."""
    with _cache_dir():
        compiled: Any = njit(cache=True, error_model="numpy", fastmath=FASTMATH)(func)
    return compiled


def jit_exact(func: F) -> F:
    """Like :func:`jit`, without the fast mode's relaxations in either mode: for code whose
    results must not depend on the mode (the random draws, :mod:`heliafc.model.streams`)."""
    with _cache_dir():
        compiled: Any = njit(cache=True, error_model="numpy")(func)
    return compiled


def jit_inline(func: F) -> F:
    """Like :func:`jit`, and inlined into its callers by numba at the IR level: for the
    per-sample functions of the kernel, whose call overhead with many array arguments
    would otherwise be paid at every sample."""
    with _cache_dir():
        compiled: Any = njit(cache=True, error_model="numpy", fastmath=FASTMATH, inline="always")(
            func
        )
    return compiled


#: Whether this numba compiles a function without its reference counting (the private
#: target option ``_nrt``; :func:`jit_unmanaged` falls back to :func:`jit` where it is gone).
UNMANAGED = hasattr(importlib.import_module("numba.core.cpu").CPUTargetOptions, "_nrt")


def jit_unmanaged(func: F) -> F:
    """Like :func:`jit`, without numba's reference counting (``_nrt=False``): for a kernel
    that allocates nothing and keeps no array past its call, every array coming from the
    caller, who holds them for the call. Each array a numba-inlined callee receives
    otherwise costs an atomic increment and decrement of its reference count
    (docs/architecture.md, "The per-run kernel")."""
    options: dict[str, Any] = {"_nrt": False} if UNMANAGED else {}
    with _cache_dir():
        compiled: Any = njit(cache=True, error_model="numpy", fastmath=FASTMATH, **options)(func)
    return compiled


_TWINS: dict[int, Any] = {}


def inline_twin(func: Any) -> Any:
    """The compiled function ``func`` once more, inlined into its callers by numba, with
    every compiled heliafc function it calls replaced by its own twin (recursively).

    The same source and arithmetic, for the loops over the runs of a batch: LLVM vectorizes
    a loop only when it sees no call inside, and a function compiled once
    (:func:`jit_unmanaged`) is a call (docs/architecture.md, "The batched kernel"). A twin
    is not cached itself: it is compiled into the function it is inlined into, which is.
    Under ``NUMBA_DISABLE_JIT=1`` it is ``func`` (plain Python).
    """
    py = getattr(func, "py_func", None)
    if py is None:
        return func
    twin = _TWINS.get(id(func))
    if twin is None:
        scope = dict(py.__globals__)
        for name in py.__code__.co_names:
            callee: Any = scope.get(name)
            source = getattr(callee, "py_func", None)
            if callee is not func and getattr(source, "__module__", "").startswith("heliafc."):
                scope[name] = inline_twin(callee)
        clone = types.FunctionType(py.__code__, scope, py.__name__, py.__defaults__, py.__closure__)
        clone.__qualname__, clone.__doc__ = py.__qualname__, py.__doc__
        twin = njit(error_model="numpy", fastmath=FASTMATH, inline="always")(clone)
        _TWINS[id(func)] = twin
    return twin
