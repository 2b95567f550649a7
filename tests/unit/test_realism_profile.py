"""Unit tests of the realism profile cores: aerodynamics (P6 (6.5)-(6.7)), moving air, vehicle
imperfections, burst losses, mocap artifacts, UWB biases, the profile files and the ideal
profile's identity."""
from __future__ import annotations

import dataclasses

import math
from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.quaternion import yaw_quaternion_xyzw
from fma_msgs_py.records import RadioCommand
from fma_sim.core.aerodynamics import AeroParams, Aerodynamics
from fma_sim.core.air_motion import AirMotion, AirMotionSettings
from fma_sim.core.burst_loss import (BurstProcess, BurstSettings, GilbertElliott,
                                     GilbertElliottSettings)
from fma_sim.core.mocap_artifacts import MocapArtifacts, MocapArtifactSettings
from fma_sim.core.profile import IDEAL, load_profile, parse_profile, vehicle_draw
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.core.uwb_bias import UwbBiasModel, UwbBiasSettings
from fma_sim.core.vehicle_imperfections import ImperfectionSpread

ROOT = Path(__file__).resolve().parents[2]
ARM = 0.17
HUBS = np.array([[ARM, 0, 0], [0, ARM, 0], [-ARM, 0, 0], [0, -ARM, 0]], dtype=float)
P6 = AeroParams(rotor_drag_perpendicular=-1.1e-4, rotor_drag_parallel=-2.3e-4)


def test_rotor_drag_sums_to_p6_model_without_rotation():
    aero = Aerodynamics(P6, HUBS)
    speeds = np.array([-450.0, 460.0, -440.0, 470.0])
    v = np.array([2.0, -1.0, 0.5])
    loads = aero.loads(np.eye(3), v, np.zeros(3), speeds)
    theta_sum = np.abs(speeds).sum()
    expected = np.array([-1.1e-4, -1.1e-4, -2.3e-4]) * theta_sum * v      # (6.5)-(6.7)
    assert np.allclose(loads.force_body, expected)
    assert np.allclose(loads.thrust_factor, 1.0) and np.allclose(loads.force_world, 0.0)


def test_rotor_drag_uses_body_frame_and_opposes_spin():
    aero = Aerodynamics(P6, HUBS)
    yaw90 = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])              # body x = world y
    loads = aero.loads(yaw90, np.array([0.0, 3.0, 0.0]), np.zeros(3), np.full(4, 450.0))
    assert loads.force_body[0] < 0 and abs(loads.force_body[1]) < 1e-12
    spinning = aero.loads(np.eye(3), np.zeros(3), np.array([0.0, 0.0, 15.0]), np.full(4, 450.0))
    assert spinning.torque_body[2] < 0                                   # P3 §5.4: slows the spin
    assert np.allclose(spinning.force_body, 0.0, atol=1e-12)


def test_rotor_drag_rotation_share_leaves_the_spin_to_kd():
    params = dataclasses.replace(P6, rotor_drag_rotation_share=0.0)
    spinning = Aerodynamics(params, HUBS).loads(np.eye(3), np.zeros(3), np.array([0.0, 0.0, 15.0]),
                                                np.full(4, 450.0))
    assert np.allclose(spinning.torque_body, 0.0) and np.allclose(spinning.force_body, 0.0)
    moving = Aerodynamics(params, HUBS).loads(np.eye(3), np.array([2.0, 0.0, 0.0]),
                                              np.array([0.0, 0.0, 15.0]), np.full(4, 450.0))
    assert moving.force_body[0] == pytest.approx(-1.1e-4 * 1800.0 * 2.0)   # (6.5) unchanged
    with pytest.raises(ValueError, match='rotor_drag_rotation_share'):
        Aerodynamics(dataclasses.replace(P6, rotor_drag_rotation_share=1.5), HUBS)


