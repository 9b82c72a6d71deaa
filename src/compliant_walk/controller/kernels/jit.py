"""Compilation of the controller's per-cycle arithmetic.

The controller's small dense arithmetic (3-vectors, 8 corners, an 8 x 3 x 18 Jacobian) is
written as plain Python loops in *kernels*: functions that numba compiles ahead of the
first cycle (an explicit signature compiles when the module is imported; the machine code
is cached on disk). A cycle of numpy calls on such small arrays costs about 1 us per call
in dispatch alone; a compiled kernel does a whole block's arithmetic in one call.

Every kernel is ordinary Python: set ``NUMBA_DISABLE_JIT=1`` to run (and step through) it
uncompiled. One difference: compiled, a division by zero gives inf or nan (numpy's rule)
where plain Python raises ZeroDivisionError. Kernels write into arrays they are given
where the caller keeps a buffer across cycles, since returning fresh arrays from compiled
code costs more than passing them in; the arrays a kernel writes are named in ``writes``,
and every other array argument is read-only (so read-only inputs, e.g. a sensor buffer
from middleware, are accepted, and a kernel cannot change what it was only shown).

The cache: numba checks a cached kernel against its own file only, not against the
kernels it calls in other files, so the cache lives in a directory named after a hash of
every source file of this package's controller: editing any of them compiles afresh.
``NUMBA_CACHE_DIR``, if set, is used as it is.

Calling a kernel checks each argument's type against its signature (about 60 ns an array
here). The controller's cycle calls ``kernel.unchecked(...)`` instead: the same machine
code without that check (about half the call's cost; a wrong dtype still raises, a wrong
number of dimensions or layout does not). It is used only where every argument was
checked once: the controller's own buffers (checked when built) and the arrays of a
:class:`~compliant_walk.controller.interface.types.SensorReading` (checked when it is made).
Everything else, tests and callers outside the cycle, calls the checked kernel.

Signature shorthands: ``f8[:]`` a float64 vector (any layout), ``f8[:, :]`` a matrix,
``i8[:]`` an int64 vector, ``b1[:]`` a bool vector; a block's record (kernels/records.py) by
the name ``records`` binds it to.

Checked mode: with ``COMPLIANT_WALK_CHECKED=1`` in the environment (read at import) every
kernel is compiled with bounds checks on, so an index outside an array raises IndexError
instead of reading or writing whatever lies there (the cycle then costs more; the cache is a
separate directory). CI walks each gait in it.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import tempfile
from pathlib import Path

import numba
import numpy as np
from numba.core import sigutils

from compliant_walk.controller.kernels.records import record_type

CHECKED = os.environ.get("COMPLIANT_WALK_CHECKED", "") not in ("", "0")  # bounds checks on (see above)


def _cache_dir() -> str:
    """~/.cache/compliant-walk/numba-<numba version>-<hash of the sources>, or the same under
    the temporary directory where the home cache cannot be written."""
    sources = sorted(Path(__file__).parents[1].rglob("*.py"))  # the whole controller package
    digest = hashlib.sha256(b"".join(p.read_bytes() for p in sources)).hexdigest()[:16]
    name = Path("compliant-walk") / f"numba-{numba.__version__}-{digest}{'-checked' if CHECKED else ''}"
    for base in (Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"), Path(tempfile.gettempdir())):
        try:
            (base / name).mkdir(parents=True, exist_ok=True)
        except OSError:
            continue
        if os.access(base / name, os.W_OK):
            return str(base / name)
    raise RuntimeError(f"no writable directory for the compiled kernels; set NUMBA_CACHE_DIR (tried {name} under "
                       "~/.cache and the temporary directory)")


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = _cache_dir()


def kernel(signature: str, writes: tuple[str, ...] = (), records: dict[str, np.dtype | numba.types.Type] | None = None):
    """Decorator: compile ``signature`` now (at import), cache it on disk, release the GIL.

    Array arguments not named in ``writes`` are typed read-only; ``records`` names the types the
    signature uses beyond numba's: a record dtype (kernels/records.py) or a numba type (e.g. a
    named tuple of arrays).
    """
    def compile_kernel(fn):
        names = list(inspect.signature(fn).parameters)
        unknown = set(writes) - set(names)
        if unknown:
            raise ValueError(f"kernel {fn.__name__}: writes names no argument: {sorted(unknown)}; arguments: {names}")
        named = {k: v if isinstance(v, numba.types.Type) else record_type(v) for k, v in (records or {}).items()}
        names_in_scope = {**numba.types.__dict__, **named}
        args, result = sigutils.normalize_signature(eval(signature, {}, names_in_scope))
        if len(args) != len(names):
            raise ValueError(f"kernel {fn.__name__}: {len(args)} types for {len(names)} arguments {names}")
        typed = [t.copy(readonly=True) if isinstance(t, numba.types.Array) and name not in writes else t
                 for name, t in zip(names, args, strict=True)]
        compiled = numba.njit(result(*typed), cache=True, nogil=True, error_model="numpy", boundscheck=CHECKED)(fn)
        overloads = getattr(compiled, "overloads", None)  # None when NUMBA_DISABLE_JIT=1: a plain function
        compiled.unchecked = compiled if overloads is None else overloads[compiled.signatures[0]].entry_point
        return compiled
    return compile_kernel


class CheckedOnce:
    """The last ``slots`` arrays a ``check`` passed, by identity: a caller that hands an unchecked
    kernel the same buffers every cycle (its own) checks each once, not every cycle. Each array is
    kept referenced, so its id cannot be reused by another; a different array is checked when first
    seen, and one that fails the check (it raises) is not kept."""

    def __init__(self, check, slots: int = 2):
        if slots < 1:
            raise ValueError(f"CheckedOnce: slots must be >= 1, got {slots}")
        self._check, self._slots = check, slots
        self._seen: tuple = ()

    def __call__(self, array) -> None:
        for seen in self._seen:
            if array is seen:
                return
        self._check(array)
        self._seen = (*self._seen, array)[-self._slots:]
