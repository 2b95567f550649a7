"""Motion primitive generation (P1 §3, Appendix A), cost (1.26), evaluation, rest-to-rest
closed forms and guarantee (§6.1), sampling into a Trajectory, bad input."""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from fma_msgs_py.records import Trajectory
from fma_planner.core.primitives import (InputFeasibility, generate, guaranteed_end_time,
                                         peak_speed, to_trajectory)
from fma_planner.core.primitives import rest_to_rest
from fma_planner.core.primitives.jit import HAVE_NUMBA

BACKENDS = ['numpy'] + (['numba'] if HAVE_NUMBA else [])
G = np.array([0.0, 0.0, -9.81])
CASES = list(itertools.product([True, False], repeat=3))      # (pos, vel, acc) fixed?


def _random_case(rng, n, fixed):
    """n random start states and ends with the components of ``fixed`` set, others NaN."""
    p0, v0, a0 = (rng.uniform(-2, 2, (n, 3)) for _ in range(3))
    T = rng.uniform(0.3, 5.0, n)
    ends = [rng.uniform(-2, 2, (n, 3)) if f else np.full((n, 3), np.nan) for f in fixed]
    return p0, v0, a0, T, ends


@pytest.mark.parametrize('backend', BACKENDS)
@pytest.mark.parametrize('fixed', CASES, ids=lambda f: ''.join('pva'[i] if f[i] else '-'
                                                               for i in range(3)))
def test_boundary_conditions_and_free_end_optimality(fixed, backend):
    rng = np.random.default_rng(7)
    p0, v0, a0, T, (pf, vf, af) = _random_case(rng, 200, fixed)
    P = generate(p0, v0, a0, T, pf, vf, af, backend=backend)
    assert np.max(np.abs(P.position(0.0) - p0)) < 1e-12
    assert np.max(np.abs(P.velocity(0.0) - v0)) < 1e-12
    assert np.max(np.abs(P.acceleration(0.0) - a0)) < 1e-12
    pT, vT, aT = P.end_state()
    for is_fixed, got, want in zip(fixed, (pT, vT, aT), (pf, vf, af)):
        if is_fixed:
            assert np.max(np.abs(got - want)) < 1e-9
    Tc = T[:, None]
    scale = 1.0 + np.abs(P.alpha) * Tc ** 2 + np.abs(P.beta) * Tc
    if not fixed[0]:                                      # free position: alpha = 0
        assert np.all(P.alpha == 0.0)
    if not fixed[1]:                                      # free velocity: snap(T) = 0
        assert np.max(np.abs(P.snap(Tc)[:, 0]) / scale) < 1e-9
    if not fixed[2]:                                      # free acceleration: jerk(T) = 0
        assert np.max(np.abs(P.jerk(Tc)[:, 0]) / scale) < 1e-9
    if not any(fixed):
        assert np.all(P.cost == 0.0)


def test_free_components_mix_per_axis():
    """Each axis picks its own case; NaN in one component frees only that one."""
    P = generate((0, 0, 0), (1, 0, 0), (0, 0, 0), 2.0, pos=(1, np.nan, 2),
                 vel=(np.nan, 0.5, 0), acc=(0, np.nan, np.nan))
    pT, vT, aT = P.end_state()
    assert pT[0, 0] == pytest.approx(1) and pT[0, 2] == pytest.approx(2)
    assert vT[0, 1] == pytest.approx(0.5) and vT[0, 2] == pytest.approx(0, abs=1e-12)
    assert aT[0, 0] == pytest.approx(0, abs=1e-12)
    assert P.alpha[0, 1] == 0.0
    assert P.jerk(2.0)[0, 1] == pytest.approx(0, abs=1e-12)


def test_minimum_cost_among_perturbed_trajectories():
    """Adding any jerk perturbation that keeps the end constraints raises the cost."""
    rng = np.random.default_rng(3)
    P = generate((0, 0, 0), (0.5, 0, 0), (0, 0, 1), 1.5, pos=(1, 1, np.nan), vel=(0, np.nan, 0),
                 acc=(np.nan, 0, 0))
    base = float(P.cost[0])
    for _ in range(5):
        other = generate((0, 0, 0), (0.5, 0, 0), (0, 0, 1), 1.5,
                         pos=(1, 1, rng.uniform(-1, 1)), vel=(0, rng.uniform(-1, 1), 0),
                         acc=(rng.uniform(-1, 1), 0, 0))
        assert float(other.cost[0]) >= base - 1e-12