def _blade_element_rolling_moment(thrust: float, spin: float, velocity: np.ndarray) -> np.ndarray:
    """Rolling moment of a rigid propeller (one angle of attack, lift ~ local airspeed squared),
    integrated numerically over azimuth and span: the reference for the closed form."""
    psi = np.linspace(0.0, 2.0 * np.pi, 720, endpoint=False)
    r = np.linspace(0.0, 1.0, 400)[1:]                    # radius R = 1 (the result scales out)
    dirs = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=1)
    tangent = np.sign(spin) * np.cross([0.0, 0.0, 1.0], dirs)      # blade motion direction
    local = abs(spin) * r[None, :] + (tangent @ velocity)[:, None]  # airspeed over the blade
    lift = local ** 2                                               # per unit span, scaled
    arm = np.cross(dirs, [0.0, 0.0, 1.0])[:, None, :]             # r p x (L z) = L r (p x z)
    moment = lift[:, :, None] * r[None, :, None] * arm
    return moment.sum(axis=(0, 1)) * thrust / lift.sum()            # thrust ~ the lift's sum


def test_lift_asymmetry_is_the_blade_element_rolling_moment():
    aero = Aerodynamics(AeroParams(lift_asymmetry=1.0), HUBS[:1])
    v = np.array([3.0, 0.0, 0.0])
    for spin in (400.0, -400.0):
        loads = aero.loads(np.eye(3), v, np.zeros(3), np.array([spin]), np.array([1.0]))
        reference = _blade_element_rolling_moment(1.0, spin, v)
        assert loads.torque_body == pytest.approx(reference, rel=0.02, abs=1e-6)
        # the retreating side lifts less: spinning +z while moving +x rolls about -x
        assert np.sign(loads.torque_body[0]) == -np.sign(spin)
        assert loads.torque_body[0] == pytest.approx(-np.sign(spin) * 1.0 * 3.0 / 400.0)
    assert np.allclose(aero.loads(np.eye(3), v, np.zeros(3), np.array([0.0]),
                                  np.array([0.0])).torque_body, 0.0)      # a stopped propeller


def test_lift_asymmetry_cancels_on_symmetric_vehicles_but_not_one_lost():
    aero = Aerodynamics(AeroParams(lift_asymmetry=1.0), HUBS)
    f = np.full(4, 1.2)
    quad = np.array([450.0, -450.0, 450.0, -450.0])
    translating = aero.loads(np.eye(3), np.array([4.0, -1.0, 0.0]), np.zeros(3), quad, f)
    assert np.allclose(translating.torque_body, 0.0, atol=1e-12)
    spin = np.array([0.0, 0.0, 24.5])
    opposing = aero.loads(np.eye(3), np.zeros(3), spin, np.array([640.0, 0, 640.0, 0]),
                          np.array([2.2, 0, 2.2, 0]))                    # two opposing lost
    assert np.allclose(opposing.torque_body, 0.0, atol=1e-12)
    one_lost = aero.loads(np.eye(3), np.zeros(3), np.array([0.0, 0.0, 19.4]),
                          np.array([580.0, -360.0, 580.0, 0.0]), np.array([2.0, 0.8, 2.0, 0.0]))
    tau = one_lost.torque_body        # the unpaired propeller 2: in the disk plane, steady
    assert abs(tau[2]) < 1e-12 and np.hypot(tau[0], tau[1]) == pytest.approx(
        0.8 * 19.4 * ARM / 360.0)
    with pytest.raises(ValueError, match='lift_asymmetry'):
        Aerodynamics(AeroParams(lift_asymmetry=1.5), HUBS)


def test_air_motion_is_a_gauss_markov_draught():
    settings = AirMotionSettings(horizontal_std=0.4, vertical_std=0.1, time_constant=2.0)
    air = AirMotion(settings, 0.01, np.random.default_rng(5))
    w = np.array([air.step() for _ in range(200_000)])           # 2000 s, 1000 time constants
    assert np.allclose(w.std(axis=0), [0.4, 0.4, 0.1], rtol=0.1)
    x = w[:, 0] - w[:, 0].mean()
    lag = 200                                                    # one time constant
    assert np.dot(x[:-lag], x[lag:]) / np.dot(x, x) == pytest.approx(math.exp(-1.0), abs=0.08)
    assert not AirMotionSettings().active
    with pytest.raises(ValueError, match='air.time_constant'):
        AirMotion(AirMotionSettings(0.1, 0.0, 0.0), 0.01, np.random.default_rng(0))


