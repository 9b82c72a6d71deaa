"""Small dense linear algebra for the kernels, written out: numba's np.dot and np.linalg
need SciPy's BLAS and LAPACK, which the package does not depend on."""

from __future__ import annotations

import numpy as np

from compliant_walk.controller.kernels.jit import kernel


@kernel("f8[:, :](f8[:, :], f8[:, :])")
def transpose_times(a, b):
    """a^T b for 3x3 matrices (kernels do not call BLAS)."""
    out = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                out[i, j] += a[k, i] * b[k, j]
    return out


@kernel("f8[:](f8[:, :], f8[:])")
def times_vector(a, v):
    """a v for a 3x3 matrix and a 3-vector."""
    return np.array([a[i, 0] * v[0] + a[i, 1] * v[1] + a[i, 2] * v[2] for i in range(3)])


@kernel("void(f8[:, :], f8[:], f8[:])", writes=("x",))
def solve3(a, b, x):
    """x = a^-1 b for a 3x3 matrix, by Cramer's rule (kernels do not call LAPACK)."""
    c00 = a[1, 1] * a[2, 2] - a[1, 2] * a[2, 1]
    c01 = a[1, 2] * a[2, 0] - a[1, 0] * a[2, 2]
    c02 = a[1, 0] * a[2, 1] - a[1, 1] * a[2, 0]
    det = a[0, 0] * c00 + a[0, 1] * c01 + a[0, 2] * c02
    c10 = a[0, 2] * a[2, 1] - a[0, 1] * a[2, 2]
    c11 = a[0, 0] * a[2, 2] - a[0, 2] * a[2, 0]
    c12 = a[0, 1] * a[2, 0] - a[0, 0] * a[2, 1]
    c20 = a[0, 1] * a[1, 2] - a[0, 2] * a[1, 1]
    c21 = a[0, 2] * a[1, 0] - a[0, 0] * a[1, 2]
    c22 = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    x[0] = (c00 * b[0] + c10 * b[1] + c20 * b[2]) / det
    x[1] = (c01 * b[0] + c11 * b[1] + c21 * b[2]) / det
    x[2] = (c02 * b[0] + c12 * b[1] + c22 * b[2]) / det


@kernel("f8[:](f8[:, :], f8[:])")
def cholesky_solve(chol, b):
    """(L L')^-1 b for a lower-triangular L."""
    m = b.shape[0]
    y = np.empty(m)
    for i in range(m):
        s = b[i]
        for k in range(i):
            s -= chol[i, k] * y[k]
        y[i] = s / chol[i, i]
    for i in range(m - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, m):
            s -= chol[k, i] * y[k]
        y[i] = s / chol[i, i]
    return y


@kernel("void(f8[:], i8[:], i8[:], i8[:], f8[:], i8[:], f8[:])", writes=("out",))
def symmetric_rows_times(lower, rowadr, rownnz, colind, v, rows, out):
    """``out[k] = (S v)[rows[k]]`` for the symmetric matrix S whose lower triangle (diagonal
    included) is stored row by row in ``lower`` (CSR: row i's entries at ``rowadr[i]`` ...
    ``rowadr[i] + rownnz[i] - 1``, in the columns ``colind``): MuJoCo's mass matrix ``MjData.M``
    with ``MjModel.M_rowadr``, ``M_rownnz``, ``M_colind``, multiplied as mj_mulM does, but only
    the rows asked for."""
    n = rowadr.shape[0]
    for k in range(rows.shape[0]):
        r = rows[k]
        acc = 0.0
        for a in range(rowadr[r], rowadr[r] + rownnz[r]):  # row r, up to the diagonal
            acc += lower[a] * v[colind[a]]
        for i in range(r + 1, n):  # column r below the diagonal (rows i > r), by symmetry
            for a in range(rowadr[i], rowadr[i] + rownnz[i]):
                if colind[a] == r:
                    acc += lower[a] * v[i]
        out[k] = acc
