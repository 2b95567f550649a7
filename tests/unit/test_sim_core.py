"""Unit tests of the arena core: propulsion (P3 §2.1), firmware (P4 §2.3), IMU, simulation."""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py.config import load_vehicle_model, load_world
from fma_msgs_py.records import RadioCommand
from fma_sim.core.firmware import Firmware, mixer_matrix
from fma_sim.core.propulsion import Propulsion
from fma_sim.core.simulation import ArenaSimulation

ROOT = Path(__file__).resolve().parents[2]
MODEL = load_vehicle_model(ROOT / 'config/vehicles/hummingbird.yaml')
G = 9.81


def world(**model_changes):
    w = load_world(ROOT / 'config/worlds/single.yaml')
    if model_changes:
        m = dataclasses.replace(w.vehicles[0].model, **model_changes)
        w = dataclasses.replace(w, vehicles=(dataclasses.replace(w.vehicles[0], model=m),))
    return w


def test_thrust_uses_air_relative_speed_and_handedness():
    p = Propulsion(MODEL)
    p.tau_m = 1e-9                                  # no lag for this check
    omega_body = 438.0 * MODEL.spin_directions      # P3 nominal hover speed
    p.step(omega_body, np.zeros(3), 1e-3)
    assert np.allclose(p.thrusts, MODEL.thrust_coefficient * 438.0 ** 2)
    assert 4 * p.thrusts[0] == pytest.approx(MODEL.mass * G, rel=0.01)   # (3.4): hover at 438
    assert np.allclose(np.sign(p.torques), [1, -1, 1, -1])               # (3.5) with (3.53)
    # with a yaw rate r the air sees Omega + r (eq. 3.6)
    p.step(omega_body, np.array([0.0, 0.0, 24.5]), 1e-3)
    s = omega_body + 24.5
    assert np.allclose(p.thrusts, MODEL.spin_directions * MODEL.thrust_coefficient * s * np.abs(s))


def test_motor_lag_is_first_order_with_model_time_constant():
    p = Propulsion(MODEL)
    target = 400.0 * MODEL.spin_directions
    dt = 1.25e-3
    n = round(MODEL.motor_time_constant / dt)
    for _ in range(n):
        p.step(target, np.zeros(3), dt)
    assert np.allclose(p.speeds / target, 1 - math.exp(-n * dt / MODEL.motor_time_constant))


def test_cut_propeller_removes_thrust_torque_and_momentum():
    p = Propulsion(MODEL)
    p.cut(2)
    for _ in range(50):
        p.step(400.0 * MODEL.spin_directions, np.array([0.1, 0.2, 3.0]), 1e-3)
    assert p.thrusts[1] == 0 and p.torques[1] == 0 and p.speeds[1] == 0
    assert p.thrusts[0] > 0
    with pytest.raises(ValueError, match='1..4'):
        p.cut(5)


def test_drag_torque_opposes_rotation_quadratically():
    p = Propulsion(dataclasses.replace(MODEL, rotor_inertia=0.0))
    omega = np.array([2.0, -1.0, 3.0])
    tau = p.body_torque(omega)
    expected = -np.linalg.norm(omega) * np.asarray(MODEL.drag_coefficients) * omega   # (3.8)
    assert np.allclose(tau, expected)


def test_mixer_reproduces_wrench_within_limits():
    fw = Firmware(MODEL)
    wrench = np.array([5.0, 0.02, -0.03, 0.005])
    f = fw.mix(wrench[0], wrench[1:])
    assert np.allclose(mixer_matrix(MODEL) @ f, wrench)


def test_mixer_gives_up_yaw_before_roll_and_pitch():
    fw = Firmware(MODEL)
    f = fw.mix(MODEL.mass * G, np.array([0.05, 0.0, 0.5]))   # huge yaw demand
    wrench = mixer_matrix(MODEL) @ f
    assert wrench[0] == pytest.approx(MODEL.mass * G)
    assert wrench[1] == pytest.approx(0.05)
    assert 0 < wrench[3] < 0.5
    assert f.min() >= MODEL.thrust_min - 1e-12 and f.max() <= MODEL.thrust_max + 1e-12


def test_firmware_motors_off_when_unarmed_or_commands_stop():
    fw = Firmware(MODEL)
    assert not fw.update(np.zeros(3), 0.0).any()               # no command yet
    fw.receive(RadioCommand(stamp=0.0, thrust=G, rates=(0, 0, 0)), 0.0)
    assert fw.update(np.zeros(3), 0.1).sum() == pytest.approx(MODEL.mass * G)
    assert not fw.update(np.zeros(3), 0.1 + MODEL.firmware.command_timeout).any()
    fw.receive(RadioCommand(stamp=1.0, thrust=G, rates=(0, 0, 0), armed=False), 1.0)
    assert not fw.update(np.zeros(3), 1.0).any()