def test_body_drag_and_thrust_at_angle_of_attack():
    aero = Aerodynamics(AeroParams(body_drag=0.01, thrust_inflow_gain=0.1), HUBS)
    v = np.array([4.0, 0.0, 0.0])
    loads = aero.loads(np.eye(3), v, np.zeros(3), np.full(4, 450.0))
    assert np.allclose(loads.force_world, -0.01 * 4.0 * v)
    pitched_back = np.array([[math.cos(0.3), 0, -math.sin(0.3)], [0, 1, 0],
                             [math.sin(0.3), 0, math.cos(0.3)]])          # z_B tilted to -x
    braking = aero.loads(pitched_back, v, np.zeros(3), np.full(4, 450.0))
    assert np.all(braking.thrust_factor > 1.0)                            # air from below


def test_aero_params_are_checked():
    with pytest.raises(ValueError, match='rotor_drag_perpendicular'):
        Aerodynamics(AeroParams(rotor_drag_perpendicular=1e-4), HUBS)
    assert not AeroParams().active and P6.active


def test_imperfections_are_seeded_per_vehicle_and_settable_by_hand():
    spread = ImperfectionSpread(seed=3, thrust_coefficient_spread=0.03,
                                by_vehicle={'cf2': {'thrust_scale': [1.0, 0.98, 1.0, 1.0]}})
    a, b = spread.for_vehicle('cf1'), spread.for_vehicle('cf1')
    assert a == b and not a.propulsion_neutral
    assert spread.for_vehicle('cf3').thrust_scale != a.thrust_scale
    assert spread.for_vehicle('cf2').thrust_scale == (1.0, 0.98, 1.0, 1.0)
    by_model = dataclasses.replace(spread, by_model={'hummingbird_p4': {
        'gyro_scale': [0.9, 0.9, 1.0], 'thrust_scale': [1.0, 1.0, 1.0, 0.97]}})
    p4 = by_model.for_vehicle('cf2', model='hummingbird_p4')
    assert p4.gyro_scale == (0.9, 0.9, 1.0)                              # the model's value
    assert p4.thrust_scale == (1.0, 0.98, 1.0, 1.0)                      # the vehicle's own wins
    assert by_model.for_vehicle('cf2', model='hummingbird').gyro_scale == \
        spread.for_vehicle('cf2').gyro_scale                             # other models: drawn
    with pytest.raises(ValueError, match='by_model.hummingbird_p4: unknown key'):
        dataclasses.replace(spread, by_model={'hummingbird_p4': {'gyro': 1}}).for_vehicle(
            'cf1', model='hummingbird_p4')
    assert ImperfectionSpread().for_vehicle('cf1').neutral
    with pytest.raises(ValueError, match='unknown key'):
        ImperfectionSpread(by_vehicle={'cf1': {'thrust': 1}}).for_vehicle('cf1')


def test_vehicle_draws_are_other_vehicles_of_the_same_profile():
    lab = load_profile('fma_lab')
    assert vehicle_draw(lab, 0) == lab
    other = vehicle_draw(lab, 3)
    assert other.vehicles.seed == lab.vehicles.seed + 3
    assert dataclasses.replace(other, vehicles=lab.vehicles) == lab    # nothing else changes
    mine, theirs = (p.vehicle('cf1', model='hummingbird_p4') for p in (lab, other))
    assert mine.com_offset != theirs.com_offset and mine.torque_scale != theirs.torque_scale
    assert theirs.gyro_scale == (0.87, 0.87, 1.0)                        # the model's, by hand
    assert theirs.thrust_scale[1] == 0.98                                # cf1's by hand: kept
    with pytest.raises(ValueError, match='>= 0'):
        vehicle_draw(lab, -1)


