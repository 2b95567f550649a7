"""Entry into the relaxed hover from a level hover (fma_failsafe.experiments.spin_up_reachability /
spin_up_study): model consistency, the analytic yaw-rate bound, the LQR's region of
attraction, and the profile search (a positive control with two opposing propellers lost, the
negative result with three lost)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from fma_failsafe.core.attitude_lqr import control_frame
from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner
from fma_failsafe.experiments.spin_up_reachability import (EntryState, SpinUpModel, detection_state,
                                                     lqr_region_of_attraction, recovery_cost,
                                                     search_profiles, spin_branch,
                                                     yaw_rate_cost)
from fma_failsafe.experiments.spin_up_study import (time_to_yaw_rate, yaw_rate_bound,
                                             yaw_rate_reachable_grid)
from fma_msgs_py.config import load_world


ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope='module')
def strong():
    world = load_world(ROOT / 'config/worlds/single.yaml')
    model = dataclasses.replace(world.vehicles[0].model, thrust_max=10.0)
    vehicle = Multicopter.from_vehicle_model(model, gravity=world.gravity)
    return vehicle, RelaxedHoverPlanner(vehicle), model.motor_time_constant


@pytest.fixture(scope='module')
def three(strong):
    vehicle, planner, tau = strong
    return SpinUpModel(vehicle, planner.design((2, 3, 4)), tau)


def test_spin_branch_is_the_scaled_hover_solution(strong):
    vehicle, planner, _ = strong
    design = planner.design((2, 3, 4))
    omegas, residual = spin_branch(vehicle, design, np.array([0.03, 0.3, 1.0, 1.3]))
    assert residual.max() < 1e-6                      # every scaled state is an equilibrium
    np.testing.assert_allclose(omegas[2], design.model.solution.omega)
    np.testing.assert_allclose(omegas[0], design.model.solution.omega * np.sqrt(0.03))


def test_rollout_step_matches_the_rigid_body_model(three):
    rng = np.random.default_rng(3)
    omega = rng.normal(0, 10, 3)
    force = np.array([5.0])
    dt = 1e-4
    res = three.rollout(np.full((1, 1, 1), 5.0), dt, lqr_time=0.0,
                        start=EntryState(omega=omega, forces=force), dt=dt)
    expected = three.vehicle.angular_acceleration(force, three.idx, omega)
    np.testing.assert_allclose((res.omega[0] - omega) / dt, expected, rtol=1e-6, atol=1e-6)


def test_lqr_holds_the_relaxed_hover_and_fails_from_a_level_hover(three):
    at_hover = EntryState(omega=three.omega_bar, rotation=control_frame(three.n_body),
                          forces=three.f_bar)
    held = three.rollout(np.zeros((1, 0, 1)), 0.1, lqr_time=2.0, start=at_hover)
    assert held.recovered()[0] and abs(held.height_change[0]) < 1e-3
    level = three.rollout(np.zeros((1, 0, 1)), 0.1, lqr_time=2.0,
                          start=detection_state(three, 0.02))
    assert not level.recovered()[0] and level.height_change[0] < -10.0    # tumbles and falls


def test_yaw_rate_bound_holds_for_random_profiles(three):
    rng = np.random.default_rng(0)
    lo, hi = three.vehicle.thrust_min, three.vehicle.thrust_max
    profiles = np.where(rng.random((200, 20, 1)) < 0.5, lo, hi)
    profiles[:50] = rng.uniform(lo, hi, (50, 20, 1))
    profiles[50] = hi                                 # all-out: the fastest yaw spin-up
    res = three.rollout(profiles, 0.05, lqr_time=0.0)
    bound = yaw_rate_bound(three.vehicle, three.design, np.array(1.0))
    assert res.max_yaw_rate.max() <= bound
    assert res.max_yaw_rate.max() > 5.0               # the profiles do spin it up
    t = time_to_yaw_rate(three.vehicle, three.design, 18.0)
    assert yaw_rate_bound(three.vehicle, three.design, np.array(t)) == pytest.approx(18.0)


def test_lqr_region_of_attraction_needs_most_of_the_spin(three):
    roa = lqr_region_of_attraction(three, np.array([0.0, 0.5, 1.0]), np.array([0.0, 45.0]),
                                   samples=6, lqr_time=2.0)
    assert roa[2].min() == 1.0                        # at the hover rates: always
    assert roa[0].max() == 0.0                        # at rest: never


def test_search_finds_the_entry_when_one_exists(strong):
    """Positive control: two opposing lost, from a level hover, the search finds profiles
    after which the LQR holds the relaxed hover (the MuJoCo flight enters it too)."""
    vehicle, planner, tau = strong
    model = SpinUpModel(vehicle, planner.design((2, 4)), tau)
    res = search_profiles(model, 0.25, 5, recovery_cost, start=detection_state(model, 0.02),
                          lqr_time=3.0, population=40, iterations=3, seed=1)
    assert res.recovered > 0
    assert res.best.recovered()[0]
    assert np.all((res.best_profile >= vehicle.thrust_min)
                  & (res.best_profile <= vehicle.thrust_max))
    assert res.best_cost == pytest.approx(float(recovery_cost(res.best)[0]))


def test_search_finds_no_entry_with_three_lost(three):
    start = detection_state(three, 0.02)
    rec = search_profiles(three, 0.5, 10, recovery_cost, start=start, lqr_time=2.0,
                          population=60, iterations=4)
    assert rec.recovered == 0
    yaw = search_profiles(three, 0.5, 10, yaw_rate_cost, start=start, lqr_time=0.0,
                          population=60, iterations=4, seed=1)
    assert 5.0 < -yaw.best_cost < 0.5 * abs(three.omega_bar[2])


def test_grid_reachability_over_estimates_what_profiles_reach(three, strong):
    vehicle, planner, _ = strong
    start = detection_state(three, 0.02)
    res = yaw_rate_reachable_grid(vehicle, three.design, start.omega, float(start.forces[0]),
                                  shape=(21, 26, 13), iterations=60)
    all_out = three.rollout(np.full((1, 20, 1), vehicle.thrust_max), 0.05, lqr_time=0.0,
                            start=start)
    assert res['max_yaw_rate'] >= all_out.max_yaw_rate[0] - 0.5
    assert res['max_yaw_rate'] <= yaw_rate_bound(vehicle, three.design, np.array(60 * 0.02))
    with pytest.raises(ValueError, match='one working propeller'):
        yaw_rate_reachable_grid(vehicle, planner.design((2, 4)), start.omega, 1.0)


def test_rollout_agrees_with_a_tight_rk45_solution(three):
    """The batched semi-implicit step against scipy's RK45 on the same equations, through a
    tumble (|omega| above 100 rad/s on the way): the numbers the entry study rests on."""
    from scipy.integrate import solve_ivp
    v = three.vehicle
    prof = np.array([3.0] * 6 + [10.0] * 8 + [0.2] * 4)          # 50 ms steps, 0.9 s
    kf, kt, ip, spin, tau = (v.thrust_coefficient, v.torque_coefficient, v.rotor_inertia,
                             v.spins[0], three.tau_m)

    def rhs(t, x):
        om, speed = x[:3], x[3]
        command = spin * np.sqrt(prof[min(int(t / 0.05), len(prof) - 1)] / kf) - om[2]
        speed_rate = (command - speed) / tau
        s = speed + om[2]
        f = spin * kf * s * abs(s)
        torque = np.cross(v.positions[0], [0.0, 0.0, 1.0]) * f
        torque[2] += -kt * s * abs(s) - ip * speed_rate
        torque -= np.linalg.norm(om) * (v.drag @ om)
        h = v.inertia @ om
        h[2] += ip * s
        torque -= np.cross(om, h)
        return np.concatenate([v.inertia_inv @ torque, [speed_rate]])

    x0 = np.array([0.0, 0.0, 0.0, spin * np.sqrt(1.226 / kf)])
    ref = solve_ivp(rhs, (0.0, 0.9), x0, max_step=1e-3, rtol=1e-9, atol=1e-9).y[:3, -1]
    res = three.rollout(prof[None, :, None], 0.05, lqr_time=0.0,
                        start=EntryState(forces=np.array([1.226])), dt=1.25e-3)
    assert np.linalg.norm(ref) > 60.0
    np.testing.assert_allclose(res.omega[0], ref, atol=1.0)