@pytest.mark.parametrize('backend', BACKENDS)
def test_cost_equals_integrated_jerk(backend):
    rng = np.random.default_rng(11)
    for fixed in CASES:
        p0, v0, a0, T, (pf, vf, af) = _random_case(rng, 6, fixed)
        P = generate(p0, v0, a0, T, pf, vf, af, backend=backend)
        for i in range(len(P)):
            one = P[i]
            integral, _ = quad(lambda t: float(np.sum(one.jerk(t) ** 2)), 0.0, T[i],
                               epsabs=1e-12, epsrel=1e-12)
            assert P.cost[i] == pytest.approx(integral / T[i], rel=1e-9, abs=1e-12)


def test_evaluation_shapes_and_derivatives():
    rng = np.random.default_rng(5)
    p0, v0, a0, T, (pf, vf, af) = _random_case(rng, 4, (True, True, True))
    P = generate(p0, v0, a0, T, pf, vf, af)
    assert P.position(0.3).shape == (4, 3)
    assert P.velocity(np.linspace(0, 1, 7)).shape == (4, 7, 3)
    assert P.thrust(np.zeros((4, 5))).shape == (4, 5)
    t, h = np.linspace(0.1, 0.2, 3), 1e-5
    for lower, higher in ((P.position, P.velocity), (P.velocity, P.acceleration),
                          (P.acceleration, P.jerk), (P.jerk, P.snap)):
        numeric = (lower(t + h) - lower(t - h)) / (2 * h)
        assert np.allclose(numeric, higher(t), rtol=1e-6, atol=1e-6)
    n = P.thrust_direction(t)
    u = P.acceleration(t) - G
    assert np.allclose(n * P.thrust(t)[..., None], u)


def test_body_rates_turn_the_thrust_axis():
    """omega (world frame, omega_3 = 0) satisfies n' = omega x n; in the body frame its third
    component is zero; its norm matches |j - (n.j) n| / f."""
    P = generate((0, 0, 1), (1, -0.5, 0), (0.5, 0, 2), 1.2, pos=(2, 1, 1.5), vel=(0, 0, 0),
                 acc=(0, 3, 0))
    t, h = np.linspace(0.05, 1.15, 9), 1e-6
    w = P.body_rates(t)
    n_dot = (P.thrust_direction(t + h) - P.thrust_direction(t - h)) / (2 * h)
    assert np.allclose(np.cross(w, P.thrust_direction(t)), n_dot, atol=1e-6)
    n = P.thrust_direction(t)[0]
    x_axis = np.cross(np.cross(n, (1.0, 0, 0)), n)
    x_axis /= np.linalg.norm(x_axis, axis=1, keepdims=True)
    R = np.stack([x_axis, np.cross(n, x_axis), n], axis=-1)            # R e3 = n
    w_body = P.body_rates(t, attitude=R[None])
    assert np.allclose(w_body[..., 2], 0.0, atol=1e-12)
    assert np.allclose(np.linalg.norm(w_body, axis=-1), P.body_rate_norm(t))


def test_rest_to_rest_closed_forms():
    rng = np.random.default_rng(2)
    for _ in range(5):
        d = rng.uniform(0.2, 4.0)
        e = rng.normal(size=3)
        e /= np.linalg.norm(e)
        T = rng.uniform(0.5, 4.0)
        start = rng.uniform(-1, 1, 3)
        P = generate(start, (0, 0, 0), (0, 0, 0), T, pos=start + d * e, vel=(0, 0, 0),
                     acc=(0, 0, 0))
        xi = np.linspace(0, 1, 201)
        x = P.position(xi * T)[0] - start
        assert np.allclose(x, np.outer(d * (6 * xi ** 5 - 15 * xi ** 4 + 10 * xi ** 3), e),
                           atol=1e-12)                                    # (1.53)-(1.55)
        along = x @ e
        assert along.min() >= -1e-12 and along.max() <= d + 1e-12
        xi_star = 0.5 - math.sqrt(3) / 6                                   # (1.45)-(1.46)
        assert P.acceleration(xi_star * T)[0] @ e == pytest.approx(
            rest_to_rest.peak_acceleration(d, T), rel=1e-9)
        assert np.abs(P.jerk(np.linspace(0, T, 401))[0] @ e).max() == pytest.approx(
            rest_to_rest.peak_jerk(d, T), rel=1e-9)                        # (1.50)
        speed = np.linalg.norm(P.velocity(np.linspace(0, T, 401))[0], axis=1)
        assert speed.max() == pytest.approx(peak_speed(d, T), rel=1e-9)   # (1.56)
        assert P.cost[0] == pytest.approx(720 * d * d / T ** 6, rel=1e-9)
    assert rest_to_rest.end_time_for_speed(2.0, 1.0) == pytest.approx(15 / 4)