def test_blind_hover_table_gives_the_means_per_vehicle_draw():
    from fma_failsafe.experiments.blind_hover import _table
    runs = [{'v0': 1.0, 'end_speed': s, 'speed_at_cut': 1.0, 'kinetic_energy_reduction': None,
             'ended_by': 'hover_duration', 'vehicle_draw': d,
             'floor_impact_speed': 3.0 if d == 1 else None}
            for d, s in ((0, 0.4), (0, 0.6), (1, 1.0), (1, 1.2), (2, 0.3))]
    (row,) = _table(runs, [1.0])
    assert row['end_speed_mean'] == 0.7 and row['runs'] == 5
    assert row['end_speed_by_draw'] == [0.5, 1.1, 0.3]
    assert row['floor_impact_speed_by_draw'] == [3.0]


def test_gilbert_elliott_bursts_and_mean_loss():
    s = GilbertElliottSettings(p_good_to_bad=0.02, p_bad_to_good=0.2, loss_good=0.0, loss_bad=1.0)
    ch = GilbertElliott(s, np.random.default_rng(1))
    lost = np.array([ch.lost() for _ in range(100_000)])
    assert lost.mean() == pytest.approx(s.mean_loss, rel=0.1)
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, lost.astype(int), 0])))[::2]
    assert runs.mean() == pytest.approx(1 / 0.2, rel=0.15)                # bursts, not single drops


def test_burst_process_duty_cycle():
    p = BurstProcess(BurstSettings(rate_hz=0.5, mean_duration=0.4), np.random.default_rng(2))
    on = np.array([p.on(t) for t in np.arange(0.0, 2000.0, 0.005)])
    assert on.mean() == pytest.approx(0.2 / 1.2, rel=0.15)


def test_mocap_marker_swap_turns_the_pose():
    art = MocapArtifacts(MocapArtifactSettings(marker_swap=BurstSettings(1000.0, 10.0)),
                         np.random.default_rng(3))
    q = yaw_quaternion_xyzw(0.0)
    art.apply('cf1', 0.0, np.zeros(3), q)
    pos, quat = art.apply('cf1', 0.01, np.zeros(3), q)
    assert np.linalg.norm(pos) == pytest.approx(0.03)
    assert quat[3] == pytest.approx(math.cos(math.radians(45)))
    occl = MocapArtifacts(MocapArtifactSettings(occlusion=BurstSettings(1000.0, 10.0)),
                          np.random.default_rng(3))
    occl.apply('cf1', 0.0, np.zeros(3), q)
    assert occl.apply('cf1', 0.01, np.zeros(3), q) is None


def test_uwb_orientation_bias_depends_on_line_of_sight():
    s = UwbBiasSettings(anchor_bias={0: 0.05}, orientation_linear=-0.2)
    m = UwbBiasModel(s, [0, 1], np.random.default_rng(4))
    level = yaw_quaternion_xyzw(0.0)
    below, _ = m.extra_path(1, 0.0, (0, 0, 1), (3, 0, 0), level)
    above, _ = m.extra_path(1, 0.0, (0, 0, 1), (3, 0, 2), level)
    assert below > 0 > above
    fixed, nlos = m.extra_path(0, 0.0, (0, 0, 1), (3, 0, 1), level)
    assert fixed == pytest.approx(0.05) and not nlos
    with pytest.raises(ValueError, match='unknown anchor'):
        UwbBiasModel(UwbBiasSettings(anchor_bias={9: 0.1}), [0, 1], np.random.default_rng(0))


def test_profile_files_parse_and_errors_name_the_key():
    ideal = load_profile(str(ROOT / 'config/profiles/ideal.yaml'))
    assert dataclasses.replace(ideal, source='') == IDEAL          # the file is the default
    lab = load_profile(str(ROOT / 'config/profiles/fma_lab.yaml'))
    assert lab.aerodynamics.rotor_drag_perpendicular == pytest.approx(-1.1e-4)   # P6 (6.22)
    assert lab.uwb.active and lab.radio.active and lab.mocap.active
    with pytest.raises(ConfigError, match='aerodynamics.rotor_drag'):
        parse_profile({'aerodynamics': {'rotor_drags': 1}}, 'x.yaml', 'x')
    with pytest.raises(ConfigError, match='unknown realism profile'):
        load_profile('no_such_profile')
    assert lab.air.active and lab.aerodynamics.rotor_drag_rotation_share == 0.0
    with pytest.raises(ConfigError, match='no aerodynamics feels it'):
        parse_profile({'air': {'horizontal_std': 0.2}}, 'x.yaml', 'x')
    with pytest.raises(ConfigError, match='air.horizontal_std'):
        parse_profile({'aerodynamics': {'body_drag': 0.01}, 'air': {'horizontal_std': -1}},
                      'x.yaml', 'x')


