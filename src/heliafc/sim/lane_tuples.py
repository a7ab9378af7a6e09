"""The first ``n`` entries of an array as a tuple, for the loops over the runs of a batch.

A loop LLVM vectorizes must read the values every run shares (the design model, the gains,
the prefilter matrices) by constant index from values, not from an array the loop also
writes; :data:`to_tuple` is numba's intrinsic for that (``n`` a compile-time constant),
plain Python under ``NUMBA_DISABLE_JIT=1``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numba.np.unsafe.ndarray import to_fixed_tuple

from heliafc._jit import numba_config

__all__ = ["to_tuple"]


def _plain_tuple(a: np.ndarray, n: int) -> tuple[float, ...]:
    return tuple(float(v) for v in a[:n])


#: ``to_tuple(array, n)``: the first n entries of a 1-d array as a tuple.
to_tuple: Any = _plain_tuple if numba_config.DISABLE_JIT else to_fixed_tuple
