"""Relaxed hover solutions (P3 §3, §5.2) of the P3 quadrocopter against the thesis's table."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from fma_failsafe.core.hover_solution import solve_hover
from fma_failsafe.core.multicopter import Multicopter
from fma_msgs_py.config import load_vehicle_model

# (3.31)-(3.50): sign-flipped body-relative speeds (rad/s), body rate (rad/s), power (W), r_hvr (m)
THESIS = {
    (): ((438, 438, 438, 438), (0, 0, 0), 36.9, 0.0),
    (4,): ((585, 362, 585, 0), (0.2, 4.3, 19.5), 46.8, 0.006),
    (2, 4): ((643, 0, 643, 0), (0, 0, 24.5), 54.1, 0.0),
    (2, 3, 4): ((1103, 0, 0, 0), (28.0, -1.6, 24.5), 141.0, 0.008),
}


ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def quad() -> Multicopter:
    return Multicopter.from_vehicle_model(
        load_vehicle_model(ROOT / 'config/vehicles/hummingbird.yaml'))


@pytest.mark.parametrize('failed', list(THESIS), ids=lambda f: f'lost{list(f)}')
def test_solution_within_one_percent_of_the_thesis(quad, failed):
    speeds, omega, power, radius = THESIS[failed]
    sol = solve_hover(quad, failed)
    ours = sol.reported_speeds(quad.spins)
    ref = np.array(speeds, dtype=float)
    nz = ref > 0
    assert np.all(np.abs(ours[nz] - ref[nz]) / ref[nz] < 0.01), ours
    assert np.allclose(ours[~nz], 0.0)
    ref_w = np.array(omega, dtype=float)
    if np.linalg.norm(ref_w) > 0:
        assert np.linalg.norm(sol.omega - ref_w) / np.linalg.norm(ref_w) < 0.01, sol.omega
    else:
        assert np.allclose(sol.omega, 0.0, atol=1e-6)
    assert abs(sol.power - power) / power < 0.01
    assert abs(sol.hover_radius - radius) < 1e-3         # thesis rounds to mm
    assert sol.residual < 1e-6


def test_solution_satisfies_the_hover_conditions(quad):
    """(3.15) total thrust, (3.17) zero angular acceleration, lost propellers give nothing,
    Omega = s - r (air-relative speed makes the thrust)."""
    g, m = quad.gravity, quad.mass
    for failed in [(4,), (3, 4), (2, 3, 4)]:
        sol = solve_hover(quad, failed)
        w = sol.omega
        assert sol.total_thrust == pytest.approx(m * g * np.linalg.norm(w) / abs(w[2]), rel=1e-8)
        idx = sol.working
        assert np.abs(quad.angular_acceleration(sol.forces[idx], idx, w)).max() < 1e-6
        lost = [i - 1 for i in failed]
        assert np.all(sol.forces[lost] == 0) and np.all(sol.speeds[lost] == 0)
        s = sol.air_speeds[idx]
        assert np.allclose(quad.spins[idx] * quad.thrust_coefficient * s * np.abs(s),
                           sol.forces[idx])
        assert np.allclose(sol.speeds[idx], s - w[2])
        assert abs(sol.thrust_direction @ w) == pytest.approx(np.linalg.norm(w))   # n || omega
        assert sol.thrust_direction[2] > 0


def test_two_opposing_closed_forms(quad):
    """(3.60)-(3.61): r = sqrt(k_tau m g / (k_f K_zz)); |s| = sqrt(m g / (2 k_f)) is the
    air-relative speed, the body-relative one is |s| + r (notes §2.6)."""
    sol = solve_hover(quad, (2, 4))
    m, g = quad.mass, quad.gravity
    r = math.sqrt(quad.torque_coefficient * m * g / (quad.thrust_coefficient * quad.drag[2, 2]))
    s = math.sqrt(m * g / (2 * quad.thrust_coefficient))
    assert sol.omega[2] == pytest.approx(r, rel=1e-6)
    assert np.allclose(sol.omega[:2], 0.0, atol=1e-6)
    assert np.abs(sol.air_speeds[[0, 2]]) == pytest.approx([s, s], rel=1e-6)
    assert sol.reported_speeds(quad.spins)[[0, 2]] == pytest.approx([s + r, s + r], rel=1e-6)


def test_adjacent_failures_match_up_to_the_mirror_solution(quad):
    """Two adjacent: the thesis's (1067, 218) or its mirror of equal power; the thesis is ~1.5 %
    above the optimum (notes §2.5)."""
    sol = solve_hover(quad, (3, 4))
    speeds = np.sort(sol.reported_speeds(quad.spins)[:2])[::-1]
    assert speeds == pytest.approx([1067, 218], rel=0.01)
    assert sol.power == pytest.approx(129.0, rel=0.02) and sol.power <= 129.0


def test_symmetric_failures_cost_the_same(quad):
    p4 = solve_hover(quad, (4,)).power
    for failed in [(1,), (2,), (3,)]:
        assert solve_hover(quad, failed).power == pytest.approx(p4, rel=1e-4)


def test_bad_failure_sets_are_refused(quad):
    with pytest.raises(ValueError, match='at least one propeller'):
        solve_hover(quad, (1, 2, 3, 4))
    with pytest.raises(ValueError, match='does not exist'):
        solve_hover(quad, (5,))
