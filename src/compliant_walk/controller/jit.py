"""Compilation of the controller's per-cycle arithmetic.

The controller's small dense arithmetic (3-vectors, 8 corners, an 8 x 3 x 18 Jacobian) is
written as plain Python loops in *kernels*: functions that numba compiles ahead of the
first cycle (an explicit signature compiles when the module is imported; ``cache=True``
keeps the machine code between runs, next to the source). A cycle of numpy calls on such
small arrays costs about 1 us per call in dispatch alone; a compiled kernel does a whole
block's arithmetic in one call.

Every kernel is ordinary Python: set ``NUMBA_DISABLE_JIT=1`` to run (and step through)
the same code uncompiled. Kernels write into arrays they are given where the caller keeps
a buffer across cycles, since returning fresh arrays from compiled code costs more than
passing them in.

Signature shorthands: ``f8[:]`` a float64 vector (any layout), ``f8[:, :]`` a matrix,
``i8[:]`` an int64 vector, ``b1[:]`` a bool vector.
"""

from __future__ import annotations

import numba


def kernel(signature: str):
    """Decorator: compile ``signature`` now (at import), cache it on disk, release the GIL."""
    return numba.njit(signature, cache=True, nogil=True, error_model="numpy", boundscheck=False)
