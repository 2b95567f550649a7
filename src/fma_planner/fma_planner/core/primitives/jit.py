"""numba for the primitive library: the compiled kernels (one primitive per loop iteration) sit
beside their numpy reference in each concern's module (:mod:`.generation`,
:mod:`.input_feasibility`, :mod:`.position_feasibility`, :mod:`.polynomials`); this leaf
holds what they share: the backend choice, the decorator and the array layout.

Why numba: the batch numpy code is bound by array temporaries and by the level-wise
book-keeping of the recursive test (about 0.4 M primitives/s for generate + input); a scalar
loop compiled by LLVM does the same arithmetic without temporaries, visits the sections of
each primitive depth-first on a small stack, and stops on the first decisive section, as the
paper's C++ does. It is a PyPI wheel (no compiler needed) and the numpy code stays the
reference: both give the same verdicts (tests/unit/test_primitives_backends.py).

The kernels are compiled on first use; with ``cache=True`` (only when the cache directory is
writable: ``NUMBA_CACHE_DIR`` or ``__pycache__`` beside this file) later processes load them
from disk. ``FMA_PRIMITIVES_BACKEND=numpy`` forces the numpy code.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np

try:
    import numba
    HAVE_NUMBA = True
except ImportError:   # pragma: no cover - numba is pinned in requirements.txt
    numba = None
    HAVE_NUMBA = False


def _cache_writable() -> bool:
    """numba's cache goes to NUMBA_CACHE_DIR or to __pycache__ next to this file."""
    target = os.environ.get('NUMBA_CACHE_DIR')
    path = Path(target) if target else Path(__file__).resolve().parent / '__pycache__'
    probe = path if path.exists() else path.parent
    return os.access(probe, os.W_OK)


CACHE = HAVE_NUMBA and _cache_writable()


def use_numba(backend: str | None) -> bool:
    """Resolve a backend name: 'numba', 'numpy', or None/'auto' (env FMA_PRIMITIVES_BACKEND,
    else numba when installed)."""
    name = backend or os.environ.get('FMA_PRIMITIVES_BACKEND') or 'auto'
    if name == 'numpy':
        return False
    if name == 'numba':
        if not HAVE_NUMBA:
            raise ValueError("backend 'numba' requested but numba is not installed")
        return True
    if name == 'auto':
        return HAVE_NUMBA
    raise ValueError(f"backend: expected 'numba', 'numpy' or None, got {backend!r}")


def jit(fn):
    if not HAVE_NUMBA:   # pragma: no cover
        return fn
    return numba.njit(cache=CACHE, error_model='numpy', nogil=True)(fn)


@jit
def row(a, i):
    """Row of ``a`` for primitive i: arrays with one row are shared by the whole batch."""
    return i if a.shape[0] > 1 else 0


def compact(a: np.ndarray, readonly: bool = True) -> np.ndarray:
    """A C-contiguous array for the kernels (read-only unless ``readonly`` is False, so that
    each kernel sees one array type); a batch-wide broadcast (stride 0) becomes its single
    row."""
    if a.ndim == 2 and a.shape[0] > 1 and a.strides[0] == 0:
        a = a[:1]
    if not a.flags.c_contiguous or (readonly and a.flags.writeable) or (
            not readonly and not a.flags.writeable):
        a = np.array(a, order='C')
        a.flags.writeable = not readonly
    return a

