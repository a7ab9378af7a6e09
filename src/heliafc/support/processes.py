"""The one process-pool set-up of heliafc.

Worker processes are started with ``forkserver`` where the platform has it
(a clean, small server process forks the workers: no inherited threads or
locks from numba, Dask or a notebook), ``spawn`` elsewhere.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from multiprocessing.context import BaseContext

__all__ = ["mp_context", "process_pool"]


def mp_context() -> BaseContext:
    """The multiprocessing context every heliafc pool uses."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def process_pool(
    workers: int, initializer: Callable[[], object] | None = None
) -> ProcessPoolExecutor:
    """A process pool of ``workers`` processes with :func:`mp_context`; each worker calls
    ``initializer()`` (a picklable function) first when one is given."""
    return ProcessPoolExecutor(
        max_workers=workers, mp_context=mp_context(), initializer=initializer
    )