def test_free_fall_and_imu_at_rest():
    sim = ArenaSimulation(world(), seed=3)
    samples = []
    for _ in range(400):                                       # resting on the floor
        sim.step(1)
        samples.append(sim.imu('cf1').accel)
    acc = np.array(samples[100:])
    assert acc.mean(axis=0) == pytest.approx([0, 0, G], abs=0.02)
    assert acc[:, 0].std() == pytest.approx(MODEL.imu.accel_std, rel=0.15)
    sim.set_pose('cf1', [0.0, 0.0, 5.0])
    t0 = sim.time
    sim.step(400)
    fall = 5.0 - sim.truth('cf1').position[2]
    assert fall == pytest.approx(0.5 * G * (sim.time - t0) ** 2, rel=0.01)


def test_hover_thrust_holds_altitude_and_rates_are_tracked():
    sim = ArenaSimulation(world(), seed=4)
    sim.set_pose('cf1', [0.0, 0.0, 3.0])
    def hover(steps: int) -> None:
        for _ in range(steps // 4):
            sim.send_command('cf1', RadioCommand(stamp=sim.time, thrust=G, rates=(0, 0, 0)))
            sim.step(4)

    hover(160)                              # motors spin up (15 ms lag): the vehicle sinks
    v0 = sim.truth('cf1').velocity[2]
    hover(800)                              # then c = g holds the vertical speed
    s = sim.truth('cf1')
    assert abs(s.velocity[2] - v0) < 0.01
    assert np.linalg.norm(s.angular_velocity) < 0.01
    for _ in range(40):                                         # 0.2 s of p = 1 rad/s
        sim.send_command('cf1', RadioCommand(stamp=sim.time, thrust=G, rates=(1.0, 0, 0)))
        sim.step(4)
    assert sim.truth('cf1').angular_velocity[0] == pytest.approx(1.0, abs=0.05)


def test_spawn_yaw_and_quaternion_order():
    w = load_world(ROOT / 'config/worlds/single.yaml')
    w = dataclasses.replace(w, vehicles=(dataclasses.replace(w.vehicles[0], yaw=math.pi / 2),))
    q = ArenaSimulation(w).truth('cf1').quaternion               # ROS order x, y, z, w
    assert q == pytest.approx([0, 0, math.sin(math.pi / 4), math.cos(math.pi / 4)], abs=1e-9)


def test_two_vehicles_fly_independently():
    w = load_world(ROOT / 'config/worlds/pair.yaml')
    sim = ArenaSimulation(w, seed=5)
    start = {n: sim.truth(n).position.copy() for n in sim.vehicle_names}
    for _ in range(200):                                   # only cf2 gets commands
        sim.send_command('cf2', RadioCommand(stamp=sim.time, thrust=12.0, rates=(0, 0, 0)))
        sim.step(4)
    assert sim.truth('cf1').position == pytest.approx(start['cf1'], abs=1e-3)
    assert sim.truth('cf2').position[2] > start['cf2'][2] + 0.5
    assert sim.motors_on('cf2') and not sim.motors_on('cf1')
    with pytest.raises(Exception, match=r"unknown vehicle 'cf3' \(the arena has: cf1, cf2\)"):
        sim.truth('cf3')


def test_propeller_failure_entries_are_parsed_and_validated():
    from fma_sim.core.propeller_faults import parse_propeller_failures
    counts = {'cf1': 4, 'cf2': 4}
    assert parse_propeller_failures(['cf1:1', 'cf1:3', ''], counts) == {'cf1': {1, 3},
                                                                         'cf2': set()}
    for bad, message in ((['cf9:1'], "unknown vehicle 'cf9'"), (['cf1:5'], 'propellers 1..4'),
                         (['cf1-2'], 'expected <vehicle>:<propeller>'),
                         (['cf1:1', 'cf1:2', 'cf1:3', 'cf1:4'], 'cannot lose all')):
        with pytest.raises(ValueError, match=message):
            parse_propeller_failures(bad, counts)
    sim = ArenaSimulation(world(), seed=6)
    sim.set_failed_propellers('cf1', {2})
    assert sim.failed_propellers('cf1') == [2]
    sim.set_failed_propellers('cf1', set())
    assert sim.failed_propellers('cf1') == []
