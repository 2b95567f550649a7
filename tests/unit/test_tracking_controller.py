"""Unit tests of the tracking controller, reference shaper and flight modes (fma_planner.core).

Closed-loop tests run the controller at 50 Hz against a small rigid-body model written here:
(4.1)-(4.2) with the onboard rate loop of P4 (4.26) (gains 60, 60, 25 /s) and a 15 ms thrust
lag, integrated at 1 kHz, with a floor at z = 0.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fma_msgs_py.records import Trajectory, TrajectoryPoint
from fma_planner.core.flight_manager import FlightManager, FlightParams, Mode
from fma_planner.core.reference_shaper import (ReferenceGenerator, ReferenceShaper, ShaperLimits,
                                               sample_trajectory)
from fma_planner.core.tracking_controller import (ControllerGains, Reference, TrackingController,
                                                  blind_hover_thrust, split_tilt_yaw)

G = 9.81


class Vehicle:
    """Point-mass + attitude model with first-order body-rate and thrust response."""

    def __init__(self, position=(0.0, 0.0, 1.0), yaw: float = 0.0, hovering: bool = True):
        self.p = np.array(position, dtype=float)
        self.v = np.zeros(3)
        self.rot = Rotation.from_euler('z', yaw)
        self.w = np.zeros(3)
        self.c = G if hovering else 0.0

    def step(self, thrust: float, rates, armed: bool = True, dt: float = 1e-3) -> None:
        thrust = thrust if armed else 0.0
        rates = np.asarray(rates) if armed else np.zeros(3)
        self.w += dt * np.array([60.0, 60.0, 25.0]) * (rates - self.w)
        self.c += dt / 0.015 * (thrust - self.c)
        a = self.rot.apply([0.0, 0.0, self.c]) + np.array([0.0, 0.0, -G])
        self.p += self.v * dt + 0.5 * a * dt * dt
        self.v += a * dt
        self.rot = self.rot * Rotation.from_rotvec(self.w * dt)
        if self.p[2] <= 0.0:                       # floor
            self.p[2], self.v[:] = 0.0, 0.0
            if self.c < G:
                self.w[:] = 0.0

    @property
    def quat(self):
        return self.rot.as_quat()


def fly(ctl: TrackingController, reference, duration: float, vehicle: Vehicle | None = None):
    """Run the 50 Hz controller on the 1 kHz model; returns (times, positions, yaws, outputs)."""
    vehicle = vehicle or Vehicle()
    times, positions, yaws, outputs = [], [], [], []
    out = None
    for k in range(int(round(duration / 1e-3))):
        t = k * 1e-3
        if k % 20 == 0:
            out = ctl.update(vehicle.p, vehicle.v, vehicle.quat, reference(t), 0.02)
            outputs.append(out)
        vehicle.step(out.thrust, out.rates)
        times.append(t)
        positions.append(vehicle.p.copy())
        yaws.append(vehicle.rot.as_euler('ZYX')[0])
    return np.array(times), np.array(positions), np.array(yaws), outputs


def settling_time(times, values, target, band):
    outside = np.nonzero(np.abs(values - target) > band)[0]
    return 0.0 if outside.size == 0 else times[outside[-1]]


# --- tracking controller -------------------------------------------------------------------
def test_hover_at_rest_commands_gravity_and_no_rates():
    out = TrackingController().update([0, 0, 1], [0, 0, 0], [0, 0, 0, 1],
                                      Reference(position=np.array([0.0, 0.0, 1.0])), 0.02)
    assert out.thrust == pytest.approx(G)
    np.testing.assert_allclose(out.rates, 0.0, atol=1e-12)
    assert not out.saturated


def test_step_response_x_is_a_damped_second_order_system():
    """omega_n = 2 rad/s, zeta = 0.7: ideal overshoot 4.6 %, 2 % settling ~ 4/(zeta wn) = 2.9 s."""
    times, pos, _, outs = fly(TrackingController(),
                              lambda t: Reference(position=np.array([1.0, 0.0, 1.0])), 6.0)
    overshoot = pos[:, 0].max() - 1.0
    assert 0.02 < overshoot < 0.08, overshoot
    assert settling_time(times, pos[:, 0], 1.0, 0.02) < 3.0
    assert np.max(np.abs(pos[:, 2] - 1.0)) < 0.01          # height held during the manoeuvre
    assert np.max(np.abs(pos[:, 1])) < 1e-6
    assert abs(pos[-1, 0] - 1.0) < 1e-3
    assert max(o.tilt_error for o in outs) < math.radians(25)


def test_step_response_z_with_integral():
    times, pos, _, _ = fly(TrackingController(),
                           lambda t: Reference(position=np.array([0.0, 0.0, 2.0])), 6.0)
    # the integral (clipped error) adds a little overshoot to the ideal 4.6 %
    assert pos[:, 2].max() - 2.0 < 0.10
    assert settling_time(times, pos[:, 2], 2.0, 0.02) < 4.0


def test_integral_removes_thrust_error():
    """A vehicle that produces only 93 % of the commanded thrust still holds its height."""
    for gain, expect_small in ((0.0, False), (1.0, True)):
        ctl = TrackingController(ControllerGains(integral_gain=gain))
        veh = Vehicle()
        out = None
        for k in range(20000):
            if k % 20 == 0:
                out = ctl.update(veh.p, veh.v, veh.quat, Reference(position=np.array([0, 0, 1.0])),
                                 0.02)
            veh.step(0.93 * out.thrust, out.rates)
        if expect_small:
            assert abs(veh.p[2] - 1.0) < 0.01, veh.p
        else:
            assert veh.p[2] < 0.85        # P only: offset ~ 0.07 g / (0.93 wn^2) ~ 0.18 m


def test_yaw_step_follows_time_constant_and_keeps_position():
    times, pos, yaws, _ = fly(TrackingController(),
                              lambda t: Reference(position=np.array([0.0, 0.0, 1.0]), yaw=1.0), 4.0)
    # first order with tau = 0.4 s plus the rate-loop lag: ~63 % after ~0.45 s
    assert 0.55 < yaws[450] < 0.75, yaws[450]
    assert abs(yaws[-1] - 1.0) < 0.01
    assert np.max(np.abs(pos - [0.0, 0.0, 1.0])) < 1e-3


def test_large_step_respects_tilt_thrust_and_rate_limits():
    gains = ControllerGains()
    times, pos, _, outs = fly(TrackingController(gains),
                              lambda t: Reference(position=np.array([10.0, -5.0, 1.0])), 2.0)
    for o in outs:
        f = o.desired_acceleration + [0, 0, G]
        tilt = math.atan2(np.linalg.norm(f[:2]), f[2])
        assert tilt <= gains.max_tilt + 1e-9
        assert gains.min_thrust <= o.thrust <= gains.max_thrust
        assert max(abs(r) for r in o.rates) <= gains.max_rate + 1e-12
    assert any(o.saturated for o in outs)
    assert np.max(np.abs(pos[:, 2] - 1.0)) < 0.05          # height priority while saturated


def test_thrust_limits_when_falling_and_upside_down():
    gains = ControllerGains()
    ctl = TrackingController(gains)
    out = ctl.update([0, 0, -5], [0, 0, -10], [0, 0, 0, 1],
                     Reference(position=np.array([0.0, 0.0, 1.0])), 0.02)
    assert out.thrust == gains.max_thrust
    upside_down = Rotation.from_euler('x', math.pi).as_quat()
    out = ctl.update([0, 0, 1], [0, 0, 0], upside_down,
                     Reference(position=np.array([0.0, 0.0, 1.0])), 0.02)
    assert out.thrust == gains.min_thrust
    assert out.tilt_error == pytest.approx(math.pi)
    assert max(abs(r) for r in out.rates) == gains.max_rate


def test_split_tilt_yaw_recovers_the_parts():
    tilt = Rotation.from_rotvec([0.3, -0.2, 0.0])
    yaw = Rotation.from_rotvec([0.0, 0.0, 0.7])
    tilt_vec, yaw_angle = split_tilt_yaw((tilt * yaw).as_quat())
    np.testing.assert_allclose(tilt_vec, [0.3, -0.2, 0.0], atol=1e-12)
    assert yaw_angle == pytest.approx(0.7)


def test_feedforward_rates_follow_a_circle_better():
    """A 1 m circle at 1.5 rad/s: jerk feed-forward reduces the tracking error."""
    w, r = 1.5, 1.0

    def circle(t):
        c, s = math.cos(w * t), math.sin(w * t)
        return Reference(position=np.array([r * c, r * s, 1.0]),
                         velocity=np.array([-r * w * s, r * w * c, 0.0]),
                         acceleration=np.array([-r * w * w * c, -r * w * w * s, 0.0]),
                         jerk=np.array([r * w ** 3 * s, -r * w ** 3 * c, 0.0]))

    errors = {}
    for ff in (False, True):
        veh = Vehicle(position=(r, 0.0, 1.0))
        veh.v[:] = [0.0, r * w, 0.0]
        times, pos, _, _ = fly(TrackingController(ControllerGains(feedforward_rates=ff)), circle,
                               8.0, veh)
        ref = np.array([circle(t).position for t in times])
        errors[ff] = float(np.sqrt(np.mean(np.sum((pos - ref)[times > 4.0] ** 2, axis=1))))
    assert errors[True] < 0.02, errors
    assert errors[True] < 0.7 * errors[False], errors


def test_blind_hover_thrust_compensates_tilt():
    assert blind_hover_thrust(None) == G
    q = Rotation.from_euler('y', math.radians(20)).as_quat()
    assert blind_hover_thrust(q) == pytest.approx(G / math.cos(math.radians(20)))


def test_invalid_gains_rejected():
    with pytest.raises(ValueError, match='max_tilt'):
        ControllerGains(max_tilt=math.radians(95))
    with pytest.raises(ValueError, match='min_thrust'):
        ControllerGains(min_thrust=30.0)


# --- reference shaper ----------------------------------------------------------------------
def test_shaper_step_respects_speed_and_accel_limits_and_arrives():
    lim = ShaperLimits(max_speed=1.0, max_accel=2.0, max_yaw_rate=1.0)
    shaper = ReferenceShaper(lim)
    shaper.reset([0, 0, 1], 0.0)
    shaper.set_target([3.0, 4.0, 1.0], 2.0)
    refs = [shaper.step(0.02) for _ in range(500)]
    speeds = [np.linalg.norm(r.velocity) for r in refs]
    accels = [np.linalg.norm(r.acceleration) for r in refs]
    assert max(speeds) <= 1.0 + 1e-9 and max(speeds) > 0.99
    assert max(accels) <= 2.0 + 1e-9
    assert max(abs(r.yaw_rate) for r in refs) <= 1.0 + 1e-9
    # 5 m at 1 m/s plus ramps: there after ~5.5 s, exactly on target at the end
    arrival = next(i for i, r in enumerate(refs) if np.linalg.norm(r.position - [3, 4, 1]) < 0.01)
    assert 5.0 < arrival * 0.02 < 6.5
    np.testing.assert_allclose(refs[-1].position, [3.0, 4.0, 1.0])
    np.testing.assert_allclose(refs[-1].velocity, 0.0)
    assert refs[-1].yaw == pytest.approx(2.0)
    # the path is the straight line
    for r in refs:
        assert abs(4.0 * r.position[0] - 3.0 * r.position[1]) < 1e-9


def test_shaper_yaw_takes_the_short_way():
    shaper = ReferenceShaper()
    shaper.reset([0, 0, 1], 3.0)
    shaper.set_target([0, 0, 1], -3.0)          # 0.28 rad through +-pi
    refs = [shaper.step(0.02) for _ in range(50)]
    assert all(r.yaw_rate >= 0 for r in refs)
    assert refs[-1].yaw == pytest.approx(-3.0)


def _line_trajectory(start=10.0):
    return Trajectory(start=start, points=(
        TrajectoryPoint(0.0, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), yaw=3.0),
        TrajectoryPoint(1.0, (1.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 0.0, 2.0), yaw=-3.0),
        TrajectoryPoint(2.0, (2.0, 0.0, 2.0), (0.0, 0.0, 0.0), yaw=-3.0)))


def test_trajectory_sampling_interpolates_and_holds():
    traj = _line_trajectory()
    before = sample_trajectory(traj, 5.0)
    np.testing.assert_allclose(before.position, [0, 0, 1])
    mid = sample_trajectory(traj, 10.5)
    np.testing.assert_allclose(mid.position, [0.5, 0, 1])
    np.testing.assert_allclose(mid.acceleration, [0, 0, 1.0])
    np.testing.assert_allclose(mid.jerk, [0, 0, 2.0])
    assert abs(mid.yaw) == pytest.approx(math.pi, abs=1e-9)   # interpolated through +-pi
    late = sample_trajectory(traj, 20.0)
    np.testing.assert_allclose(late.position, [2, 0, 2])
    np.testing.assert_allclose(late.velocity, 0.0)


def test_generator_switches_continuously_and_refuses_older_trajectory():
    gen = ReferenceGenerator()
    gen.reset([0, 0, 1], 0.0, t=10.0)
    assert gen.set_trajectory(_line_trajectory(start=10.0))
    ref = gen.update(10.5)
    assert gen.source == 'trajectory'
    assert not gen.set_trajectory(_line_trajectory(start=9.0))
    gen.set_setpoint([0.5, 0.0, 1.0], 0.0)                    # replaces the trajectory
    assert gen.source == 'setpoint'
    nxt = gen.update(10.52)
    assert np.linalg.norm(nxt.position - ref.position) < 0.03    # continuous, not a jump
    for k in range(300):
        nxt = gen.update(10.52 + 0.02 * (k + 1))
    np.testing.assert_allclose(nxt.position, [0.5, 0.0, 1.0])


# --- flight modes --------------------------------------------------------------------------
class Flight:
    """FlightManager + Vehicle, 50 Hz commands, estimates = truth at 200 Hz."""

    def __init__(self, params: FlightParams | None = None, vehicle: Vehicle | None = None):
        self.fm = FlightManager(params=params)
        self.veh = vehicle or Vehicle(position=(0.5, -0.5, 0.0), yaw=0.3, hovering=False)
        self.t = 0.0
        self.cmd = self.fm.step(0.0)
        self.mocap = True
        self.log: list = []

    def run(self, duration: float) -> None:
        for _ in range(int(round(duration / 1e-3))):
            k = int(round(self.t / 1e-3))
            if self.mocap and k % 5 == 0:
                assert self.fm.set_estimate(self.t, self.veh.p, self.veh.v, self.veh.quat) is None
            if k % 20 == 0:
                self.cmd = self.fm.step(self.t)
                self.log.append((self.t, self.cmd))
            self.veh.step(self.cmd.thrust, self.cmd.rates, self.cmd.armed)
            self.t += 1e-3


def test_idle_until_setpoint_then_takeoff_from_where_it_is():
    f = Flight()
    f.run(1.0)
    assert f.cmd.mode is Mode.IDLE and not f.cmd.armed and f.cmd.thrust == 0.0
    assert f.fm.set_setpoint(f.t, [0.5, -0.5, 1.0], 0.3) is None
    f.run(0.02)
    assert f.cmd.mode is Mode.FLYING and f.cmd.armed
    # the reference starts at the vehicle (on the floor), not at the setpoint
    assert f.cmd.reference.position[2] < 0.05
    f.run(5.0)
    np.testing.assert_allclose(f.veh.p, [0.5, -0.5, 1.0], atol=0.01)
    climb = [c.reference.velocity[2] for _, c in f.log if c.reference is not None]
    assert max(climb) <= 1.0 + 1e-9
    assert [(a, b) for _, a, b in f.fm.mode_changes] == [(Mode.IDLE, Mode.FLYING)]


def test_waypoint_step_does_not_saturate():
    f = Flight(vehicle=Vehicle(position=(0, 0, 1.0)))
    f.fm.set_setpoint(0.0, [0, 0, 1.0], 0.0)
    f.run(1.0)
    f.fm.set_setpoint(f.t, [2.0, 1.0, 1.5], 0.0)
    start = len(f.log)
    f.run(5.0)
    outs = [c.control for _, c in f.log[start:]]
    assert not any(o.saturated for o in outs)
    assert max(o.tilt_error for o in outs) < math.radians(20)
    np.testing.assert_allclose(f.veh.p, [2.0, 1.0, 1.5], atol=0.01)


def test_land_descends_and_disarms():
    f = Flight(vehicle=Vehicle(position=(1.0, 1.0, 1.0)))
    f.fm.set_setpoint(0.0, [1.0, 1.0, 1.0], 0.0)
    f.run(1.0)
    assert f.fm.land(f.t) == (True, 'landing')
    assert f.fm.land(f.t)[0]                           # idempotent
    f.run(4.0)
    assert f.cmd.mode is Mode.IDLE and not f.cmd.armed
    assert f.veh.p[2] == 0.0
    np.testing.assert_allclose(f.veh.p[:2], [1.0, 1.0], atol=0.01)
    descent = [c.reference.velocity[2] for _, c in f.log if c.mode is Mode.LANDING]
    assert min(descent) == pytest.approx(-0.4)
    assert [b for _, _, b in f.fm.mode_changes] == [Mode.FLYING, Mode.LANDING, Mode.IDLE]
    assert f.fm.land(f.t) == (False, 'not flying')


def test_mocap_loss_sends_flagged_level_commands_then_recovers():
    f = Flight(vehicle=Vehicle(position=(0, 0, 1.0)))
    f.fm.set_setpoint(0.0, [0, 0, 1.0], 0.0)
    f.run(1.0)
    f.mocap = False
    f.run(0.09)
    assert not f.cmd.mocap_lost                          # within estimate_timeout (0.1 s)
    f.run(0.05)
    assert f.cmd.mocap_lost and f.cmd.armed and f.cmd.mode is Mode.FLYING
    assert f.cmd.rates == (0.0, 0.0, 0.0)
    assert f.cmd.thrust == pytest.approx(G, rel=1e-3)
    f.run(0.5)
    f.mocap = True
    f.run(2.0)
    assert not f.cmd.mocap_lost
    np.testing.assert_allclose(f.veh.p, [0, 0, 1.0], atol=0.02)


def test_bad_inputs_are_refused_and_flight_continues():
    f = Flight(vehicle=Vehicle(position=(0, 0, 1.0)))
    f.fm.set_setpoint(0.0, [0, 0, 1.0], 0.0)
    f.run(0.5)
    assert 'not finite' in f.fm.set_setpoint(f.t, [float('nan'), 0, 1], 0.0)
    assert 'not finite' in f.fm.set_setpoint(f.t, [0, 0, 1], float('inf'))
    assert 'not finite' in f.fm.set_estimate(f.t, [0, 0, float('nan')], [0, 0, 0], [0, 0, 0, 1])
    assert 'not finite' in f.fm.set_estimate(f.t, [0, 0, 1], [0, 0, 0], [0, 0, 0, 0])
    f.run(1.0)
    np.testing.assert_allclose(f.veh.p, [0, 0, 1.0], atol=1e-3)


def test_arm_service_semantics():
    f = Flight(params=FlightParams(auto_arm=False))
    f.run(0.1)
    assert 'auto_arm is off' in f.fm.set_setpoint(f.t, [0, 0, 1], 0.0)
    assert f.fm.arm(f.t, True) == (True, 'armed, holding position')
    f.run(0.1)
    assert f.cmd.mode is Mode.FLYING
    assert f.fm.set_setpoint(f.t, [0.5, -0.5, 0.5], 0.0) is None
    f.run(3.0)
    assert abs(f.veh.p[2] - 0.5) < 0.02
    assert f.fm.arm(f.t, False) == (True, 'disarmed')
    f.run(0.02)
    assert f.cmd.mode is Mode.IDLE and not f.cmd.armed and f.cmd.thrust == 0.0
    stale = FlightManager()
    assert stale.arm(1.0, True) == (False, 'no fresh estimate: cannot arm')


def test_trajectory_arms_and_is_tracked_then_setpoint_takes_over():
    f = Flight(vehicle=Vehicle(position=(0, 0, 1.0)))
    f.run(0.2)
    # a 2 m straight line at 0.5 m/s starting now
    pts = tuple(TrajectoryPoint(0.1 * k, (0.05 * k, 0.0, 1.0), (0.5, 0.0, 0.0))
                for k in range(41))
    assert f.fm.set_trajectory(f.t, Trajectory(start=f.t, points=pts)) is None
    f.run(2.0)
    assert f.cmd.mode is Mode.FLYING and f.fm.reference.source == 'trajectory'
    assert abs(f.veh.p[0] - f.cmd.reference.position[0]) < 0.05
    f.run(6.0)                                         # past the end (t = 4 s): hold the last point
    np.testing.assert_allclose(f.veh.p, [2.0, 0.0, 1.0], atol=0.02)
    f.fm.set_setpoint(f.t, [2.0, 0.5, 1.0], 0.0)
    f.run(3.0)
    np.testing.assert_allclose(f.veh.p, [2.0, 0.5, 1.0], atol=0.01)


def test_flight_manager_idle_state_and_arming_after_sleep():
    """What the controller node sleeps on (nothing to do) and how it arms after waking."""
    from fma_planner.core.flight_manager import FlightManager, Mode

    fm = FlightManager()
    assert fm.has_nothing_to_do
    ok, text = fm.request_arm(0.0)                 # no estimate yet: waits for one
    assert ok and 'next fresh estimate' in text and fm.mode is Mode.IDLE
    assert not fm.has_nothing_to_do
    fm.set_estimate(0.01, [0.0, 0.0, 0.02], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
    fm.step(0.02)
    assert fm.mode is Mode.FLYING
    fm.arm(0.03, False)
    assert fm.has_nothing_to_do
    fm.forget_estimate()
    assert fm.estimate is None and not fm.arm(0.04, True)[0]    # arm refuses without one
