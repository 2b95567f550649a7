"""The numba kernels give the same primitives and verdicts as the numpy reference."""
from __future__ import annotations

import numpy as np
import pytest

from fma_planner.core.primitives import generate
from fma_planner.core.primitives.jit import HAVE_NUMBA, use_numba

pytestmark = pytest.mark.skipif(not HAVE_NUMBA, reason='numba not installed')


def _batch(n, seed):
    rng = np.random.default_rng(seed)
    ends = [rng.uniform(-2, 2, (n, 3)) for _ in range(3)]
    for e in ends:
        e[rng.random((n, 3)) < 0.3] = np.nan                  # every end case occurs
    args = (rng.uniform(-1, 1, (n, 3)), rng.uniform(-3, 3, (n, 3)), rng.uniform(-6, 6, (n, 3)),
            rng.uniform(0.1, 6.0, n), *ends)
    return generate(*args, backend='numpy'), generate(*args, backend='numba')


def test_generation_agrees():
    a, b = _batch(5000, seed=1)
    for name in ('alpha', 'beta', 'gamma', 'cost'):
        assert np.allclose(getattr(a, name), getattr(b, name), rtol=1e-12, atol=1e-12), name


@pytest.mark.parametrize('order', ['depth', 'breadth'])
def test_input_verdicts_and_reasons_identical(order):
    a, b = _batch(5000, seed=2)
    for limits in (dict(f_min=5.0, f_max=25.0, w_max=20.0), dict(f_min=0.0, f_max=15.0,
                                                                  w_max=5.0)):
        ca, ra = a.input_feasibility(**limits, order=order, reasons=True, backend='numpy')
        cb, rb = a.input_feasibility(**limits, order=order, reasons=True, backend='numba')
        assert np.array_equal(ca, cb)
        assert np.array_equal(ra, rb)
        assert len(np.unique(ca)) == 3


def test_position_tests_agree():
    a, _ = _batch(3000, seed=3)
    rng = np.random.default_rng(4)
    for _ in range(4):
        point, normal = rng.uniform(-1, 1, 3), rng.normal(size=3)
        assert np.array_equal(a.plane_feasible(point, normal, backend='numpy'),
                              a.plane_feasible(point, normal, backend='numba'))
    lo, hi = -rng.uniform(1, 3, 3), rng.uniform(1, 3, 3)
    assert np.array_equal(a.box_feasible(lo, hi, backend='numpy'),
                          a.box_feasible(lo, hi, backend='numba'))


def test_backend_names(monkeypatch):
    assert use_numba(None) and use_numba('numba') and not use_numba('numpy')
    monkeypatch.setenv('FMA_PRIMITIVES_BACKEND', 'numpy')
    assert not use_numba(None)
    with pytest.raises(ValueError, match='backend'):
        use_numba('fortran')
