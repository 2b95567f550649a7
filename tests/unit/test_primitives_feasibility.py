"""Input feasibility (P1 §4.1) against dense sampling, monotonicity, the paper's §8 split, and
the exact plane / box tests (§4.2) against dense sampling, degenerate degrees included."""
from __future__ import annotations

import numpy as np
import pytest

from fma_planner.core.primitives import (InfeasibilityReason, InputFeasibility, generate,
                                         polynomial_range)
from fma_planner.core.primitives.polynomials import quadratic_roots
from fma_planner.core.primitives.jit import HAVE_NUMBA

BACKENDS = ['numpy'] + (['numba'] if HAVE_NUMBA else [])
LIMITS = dict(f_min=5.0, f_max=25.0, w_max=20.0)
F, IND, INF = (InputFeasibility.FEASIBLE, InputFeasibility.INDETERMINABLE,
               InputFeasibility.INFEASIBLE)


def paper_batch(n: int, seed: int):
    """P1 §8: from rest at the origin to p in a 4 m box, v, a in [-2, 2], T in [0.2, 10] s."""
    rng = np.random.default_rng(seed)
    zero = np.zeros(3)
    return generate(zero, zero, zero, rng.uniform(0.2, 10.0, n), rng.uniform(-2, 2, (n, 3)),
                    rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3)))


def moving_batch(n: int, seed: int):
    """Non-rest starts, shorter primitives: many of every verdict."""
    rng = np.random.default_rng(seed)
    return generate(rng.uniform(-1, 1, (n, 3)), rng.uniform(-3, 3, (n, 3)),
                    rng.uniform(-6, 6, (n, 3)), rng.uniform(0.1, 3.0, n),
                    rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3)),
                    rng.uniform(-4, 4, (n, 3)))


def sample_times(P, dt_min: float) -> np.ndarray:
    """(N, M): a grid, every section end the recursion can use, and the jerk roots."""
    levels = int(np.ceil(np.log2(P.T.max() / dt_min))) + 1
    xi = np.unique(np.concatenate([np.linspace(0, 1, 1001),
                                   np.arange(2 ** levels + 1) / 2 ** levels]))
    t = xi[None, :] * P.T[:, None]
    r1, r2 = quadratic_roots(0.5 * P.alpha, P.beta, P.gamma)
    roots = np.concatenate([r1, r2], axis=1)
    roots = np.where((roots > 0) & (roots < P.T[:, None]), roots, 0.0)
    return np.concatenate([t, roots], axis=1)


@pytest.fixture(scope='module')
def sampled_batch():
    P = moving_batch(600, seed=21)
    t = sample_times(P, 0.02)
    return P, P.thrust(t), P.body_rate_norm(t)


@pytest.mark.parametrize('backend', BACKENDS)
@pytest.mark.parametrize('order', ['depth', 'breadth'])
def test_verdicts_agree_with_dense_sampling(backend, order, sampled_batch):
    P, f, w = sampled_batch
    codes, reasons = P.input_feasibility(**LIMITS, dt_min=0.02, order=order, reasons=True,
                                         backend=backend)
    assert min(np.sum(codes == c) for c in (F, IND, INF)) > 20      # all three occur
    ok = codes == F
    assert np.all(f[ok] >= LIMITS['f_min'] - 1e-9) and np.all(f[ok] <= LIMITS['f_max'] + 1e-9)
    assert np.all(w[ok] <= LIMITS['w_max'] + 1e-9)
    assert np.all(reasons[ok] == 0)
    bad = codes == INF
    high = (reasons & InfeasibilityReason.THRUST_HIGH) != 0
    low = (reasons & InfeasibilityReason.THRUST_LOW) != 0
    assert np.all(high[bad] | low[bad])
    assert np.all(f[bad & high].max(axis=1) > LIMITS['f_max'])
    assert np.all(f[bad & low].min(axis=1) < LIMITS['f_min'])
    assert np.all(reasons[codes == IND] != 0)


@pytest.mark.parametrize('backend', BACKENDS)
def test_verdicts_monotone_in_dt_min(backend):
    P = moving_batch(3000, seed=5)
    for order in ('depth', 'breadth'):
        prev = None
        for dt in (0.16, 0.08, 0.04, 0.02, 0.01):
            c = P.input_feasibility(**LIMITS, dt_min=dt, order=order, backend=backend)
            if prev is not None:
                assert np.all(c[prev == F] == F)
                assert np.all(c[prev == INF] == INF)
            prev = c
        assert np.sum(prev == F) > np.sum(P.input_feasibility(**LIMITS, dt_min=0.16) == F)


