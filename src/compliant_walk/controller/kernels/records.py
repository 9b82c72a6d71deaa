"""Named kernel records: a block's buffer declared once, with named fields.

A block that keeps state across cycles for its kernels declares it once as a numpy
structured dtype (:func:`record_dtype`): each field a float64 or int64 scalar or a
fixed-shape float64 array, with its unit in the declaration's comment. :func:`new_record`
makes the buffer, a one-element record array; Python reads and writes its fields by name
(``buffer[0].anchor``, ``record.path[0]``, views of the buffer), and so does the kernel, to
which it is one argument (``buf[0].anchor[i]``: numba resolves a field to its fixed
offset when it compiles, so a named field costs nothing over an index into a flat vector,
and the call costs what an array argument costs). A kernel's signature names the record
type by a name bound in ``kernel(..., records={name: dtype})`` (kernels/jit.py).

Without numba (``NUMBA_DISABLE_JIT=1``) the same code runs on the record array itself:
``np.recarray`` gives its elements the same attribute access.
"""

from __future__ import annotations

import numba
import numpy as np


def record_dtype(*fields: tuple) -> np.dtype:
    """An aligned structured dtype of ``fields`` (``(name, "f8")``, ``(name, "i8")`` or
    ``(name, "f8", shape)``); a name given twice raises (numpy's check)."""
    for field in fields:
        if np.dtype(field[1]) not in (np.dtype(np.float64), np.dtype(np.int64)):
            raise TypeError(f"record field {field[0]!r}: float64 or int64 expected, got {field[1]!r}")
    return np.dtype(list(fields), align=True)


def new_record(dtype: np.dtype) -> np.recarray:
    """A zeroed one-element record array of ``dtype`` (the buffer a kernel takes)."""
    return np.zeros(1, dtype).view(np.recarray)


def as_kernel_record(array: np.ndarray) -> np.ndarray:
    """A structured ``array`` (a plain ndarray: its slices and fields are cheap from Python, where
    a recarray's cost microseconds each) as the kernels take it: itself when they are compiled
    (numba types it as :func:`new_record`'s recarray), a recarray view of it when they run as
    plain Python (``NUMBA_DISABLE_JIT=1``), whose elements read their fields as attributes."""
    return array.view(np.recarray) if numba.config.DISABLE_JIT else array


def record_type(dtype: np.dtype) -> numba.types.Array:
    """The numba type of :func:`new_record`'s arrays (for a kernel's signature)."""
    return numba.typeof(new_record(dtype))
