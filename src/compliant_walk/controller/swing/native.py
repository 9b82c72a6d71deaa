"""The C routines the differential swing IK's kernel calls, so that its results carry numpy's
and MuJoCo's bits: MuJoCo's ``mj_kinematics``, ``mj_comPos`` and ``mj_jacSite``, and the
OpenBLAS that numpy itself loads, called as numpy's ``matmul``, ``dot`` and
``linalg.solve`` call it (the same routine, order, transposes and leading dimensions, so the
same kernels sum in the same order).

The routines are found in the libraries the ``mujoco`` and ``numpy`` packages load and bound
by name for compiled code (llvmlite's symbol table), so a cached kernel links to them again
in a new process. Where numpy's BLAS is not the bundled OpenBLAS (another build), or under
``NUMBA_DISABLE_JIT``, :data:`AVAILABLE` is False and the IK keeps its numpy form.

The helpers take arrays of any strides that numpy itself would hand to BLAS (each matrix
contiguous along one axis), which is all the IK passes; they are compiled into the kernels
that call them.
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco
import numba
import numpy as np

COL_MAJOR, ROW_MAJOR, NO_TRANS, TRANS, UPPER = 102, 101, 111, 112, 121  # CBLAS's enums
ITEM = 8  # bytes of a float64
_MUJOCO = ("mj_kinematics", "mj_comPos", "mj_jacSite")
_BLAS = ("cblas_dgemv", "cblas_dgemm", "cblas_dsyrk", "cblas_ddot", "dgesv_")


def _find(directory: str, pattern: str) -> str | None:
    found = sorted(glob.glob(os.path.join(directory, pattern)))
    return found[0] if found else None


def _bind() -> dict[str, str] | None:
    """Register the routines' addresses for compiled code; their symbol names by role, or None
    where a library or a routine is not found (numpy built against another BLAS)."""
    import llvmlite.binding as llvm

    mj_path = _find(os.path.dirname(mujoco.__file__), "libmujoco.so*")
    blas_path = _find(os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs"), "libscipy_openblas64_*.so")
    if mj_path is None or blas_path is None:
        return None
    mj, blas = ctypes.CDLL(mj_path), ctypes.CDLL(blas_path)  # the handles the packages already hold
    names: dict[str, str] = {}
    for role in _MUJOCO:
        names[role] = role
    # numpy's ILP64 OpenBLAS: every symbol prefixed scipy_ and suffixed 64_ (the Fortran one's _ kept)
    for role in _BLAS:
        names[role] = f"scipy_{role}64_"
    for lib, roles in ((mj, _MUJOCO), (blas, _BLAS)):
        for role in roles:
            try:
                address = ctypes.cast(getattr(lib, names[role]), ctypes.c_void_p).value
            except AttributeError:
                return None
            llvm.add_symbol(names[role], address)
    return names


_NAMES = None if numba.config.DISABLE_JIT else _bind()
AVAILABLE = _NAMES is not None

if AVAILABLE:
    from numba import types

    _p, _i4, _i8, _f8 = types.intp, types.int32, types.int64, types.float64
    _mj_kinematics = types.ExternalFunction(_NAMES["mj_kinematics"], types.void(_p, _p))
    _mj_com_pos = types.ExternalFunction(_NAMES["mj_comPos"], types.void(_p, _p))
    _mj_jac_site = types.ExternalFunction(_NAMES["mj_jacSite"], types.void(_p, _p, _p, _p, _i4))
    _dgemv = types.ExternalFunction(_NAMES["cblas_dgemv"], types.void(_i4, _i4, _i8, _i8, _f8, _p, _i8, _p, _i8, _f8,
                                                                       _p, _i8))
    _dgemm = types.ExternalFunction(_NAMES["cblas_dgemm"], types.void(_i4, _i4, _i4, _i8, _i8, _i8, _f8, _p, _i8, _p,
                                                                       _i8, _f8, _p, _i8))
    _dsyrk = types.ExternalFunction(_NAMES["cblas_dsyrk"], types.void(_i4, _i4, _i4, _i8, _i8, _f8, _p, _i8, _f8, _p,
                                                                       _i8))
    _ddot = types.ExternalFunction(_NAMES["cblas_ddot"], _f8(_i8, _p, _i8, _p, _i8))
    _dgesv = types.ExternalFunction(_NAMES["dgesv_"], types.void(_p, _p, _p, _p, _p, _p, _p, _p))

    @numba.njit(cache=True, nogil=True)
    def kinematics(model, data):
        """mj_kinematics (``model``, ``data``: the addresses of an mjModel and its mjData)."""
        _mj_kinematics(model, data)

    @numba.njit(cache=True, nogil=True)
    def site_jacobian(model, data, jacp, jacr, site):
        """mj_comPos, then mj_jacSite into ``jacp``, ``jacr`` (3, nv), C order."""
        _mj_com_pos(model, data)
        _mj_jac_site(model, data, jacp.ctypes.data, jacr.ctypes.data, np.int32(site))

    @numba.njit(cache=True, nogil=True)
    def _blasable(stride1, stride2, d2):
        """numpy's is_blasable2d: the second axis contiguous, the first's stride at least its length."""
        return stride2 == ITEM and stride1 % ITEM == 0 and stride1 // ITEM >= d2

    @numba.njit(cache=True, nogil=True)
    def matvec(a, x, out):
        """``out = a @ x`` as numpy's matmul computes it (dgemv); ``out`` zeroed first."""
        m, n = a.shape
        out[:] = 0.0
        if _blasable(a.strides[0], a.strides[1], n):
            order, lda = COL_MAJOR, a.strides[0] // ITEM
        else:
            order, lda = ROW_MAJOR, a.strides[1] // ITEM
        _dgemv(np.int32(order), np.int32(TRANS), n, m, 1.0, a.ctypes.data, lda, x.ctypes.data, x.strides[0] // ITEM,
               0.0, out.ctypes.data, out.strides[0] // ITEM)

    @numba.njit(cache=True, nogil=True)
    def matmat(a, b, out):
        """``out = a @ b`` as numpy's matmul computes it (dgemm, or dsyrk and the upper triangle
        copied down for a matrix times its own transpose); ``out`` zeroed first."""
        m, n = a.shape
        p = b.shape[1]
        out[:] = 0.0
        ldc = out.strides[0] // ITEM
        if _blasable(a.strides[0], a.strides[1], n):
            trans1, lda = NO_TRANS, a.strides[0] // ITEM
        else:
            trans1, lda = TRANS, a.strides[1] // ITEM
        if _blasable(b.strides[0], b.strides[1], p):
            trans2, ldb = NO_TRANS, b.strides[0] // ITEM
        else:
            trans2, ldb = TRANS, b.strides[1] // ITEM
        if (a.ctypes.data == b.ctypes.data and m == p and a.strides[0] == b.strides[1]
                and a.strides[1] == b.strides[0] and trans1 != trans2):
            _dsyrk(np.int32(ROW_MAJOR), np.int32(UPPER), np.int32(trans1), p, n, 1.0, a.ctypes.data,
                   lda if trans1 == NO_TRANS else ldb, 0.0, out.ctypes.data, ldc)
            for i in range(p):
                for j in range(i + 1, p):
                    out[j, i] = out[i, j]
        else:
            _dgemm(np.int32(ROW_MAJOR), np.int32(trans1), np.int32(trans2), m, p, n, 1.0, a.ctypes.data, lda,
                   b.ctypes.data, ldb, 0.0, out.ctypes.data, ldc)

    @numba.njit(cache=True, nogil=True)
    def dot(x, y):
        """``x @ y`` of two vectors as numpy computes it (0.0 plus ddot)."""
        return 0.0 + _ddot(x.shape[0], x.ctypes.data, x.strides[0] // ITEM, y.ctypes.data, y.strides[0] // ITEM)

    @numba.njit(cache=True, nogil=True)
    def solve(a, b, x):
        """``x = np.linalg.solve(a, b)`` (one right-hand side) as numpy's gufunc computes it: ``a``
        copied into column order, dgesv; True where it succeeded (else ``x`` is nan)."""
        n = a.shape[0]
        lu, ipiv, sizes = np.empty(n * n), np.empty(n, np.int64), np.empty(4, np.int64)
        for i in range(n):
            for k in range(n):
                lu[i * n + k] = a[k, i]
            x[i] = b[i]
        sizes[0], sizes[1], sizes[2] = n, 1, 0  # n (also the leading dimensions), right-hand sides, info
        size = sizes.ctypes.data
        _dgesv(size, size + ITEM, lu.ctypes.data, size, ipiv.ctypes.data, x.ctypes.data, size, size + 2 * ITEM)
        if sizes[2] != 0:
            x[:] = np.nan
            return False
        return True