def _fly(profile, steps=1600):
    sim = ArenaSimulation(load_world(ROOT / 'config/worlds/single.yaml'), seed=1, profile=profile)
    sim.set_pose('cf1', [0.0, 0.0, 1.0])
    for k in range(steps):
        if k % 16 == 0:
            sim.send_command('cf1', RadioCommand(stamp=sim.time, thrust=9.81, rates=(0.0, 0.3, 0.0)))
        sim.step(1)
    return sim.truth('cf1'), sim.imu('cf1')


def test_ideal_profile_is_bit_identical_and_lab_differs():
    plain, imu_plain = _fly(None)
    ideal, imu_ideal = _fly(IDEAL)
    assert np.array_equal(plain.position, ideal.position) and imu_plain.gyro == imu_ideal.gyro
    lab_profile = load_profile(str(ROOT / 'config/profiles/fma_lab.yaml'))
    still = dataclasses.replace(lab_profile, air=AirMotionSettings())
    lab, _ = _fly(still)
    assert np.linalg.norm(lab.velocity[:2]) < np.linalg.norm(plain.velocity[:2])   # drag
    draughty, _ = _fly(lab_profile)
    assert not np.array_equal(draughty.position, lab.position)          # the air pushes


def test_world_names_its_profile():
    world = load_world(ROOT / 'config/worlds/single_p4_lab.yaml')
    assert world.profile == 'fma_lab'
    assert load_world(ROOT / 'config/worlds/single_p4.yaml').profile == 'ideal'
    import os
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        sim = ArenaSimulation(world, seed=0)
    finally:
        os.chdir(cwd)
    assert sim.profile.name == 'fma_lab' and sim.profile.aerodynamics.active


def test_vibration_only_with_spinning_rotors():
    sim = ArenaSimulation(load_world(ROOT / 'config/worlds/single.yaml'), seed=0,
                          profile=str(ROOT / 'config/profiles/fma_lab.yaml'))
    sim.step(800)                                          # settled on the floor
    accel_z = []
    for _ in range(200):                                   # on the floor, motors off
        sim.step(1)
        accel_z.append(sim.imu('cf1').accel[2])
    assert np.std(accel_z) < 0.2                           # the IMU's own noise, no vibration


def test_launch_file_profiles_reach_the_in_process_harness(tmp_path, monkeypatch):
    from fma_sim.closed_loop.parts import harness_from_launch
    monkeypatch.chdir(ROOT)
    lab = tmp_path / 'hover_lab.yaml'
    params = ', '.join(str(ROOT / 'config/params' / f) for f in ('sim.yaml', 'control.yaml',
                                                                   'fma_lab.yaml'))
    lab.write_text(f'params: [{params}]\nnodes:\n' + ''.join(
        f'  - {{package: {p}, executable: {e}}}\n' for p, e in (
            ('fma_sim', 'arena'), ('fma_sim', 'mocap'), ('fma_sim', 'radio'),
            ('fma_estimator', 'mocap_estimator'), ('fma_planner', 'controller'))))
    harness, _ = harness_from_launch(lab, seed=0, workdir=ROOT)
    assert harness.sim.profile.name == 'fma_lab' and harness.sim.profile.aerodynamics.active
    assert harness.mocap.artifacts is not None and harness.command_link.burst is not None
    plain, _ = harness_from_launch(ROOT / 'config/launch/hover.yaml', seed=0, workdir=ROOT)
    assert plain.sim.profile.name == 'ideal' and not plain.sim.profile.aerodynamics.active
    assert plain.mocap.artifacts is None and plain.command_link.burst is None