@pytest.mark.parametrize('backend', BACKENDS)
def test_verdicts_monotone_in_limits(backend):
    P = moving_batch(3000, seed=6)
    tight = dict(f_min=6.0, f_max=20.0, w_max=12.0)
    for order in ('depth', 'breadth'):
        c_tight = P.input_feasibility(**tight, order=order, backend=backend)
        for loose in (dict(tight, f_min=4.0), dict(tight, f_max=30.0), dict(tight, w_max=25.0),
                      LIMITS):
            c_loose = P.input_feasibility(**loose, order=order, backend=backend)
            assert np.all(c_loose[c_tight == F] == F)
            if order == 'breadth':                 # an infeasible section stays infeasible
                assert np.all(c_tight[c_loose == INF] == INF)


def test_paper_split():
    """P1 §8: 91.6 % feasible, 2.0 % indeterminable, 6.4 % infeasible (depth-first order)."""
    P = paper_batch(200_000, seed=2015)
    depth = P.input_feasibility(**LIMITS, dt_min=0.02, order='depth')
    breadth = P.input_feasibility(**LIMITS, dt_min=0.02, order='breadth')
    share = {c: 100 * np.mean(depth == c) for c in (F, IND, INF)}
    assert share[F] == pytest.approx(91.6, abs=0.3)
    assert share[IND] == pytest.approx(2.0, abs=0.3)
    assert share[INF] == pytest.approx(6.4, abs=0.3)
    assert np.array_equal(depth == F, breadth == F)                  # same feasible set
    assert np.all(breadth[depth == INF] == INF)                      # breadth finds more
    assert np.mean(breadth == INF) > np.mean(depth == INF)


def test_short_primitive_is_tested_once():
    """T < dt_min: [0, T] is still tested (the paper's order), only never split."""
    P = generate((0, 0, 0), (0, 0, 0), (0, 0, 0), 0.01, vel=(0, 0, 0.001))
    assert P.input_feasibility(**LIMITS, dt_min=0.02)[0] == F
    Q = generate((0, 0, 0), (0, 0, 0), (0, 0, 0), 0.01, acc=(0, 0, 30.0))
    assert Q.input_feasibility(**LIMITS, dt_min=0.02)[0] == INF


@pytest.mark.parametrize('kwargs, match', [
    (dict(f_min=-1.0), 'f_min'), (dict(f_max=4.0), 'f_max'), (dict(w_max=0.0), 'w_max'),
    (dict(dt_min=0.0), 'dt_min'), (dict(order='random'), 'order'),
    (dict(f_max=float('nan')), 'f_max')])
def test_bad_limits(kwargs, match):
    P = paper_batch(3, seed=0)
    args = dict(LIMITS, dt_min=0.02)
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        P.input_feasibility(**args)


# ------------------------------------------------------------------ position tests
def degenerate_batch(seed: int):
    """Primitives whose distance polynomials have every degree from 5 down to 0."""
    rng = np.random.default_rng(seed)
    n = 400
    p0, v0, a0 = (rng.uniform(-1, 1, (n, 3)) for _ in range(3))
    T = rng.uniform(0.2, 4.0, n)
    pos, vel, acc = (rng.uniform(-3, 3, (n, 3)) for _ in range(3))
    kind = np.arange(n) % 6
    nan = np.nan
    pos[kind != 0] = nan                       # 0: full degree 5
    vel[kind >= 2] = nan                       # 1: v, a fixed -> alpha = 0 (degree 4)
    acc[kind >= 3] = nan                       # 2: a only -> degree 3
    a0[kind >= 4] = 0.0                        # 3: nothing fixed -> degree 2; 4: degree 1
    v0[kind == 5] = 0.0                        # 5: a constant
    return generate(p0, v0, a0, T, pos, vel, acc)


@pytest.fixture(scope='module')
def plane_batches():
    """(primitives, positions on a 2001-point grid) for a degenerate and a moving batch."""
    out = []
    for P in (degenerate_batch(1), moving_batch(300, seed=2)):
        out.append((P, P.position(np.linspace(0.0, 1.0, 2001)[None, :] * P.T[:, None])))
    return out


@pytest.mark.parametrize('backend', BACKENDS)
def test_plane_test_agrees_with_dense_sampling(backend, plane_batches):
    rng = np.random.default_rng(8)
    checked = 0
    for P, x in plane_batches:
        for _ in range(6):
            normal = rng.normal(size=3)
            if rng.random() < 0.5:                # axis aligned, often orthogonal to motion
                normal = np.eye(3)[rng.integers(3)] * rng.choice([-1, 1])
            point = rng.uniform(-1.5, 1.5, 3)
            got = P.plane_feasible(point, normal, backend=backend)
            sampled = ((x - point) @ normal).min(axis=1)
            clear = np.abs(sampled) > 1e-3                 # touching: see the next tests
            assert np.array_equal(got[clear], sampled[clear] >= 0.0)
            checked += clear.sum()
    assert checked > 3000