def test_rest_to_rest_guarantee():
    """The notes' worked example, then: at the guaranteed T every rest-to-rest primitive of
    length <= d (any direction) keeps the true input limits, and the recursive test proves it
    a little later."""
    b = guaranteed_end_time(1.0, f_min=1.0, f_max=20.0, w_max=10.0)
    assert (b.t_f_min, b.t_f_max, b.t_w_max) == pytest.approx((0.810, 0.753, 1.817), abs=1e-3)
    f_min, f_max, w_max, d = 5.0, 25.0, 20.0, 3.0
    T = guaranteed_end_time(d, f_min, f_max, w_max).end_time
    rng = np.random.default_rng(4)
    e = rng.normal(size=(300, 3))
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    e[:2] = [[0, 0, 1], [0, 0, -1]]                                       # along gravity
    ends = e * rng.uniform(0.05, d, (300, 1))
    ends[:2] *= d / np.linalg.norm(ends[:2], axis=1, keepdims=True)
    zero = np.zeros(3)
    P = generate(zero, zero, zero, T, ends, zero, zero)
    t = np.linspace(0, T, 2001)
    f = P.thrust(t)
    assert f.min() >= f_min - 1e-9 and f.max() <= f_max + 1e-9
    assert P.body_rate_norm(t).max() <= w_max + 1e-9
    later = generate(zero, zero, zero, 1.25 * T, ends, zero, zero)
    assert np.all(later.input_feasibility(f_min, f_max, w_max) == InputFeasibility.FEASIBLE)
    with pytest.raises(ValueError, match='f_min'):
        guaranteed_end_time(1.0, 0.0, 20.0, 10.0)


def test_to_trajectory():
    P = generate((0, 0, 1), (0, 0, 0), (0, 0, 0), [1.0, 0.95], pos=(1, 0, 1), vel=(0, 0, 0),
                 acc=(0, 0, 0))
    traj = to_trajectory(P, index=1, rate_hz=50.0, start=3.0, yaw=0.5)
    assert isinstance(traj, Trajectory) and traj.start == 3.0
    times = np.array([p.time for p in traj.points])
    assert times[0] == 0.0 and times[-1] == pytest.approx(0.95)
    assert np.allclose(np.diff(times)[:-1], 0.02)
    for p in traj.points[::7]:
        assert np.allclose(p.position, P[1].position(p.time)[0])
        assert np.allclose(p.velocity, P[1].velocity(p.time)[0])
        assert np.allclose(p.acceleration, P[1].acceleration(p.time)[0])
        assert p.yaw == 0.5
    assert len(to_trajectory(P, index=0, rate_hz=50.0).points) == 51       # 0, 0.02 ... 1.0
    with pytest.raises(ValueError, match='index'):
        to_trajectory(P, index=2)


def test_stateless_and_immutable():
    pf = np.array([[1.0, 0, 0]])
    P1 = generate((0, 0, 0), (0, 0, 0), (0, 0, 0), 1.0, pos=pf)
    P2 = generate((0, 0, 0), (0, 0, 0), (0, 0, 0), 2.0, pos=-pf)
    assert P1.position(1.0)[0, 0] == pytest.approx(1.0)
    assert P2.position(2.0)[0, 0] == pytest.approx(-1.0)
    assert pf.flags.writeable                                             # caller's array
    p0 = np.zeros((1, 3))
    P3 = generate(p0, p0, p0, 1.0, pos=pf)
    p0[0, 0] = 5.0                                                        # no aliasing
    assert P3.p0[0, 0] == 0.0 and P3.position(0.0)[0, 0] == 0.0
    with pytest.raises(AttributeError):
        P1.T = np.array([3.0])
    with pytest.raises(ValueError):
        P1.alpha[0, 0] = 1.0
    assert len(P1[np.array([True])]) == 1


@pytest.mark.parametrize('kwargs, match', [
    (dict(T=0.0), 'T: must be finite and > 0'),
    (dict(T=np.nan), 'T: must be finite'),
    (dict(p0=(0, np.nan, 0)), 'p0: row 0 is not finite'),
    (dict(pos=(np.inf, 0, 0)), 'pos: row 0 is infinite'),
    (dict(vel=np.zeros((2, 3)), T=[1.0, 1.0, 1.0]), 'inconsistent batch sizes'),
    (dict(acc=(1, 2)), r'acc: expected shape \(3,\) or \(N, 3\)'),
    (dict(gravity=(0, 0)), 'gravity'),
    (dict(backend='cuda'), 'backend'),
])
def test_bad_input(kwargs, match):
    args = dict(p0=(0, 0, 0), v0=(0, 0, 0), a0=(0, 0, 0), T=1.0, pos=(1, 0, 0))
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        generate(**args)
