"""Relaxed-hover control (P3 §4, §5.3): linearisation, LQR, onboard controller in the firmware,
command encoding, failure detector, position loop."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fma_failsafe.core.attitude_lqr import control_frame
from fma_failsafe.core.failure_detector import DetectorParams, PropellerLossDetector
from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.core.onboard_relaxed_hover import GyroAttitude, RelaxedHoverOnboard
from fma_failsafe.core.position_loop import PositionLoopParams, RelaxedHoverPositionLoop
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner
from fma_msgs_py.config import load_vehicle_model
from fma_msgs_py.conversions import MessageError, command_to_joy, joy_to_command
from fma_msgs_py.records import RadioCommand, RelaxedHoverCommand
from fma_sim.core.firmware import Firmware

ROOT = Path(__file__).resolve().parents[2]
CASES = [(), (4,), (2, 4), (3, 4), (2, 3, 4)]


@pytest.fixture(scope='module')
def model():
    return load_vehicle_model(ROOT / 'config/vehicles/hummingbird.yaml')


@pytest.fixture(scope='module')
def planner(model) -> RelaxedHoverPlanner:
    return RelaxedHoverPlanner(Multicopter.from_vehicle_model(model))


def _fd_jacobians(att, eps=1e-6):
    x0, u0 = np.zeros(5), np.zeros(att.b.shape[1])
    a = np.column_stack([(att.derivative(x0 + eps * e, u0) - att.derivative(x0 - eps * e, u0))
                         / (2 * eps) for e in np.eye(5)])
    b = np.column_stack([(att.derivative(x0, u0 + eps * e) - att.derivative(x0, u0 - eps * e))
                         / (2 * eps) for e in np.eye(len(u0))])
    return a, b


@pytest.mark.parametrize('failed', CASES, ids=lambda f: f'lost{list(f)}')
def test_linearisation_matches_finite_differences(planner, failed):
    att = planner.design(failed).model
    assert np.abs(att.derivative(np.zeros(5), np.zeros(att.b.shape[1]))).max() < 1e-6  # equilibrium
    a_fd, b_fd = _fd_jacobians(att)
    assert np.allclose(att.a, a_fd, atol=1e-5 * max(1.0, np.abs(att.a).max()))
    assert np.allclose(att.b, b_fd, atol=1e-5 * max(1.0, np.abs(att.b).max()))


@pytest.mark.parametrize('failed', CASES, ids=lambda f: f'lost{list(f)}')
def test_lqr_closed_loop_of_the_linear_model_is_stable(planner, failed):
    """P3 §5.3: stabilisable in all five cases, controllable except two opposing failures."""
    d = planner.design(failed)
    assert d.stable and np.all(d.closed_loop_eigenvalues.real < -0.3)
    assert d.controllable_rank == (4 if failed == (2, 4) else 5)
    assert d.weights_adjusted == (failed == ())       # zero spin: yaw rate needs a small cost
    assert d.gain.shape == (max(len(d.model.solution.working) - 1, 1), 5)
    # same weights for every case (P3): Q = diag(20, 20, 0, 0, 0), R = I
    assert np.allclose(np.diag(d.q)[:4], [20, 20, 0, 0]) and np.allclose(d.r, np.eye(len(d.r)))


def test_two_opposing_entries_match_the_closed_forms(planner, model):
    """(3.62)-(3.66), with C = B and the (f1 - f3) input of (3.25)-(3.26)."""
    att = planner.design((2, 4)).model
    ixx, izz = model.inertia[0, 0], model.inertia[2, 2]
    kxx, kzz = model.drag_coefficients[0], model.drag_coefficients[2]
    m, g, kf, ip = model.mass, 9.81, model.thrust_coefficient, model.rotor_inertia
    r = att.solution.omega[2]
    assert np.allclose(att.c_cb, np.eye(3), atol=1e-6)   # a solved equilibrium (~1e-8)
    a = att.a[2:, 2:]
    assert a[0, 0] == pytest.approx(-kxx * r / ixx, rel=1e-6)
    assert a[2, 2] == pytest.approx(-2 * kzz * r / izz, rel=1e-6)
    a12 = np.sqrt(2 * m * g) * ip / (np.sqrt(kf) * ixx) + (ixx - izz) * r / ixx
    assert a[0, 1] == pytest.approx(a12, rel=1e-6) and a[1, 0] == pytest.approx(-a[0, 1])
    assert np.allclose([a[0, 2], a[1, 2], a[2, 0], a[2, 1]], 0.0, atol=1e-6)
    # one unit of u moves f1 up and f3 down: moment 2 l u about y
    assert att.b[:, 0] == pytest.approx([0, 0, 0, -2 * model.arm_length / ixx, 0], abs=1e-6)


def test_control_frame_maps_n_to_z():
    n = np.array([0.7509, -0.0433, 0.6590])
    c = control_frame(n)
    assert c @ (n / np.linalg.norm(n)) == pytest.approx([0, 0, 1])
    assert np.allclose(c @ c.T, np.eye(3))
    assert np.allclose(control_frame(np.array([0, 0, 1.0])), np.eye(3))


def _hover_command(sol, attitude_xyzw, mass, stamp=0.0, failed=None):
    return RadioCommand(stamp=stamp, thrust=sol.total_thrust / mass, rates=(0.0, 0.0, 0.0),
                        relaxed_hover=RelaxedHoverCommand(
                            failed=failed or sol.failed, direction=(0.0, 0.0, 1.0),
                            attitude=tuple(attitude_xyzw)))


@pytest.mark.parametrize('failed', [(4,), (2, 4), (2, 3, 4)], ids=lambda f: f'lost{list(f)}')
def test_onboard_controller_at_the_hover_gives_the_hover_forces(model, failed):
    onboard = RelaxedHoverOnboard(model)
    sol = onboard.planner.solution(failed)
    q = Rotation.from_matrix(control_frame(sol.thrust_direction)).as_quat()   # n vertical
    forces = onboard.update(_hover_command(sol, q, model.mass), sol.omega, 0.0)
    mid = np.clip(sol.forces, model.thrust_min, model.thrust_max)
    mid[[i - 1 for i in failed]] = 0.0
    assert forces == pytest.approx(mid, abs=1e-6)
    assert np.abs(onboard.last_xi).max() < 1e-9
    # a tilted thrust direction demand moves the forces; saturation keeps them in range
    tilted = RadioCommand(stamp=0.0, thrust=30.0, rates=(0, 0, 0), relaxed_hover=RelaxedHoverCommand(
        failed=failed, direction=(0.5, 0.0, 0.5), attitude=tuple(q)))
    f2 = onboard.update(tilted, sol.omega, 0.00125)
    working = [i for i in range(4) if i + 1 not in failed]
    assert np.all(f2[working] <= model.thrust_max) and np.all(f2[working] >= model.thrust_min)
    assert np.all(f2[[i - 1 for i in failed]] == 0.0)


def test_gyro_attitude_rebases_with_the_stored_gyro():
    att = GyroAttitude()
    w = np.array([3.0, -1.0, 20.0])
    dt = 1.0 / 800
    for k in range(40):
        att.gyro(w, k * dt)
    now = 39 * dt
    stamp = 10 * dt
    r0 = Rotation.from_rotvec([0.1, 0.2, 0.3])
    att.rebase(r0.as_matrix(), stamp, now)
    expected = (r0 * Rotation.from_rotvec(w * (now - stamp))).as_matrix()
    assert np.allclose(att.rotation, expected, atol=1e-9)
    att.gyro(w, now + dt)
    expected = (r0 * Rotation.from_rotvec(w * (now + dt - stamp))).as_matrix()
    assert np.allclose(att.rotation, expected, atol=1e-9)


def test_firmware_runs_the_onboard_controller_through_the_extension_point(model):
    fw = Firmware(model)                          # relaxed_hover comes from the entry point
    rate_cmd = RadioCommand(stamp=0.0, thrust=9.81, rates=(0.0, 0.0, 0.0))
    fw.receive(rate_cmd, 0.0)
    f_rates = fw.update(np.zeros(3), 0.0).copy()
    assert fw.mode == 'rates' and f_rates == pytest.approx([model.mass * 9.81 / 4] * 4)
    planner = RelaxedHoverPlanner(Multicopter.from_vehicle_model(model))
    sol = planner.solution((4,))
    q = Rotation.from_matrix(control_frame(sol.thrust_direction)).as_quat()
    fw.receive(_hover_command(sol, q, model.mass), 0.01)
    f = fw.update(sol.omega, 0.01)
    assert fw.mode == 'relaxed_hover' and fw.motors_on and not fw.onboard_error
    assert f[3] == 0.0 and f[:3] == pytest.approx(sol.forces[:3], abs=1e-6)
    # no controller for the mode: motors off, reason kept
    bare = Firmware(model, onboard_factories={})
    bare.receive(_hover_command(sol, q, model.mass), 0.0)
    assert np.all(bare.update(sol.omega, 0.0) == 0) and not bare.motors_on
    assert 'no onboard controller' in bare.onboard_error
    # the watchdog still applies
    assert np.all(fw.update(sol.omega, 0.01 + model.firmware.command_timeout + 0.01) == 0)


def test_relaxed_hover_command_round_trip_and_bad_input():
    cmd = RadioCommand(stamp=12.5, thrust=10.2, rates=(0, 0, 0), relaxed_hover=RelaxedHoverCommand(
        failed=(2, 3, 4), direction=(0.1, 0.0, 0.99), attitude=(0.0, 0.0, 0.0, 1.0)))
    msg = command_to_joy(cmd)
    assert len(msg.axes) == 8 and list(msg.buttons) == [1, 0, 1, 0b1110]
    back = joy_to_command(msg)
    assert back.relaxed_hover.failed == (2, 3, 4) and back.thrust == pytest.approx(10.2)
    assert back.relaxed_hover.direction == pytest.approx((0.1, 0.0, 0.99))
    plain = joy_to_command(command_to_joy(RadioCommand(stamp=1.0, thrust=9.0, rates=(1, 2, 3))))
    assert plain.relaxed_hover is None and plain.rates == (1, 2, 3)
    msg.axes = list(msg.axes)[:7]
    with pytest.raises(MessageError, match='8|axes'):
        joy_to_command(msg)
    msg.axes = [9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]
    with pytest.raises(MessageError, match='direction'):
        joy_to_command(msg)
    msg.axes, msg.buttons = [9.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], [1, 0, 1, 0]
    with pytest.raises(MessageError, match='failed propellers'):
        joy_to_command(msg)
    msg.buttons = [1, 0, 7, 0]
    with pytest.raises(MessageError, match='mode'):
        joy_to_command(msg)


def test_detector_finds_the_lost_propellers_after_the_persistence():
    det = PropellerLossDetector(4, weight=4.905, params=DetectorParams(persistence=3))
    hover = [1.22, 1.23, 1.22, 1.24]
    assert not det.update(0.0, [0, 0, 0, 0])                 # on the ground: nothing to see
    for k in range(10):
        assert not det.update(0.005 * k, hover)
    loads = [2.0, 0.2, 2.9, 0.0]                             # thrust_min is not a loss
    assert not det.update(1.0, loads) and not det.update(1.005, loads)
    assert det.update(1.010, loads) and det.failed == (4,) and det.detected_at == 1.010
    assert not det.update(1.015, loads)                      # latched, reported once
    more = [2.5, 0.0, 2.5, 0.0]
    for k in range(2):
        assert not det.update(1.02 + 0.005 * k, more)
    assert det.update(1.03, more) and det.failed == (2, 4) and det.detected_at == 1.010
    with pytest.raises(ValueError):
        det.update(1.04, [1.0, 2.0])


def test_position_loop_averages_the_hover_circle_and_commands_thrust():
    period, cos_n = 0.3, 0.9
    loop = RelaxedHoverPositionLoop(PositionLoopParams(integral_gain=0.0), period, cos_n)
    target = np.array([1.0, 2.0, 1.5])
    w = 2 * np.pi / period
    for k in range(200):
        t = k * 0.005
        p = target + 0.01 * np.array([np.cos(w * t), np.sin(w * t), 0.0])
        v = 0.01 * w * np.array([-np.sin(w * t), np.cos(w * t), 0.0])
        loop.add_estimate(t, p, v)
    pos, vel = loop.feedback_state()
    assert np.linalg.norm(pos - target) < 1e-3 and np.linalg.norm(vel) < 5e-3
    accel, n_des = loop.command(1.0, target)
    assert n_des == pytest.approx([0, 0, 1], abs=2e-3) and accel == pytest.approx(9.81 / cos_n,
                                                                                 rel=2e-3)
    raw = RelaxedHoverPositionLoop(PositionLoopParams(averaging=False, integral_gain=0.0),
                                   period, cos_n)
    raw.add_estimate(0.0, target + [0.5, 0.0, 0.0], np.zeros(3))
    _, n_raw = raw.command(0.0, target)
    assert n_raw[0] < -0.05                                  # pushes back towards the target
    with pytest.raises(ValueError):
        RelaxedHoverPositionLoop(PositionLoopParams(), period, 0.0)


def test_single_loss_enters_through_the_opposing_hover(planner):
    from fma_failsafe.core.relaxed_hover_design import RelaxedHoverSequence, entry_failure_set
    v = planner.vehicle
    assert [entry_failure_set(v, (i,)) for i in (1, 2, 3, 4)] == [(1, 3), (2, 4), (1, 3), (2, 4)]
    assert entry_failure_set(v, (2, 4)) is None and entry_failure_set(v, (2, 3, 4)) is None
    seq = RelaxedHoverSequence(planner, (4,))
    assert seq.entering and seq.flying == (2, 4)
    r_bar = planner.solution((2, 4)).omega[2]
    assert not seq.update([0.5, -0.3, 0.5 * r_bar])
    assert seq.update([0.5, -0.3, 0.9 * r_bar]) and seq.flying == (4,) and not seq.entering
    assert not seq.update([0.0, 0.0, 0.0]) and seq.flying == (4,)       # no way back
    direct = RelaxedHoverSequence(planner, (4,), use_entry=False)
    assert not direct.entering and direct.flying == (4,)


def test_detector_ignores_propellers_the_failsafe_switched_off():
    det = PropellerLossDetector(4, weight=4.905, params=DetectorParams(persistence=3,
                                                                       restart_grace=0.1))
    loads = [2.4, 0.0, 2.4, 0.0]
    assert det.update(0.0, loads) is False
    for k in range(1, 4):
        det.update(0.005 * k, loads, switched_off={2})
    assert det.failed == (4,)                                # 2 is off on purpose
    for k in range(4, 20):                                   # back on: spinning up (grace)
        assert not det.update(0.005 * k, [2.0, 0.01, 2.0, 0.0])
    assert det.failed == (4,)
    for k in range(40, 44):                                  # still dead long after: lost
        det.update(0.005 * k, [2.0, 0.01, 2.0, 0.0])
    assert det.failed == (2, 4)