def _reference_range(c, T):
    """min/max from numpy's companion-matrix roots of the trimmed derivative."""
    P = np.polynomial.Polynomial(np.trim_zeros(c, 'b') if np.any(c) else [0.0])
    t = [0.0, T] + [r.real for r in P.deriv().roots() if abs(r.imag) < 1e-9 and 0 < r.real < T]
    v = P(np.array(t))
    return v.min(), v.max()


def test_polynomial_range_every_degree():
    rng = np.random.default_rng(9)
    for degree in range(6):
        c = np.zeros((100, 6))
        c[:, :degree + 1] = rng.normal(size=(100, degree + 1)) * 10.0 ** -np.arange(degree + 1)
        T = rng.uniform(0.1, 8.0, 100)
        lo, hi = polynomial_range(c, T)
        ref = np.array([_reference_range(c[i], T[i]) for i in range(100)])
        assert np.allclose(lo, ref[:, 0], rtol=1e-9, atol=1e-12)
        assert np.allclose(hi, ref[:, 1], rtol=1e-9, atol=1e-12)
        t = np.linspace(0, 1, 501)[None, :] * T[:, None]
        v = sum(c[:, m, None] * t ** m for m in range(6))
        assert np.all(lo <= v.min(axis=1) + 1e-12) and np.all(hi >= v.max(axis=1) - 1e-12)
    # a double root of the derivative (inflection) and a touching extremum
    c = np.array([[0.0, 0.0, 0.0, 1.0, 0, 0], [1.0, -2.0, 1.0, 0, 0, 0]])   # t^3, (1 - t)^2
    lo, hi = polynomial_range(c, np.array([2.0, 2.0]))
    assert np.allclose(lo, [0.0, 0.0], atol=1e-12) and np.allclose(hi, [8.0, 1.0])


@pytest.mark.parametrize('backend', BACKENDS)
def test_touching_plane_is_feasible(backend):
    """Rest to rest onto the plane: the distance reaches 0 only at T."""
    P = generate((0, 0, 1), (0, 0, 0), (0, 0, 0), 2.0, pos=(0, 0, 0), vel=(0, 0, 0),
                 acc=(0, 0, 0))
    assert P.plane_feasible((0, 0, 0), (0, 0, 1), backend=backend)[0]
    assert not P.plane_feasible((0, 0, 1e-9), (0, 0, 1), backend=backend)[0]
    Q = generate((0, 0, 1), (0, 0, -1), (0, 0, 0), 2.0, pos=(0, 0, 1), vel=(0, 0, 1),
                 acc=(0, 0, 0))
    z = Q.position(np.linspace(0, 2, 200001))[0, :, 2]
    assert Q.plane_feasible((0, 0, z.min() - 1e-7), (0, 0, 1), backend=backend)[0]
    assert not Q.plane_feasible((0, 0, z.min() + 1e-7), (0, 0, 1), backend=backend)[0]


@pytest.mark.parametrize('backend', BACKENDS)
def test_box_equals_six_planes(backend):
    P = paper_batch(3000, seed=4)
    lo, hi = np.full(3, -2.0), np.full(3, 2.0)
    box = P.box_feasible(lo, hi, backend=backend)
    planes = np.ones(len(P), dtype=bool)
    for k in range(3):
        e = np.eye(3)[k]
        planes &= P.plane_feasible(lo, e, backend=backend) & P.plane_feasible(hi, -e,
                                                                              backend=backend)
    assert np.array_equal(box, planes)
    assert 0.2 < box.mean() < 0.8
    where = P.input_feasibility(**LIMITS) == F
    sub = P.box_feasible(lo, hi, where=where, backend=backend)
    assert np.array_equal(sub, box & where)


def test_position_bad_input():
    P = paper_batch(3, seed=1)
    with pytest.raises(ValueError, match='normal'):
        P.plane_feasible((0, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError, match='point'):
        P.plane_feasible((0, 0), (0, 0, 1))
    with pytest.raises(ValueError, match='lower'):
        P.box_feasible((1, 1, 1), (0, 0, 0))
    with pytest.raises(ValueError, match='where'):
        P.box_feasible((-1, -1, -1), (1, 1, 1), where=np.ones(2, dtype=bool))
