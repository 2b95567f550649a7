"""Row-wise rotations of candidate batches: ``R[k[i]] x[i]`` or ``R[k[i]]^T x[i]`` for N rows and
K rotation matrices (one per catch time). A compiled loop (numba, as the primitive kernels):
numpy's batched matmul over 3x3 blocks costs about 0.3 ms per 10 k rows here, the loop 20 us.
``FMA_PRIMITIVES_BACKEND=numpy`` selects the numpy version."""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.primitives import jit

if jit.HAVE_NUMBA:
    @jit.numba.njit(cache=jit.CACHE, nogil=True)
    def _rotate_kernel(R, k, x, transpose):   # pragma: no cover - compiled
        n = x.shape[0]
        out = np.empty((n, 3))
        for i in range(n):
            m = R[k[i]]
            for r in range(3):
                s = 0.0
                for c in range(3):
                    s += (m[c, r] if transpose else m[r, c]) * x[i, c]
                out[i, r] = s
        return out


def rotate_rows(R: NDArray, k: NDArray, x: NDArray, transpose: bool = False,
                backend: str | None = None) -> NDArray:
    """(N, 3): ``R[k] @ x`` per row (``R[k].T @ x`` with ``transpose``); R (K, 3, 3), k (N,)
    integer, x (N, 3)."""
    R = np.ascontiguousarray(R, dtype=float)
    k = np.ascontiguousarray(k, dtype=np.int64)
    x = np.ascontiguousarray(x, dtype=float)
    if jit.use_numba(backend):
        return _rotate_kernel(R, k, x, bool(transpose))
    sub = "nji,nj->ni" if transpose else "nij,nj->ni"
    return np.einsum(sub, R[k], x)
