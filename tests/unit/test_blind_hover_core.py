"""Onboard estimator (4.17)-(4.22), emergency controller (4.24)/(4.30), calibration (4.31)
and the watchdog's command path, on synthetic inputs with known answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_failsafe.core.blind_hover.calibration import thrust_factor_matrix, thrust_factors
from fma_failsafe.core.blind_hover.emergency_controller import emergency_command
from fma_failsafe.core.blind_hover.lateral_estimator import (LateralEstimator, OffboardUpdate,
                                                             VehicleConstants)
from fma_failsafe.core.blind_hover.params import (BlindHoverParams, ControllerParams,
                                                  EstimatorParams)
from fma_failsafe.core.blind_hover.switching import Mode
from fma_failsafe.core.blind_hover.watchdog import BlindHoverWatchdog
from fma_msgs_py.records import RadioCommand

VEHICLE = VehicleConstants(mass=0.5, arm_length=0.17, inertia_xx=2.7e-3, inertia_yy=2.7e-3,
                           torque_to_thrust=0.017)
DT, G = 1.25e-3, 9.81


def test_velocity_integration_follows_4_16():
    est = LateralEstimator(VEHICLE, EstimatorParams(model_weight=0.0))
    est.pitch, est.roll = 0.1, -0.05
    for _ in range(800):
        est.step((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), None, G)
    assert est.vx == pytest.approx(G * math.sin(0.1) * math.cos(-0.05), rel=1e-9)
    assert est.vy == pytest.approx(-G * math.sin(-0.05), rel=1e-9)


def test_gyro_bias_is_removed_and_rate_model_uses_4_4_moments():
    est = LateralEstimator(VEHICLE, EstimatorParams(model_weight=0.0))
    for _ in range(800):
        est.step((0.01, -0.02, 0.0), (0.01, -0.02, 0.0), None, G)
    assert est.roll == pytest.approx(0.0, abs=1e-12)
    assert est.pitch == pytest.approx(0.0, abs=1e-12)
    # with lambda = 1 the rate is the model alone: l (f2 - f4) / I_xx, l (f3 - f1) / I_yy
    est = LateralEstimator(VEHICLE, EstimatorParams(model_weight=0.999999))
    est.step((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.1, 1.3, 1.0), G)
    assert est.p == pytest.approx(0.999999 * DT * 0.17 * 0.1 / 2.7e-3, rel=1e-6)
    assert est.q == pytest.approx(0.999999 * DT * 0.17 * 0.3 / 2.7e-3, rel=1e-6)


@pytest.mark.parametrize('replay', ['stored', 'rebased'])
def test_update_rebases_and_replays_the_last_n_cycles(replay):
    n = 21
    est = LateralEstimator(VEHICLE, EstimatorParams(delay_cycles=n, replay=replay,
                                                    model_weight=0.0))
    q = 0.2
    for _ in range(100):
        est.step((0.0, q, 0.0), (0.0, 0.0, 0.0), None, G)
    est.update(OffboardUpdate(roll=0.0, pitch=0.05, yaw=0.0, velocity_x=1.0, velocity_y=0.0,
                              height=2.0, stamp=0.0), now=100 * DT)
    # (4.21): theta = theta_bar + sum over N + 1 stored rates
    assert est.pitch == pytest.approx(0.05 + (n + 1) * q * DT, rel=1e-9)
    history = list(est.history)[-(n + 1):]
    if replay == 'stored':
        dv = sum(G * math.sin(h[5]) * DT for h in history)     # angles estimated back then
    else:
        dv = sum(G * math.sin(0.05 + i * q * DT) * DT for i in range(n + 1))
    assert est.vx == pytest.approx(1.0 + dv, rel=1e-9)
    assert est.last_height == 2.0 and est.updates == 1


def test_stamp_delay_replays_the_cycles_since_capture():
    est = LateralEstimator(VEHICLE, EstimatorParams(delay_source='stamp', model_weight=0.0))
    for _ in range(200):
        est.step((0.0, 0.1, 0.0), (0.0, 0.0, 0.0), None, G)
    now = 200 * DT
    est.update(OffboardUpdate(0.0, 0.0, 0.0, 0.0, 0.0, 1.0, stamp=now - 80 * DT), now)
    assert est.pitch == pytest.approx(80 * 0.1 * DT, rel=1e-9)


def test_emergency_law_is_4_24_inside_the_limit_and_saturates_at_60_deg():
    p = ControllerParams()
    cmd = emergency_command(0.0, 0.1, 0.5, -0.2, p)
    zeta, wn = 0.7, 2.0
    assert cmd.rates[1] == pytest.approx(-2 * zeta * wn * 0.1 - wn ** 2 / G * 0.5)
    assert cmd.rates[0] == pytest.approx(wn ** 2 / G * -0.2)
    assert cmd.rates[2] == 0.0
    assert cmd.thrust == pytest.approx(G / math.cos(0.1))                 # (4.30)
    # at the limit with a huge speed, the pitch is not driven further
    at_limit = emergency_command(0.0, -math.radians(60), 50.0, 0.0, p)
    assert at_limit.rates[1] == pytest.approx(0.0, abs=1e-12)
    descent = emergency_command(0.0, 0.0, 0.0, 0.0, p, descent_accel=1.0)
    assert descent.thrust == pytest.approx(G - 1.0)


def test_closed_loop_of_4_25_brings_the_speed_to_zero():
    """Point-mass x channel with theta' = q_c (4.23): v decays like the 2nd-order system."""
    p = ControllerParams()
    v, theta = 2.0, 0.0
    for _ in range(int(3.0 / DT)):
        cmd = emergency_command(0.0, theta, v, 0.0, p)
        v += G * math.sin(theta) * DT
        theta += cmd.rates[1] * DT
    assert abs(v) < 0.05


def test_thrust_factors_of_4_31_recover_known_gamma():
    gamma = np.array([0.95, 1.05, 0.98, 1.02])
    m, l, k = 0.5, 0.17, 0.017
    # hover commands that the true gamma turns into zero moments and m g total
    a = thrust_factor_matrix(np.ones(4), l, k, m)      # structure check only
    assert a.shape == (4, 4)
    f_true = np.full(4, m * G / 4)
    f_cmd = f_true / gamma
    assert thrust_factors(f_cmd, l, k, m, G) == pytest.approx(gamma, rel=1e-9)
    with pytest.raises(ValueError, match='positive'):
        thrust_factors([1.0, 1.0, -1.0, 1.0], l, k, m)


def _watchdog(**switching) -> BlindHoverWatchdog:
    params = BlindHoverParams.from_flat({f'switching.{k}': v for k, v in switching.items()})
    return BlindHoverWatchdog(VEHICLE, params)


def test_watchdog_passes_commands_through_and_takes_over_on_the_flag():
    wd = _watchdog()
    cmd = RadioCommand(stamp=0.0, thrust=G, rates=(0.1, 0.0, 0.0))
    assert wd.on_command(cmd, 0.0) is cmd
    wd.on_offboard_state([0, 0, 1.5], [1.0, 0, 0], [0, 0, 0, 1], [0, 0, 0], 0.0, 0.0)
    assert wd.step(DT, (0.0, 0.0, 0.0)) is None
    lost = RadioCommand(stamp=DT, thrust=G, rates=(0.0, 0.0, 0.0), mocap_lost=True)
    assert wd.on_command(lost, DT) is None
    out = wd.step(2 * DT, (0.0, 0.0, 0.0))
    assert wd.mode is Mode.EMERGENCY_HOVER and out.armed
    assert out.rates[1] < 0          # moving +x: pitch back (4.24)
    back = RadioCommand(stamp=3 * DT, thrust=G, rates=(0.0, 0.0, 0.0))
    assert wd.on_command(back, 3 * DT) is back and wd.mode is Mode.NORMAL


def test_params_from_flat_rejects_unknown_and_bad_values():
    with pytest.raises(ValueError, match="unknown blind hover parameter 'switching.nope'"):
        BlindHoverParams.from_flat({'switching.nope': 1.0})
    with pytest.raises(ValueError, match='model_weight'):
        BlindHoverParams.from_flat({'estimator.model_weight': 1.5})
    assert BlindHoverParams.from_flat(BlindHoverParams().flat()) == BlindHoverParams()


def test_lost_gyro_samples_are_filled_so_the_estimate_keeps_the_vehicle_clock():
    """A sample lost on a best-effort topic must not shorten the estimator's integration:
    feeding every 4th sample gives the same angle and velocity as feeding all of them."""
    every, sparse = _watchdog(), _watchdog()
    cmd = RadioCommand(stamp=0.0, thrust=G, rates=(0.0, 0.0, 0.0))
    for wd in (every, sparse):
        wd.on_command(cmd, 0.0)
    gyro = (0.0, 0.2, 0.0)
    for k in range(1, 402):
        every.step(k * DT, gyro)
        if k % 4 == 1:
            sparse.step(k * DT, gyro)
    assert sparse.cycles == every.cycles == 401
    assert sparse.missed_cycles == 300 and every.missed_cycles == 0
    assert sparse.estimator.pitch == pytest.approx(every.estimator.pitch, rel=1e-3)
    assert sparse.estimator.vx == pytest.approx(every.estimator.vx, rel=1e-3)
    assert every.estimator.pitch == pytest.approx(0.2 * 400 * DT, rel=0.02)


def test_commands_during_a_gyro_gap_do_not_look_timed_out():
    """Commands keep coming while no gyro sample arrives for 0.2 s (> the 0.1 s timeout):
    the next cycle sees a fresh command, not one as old as the gap; without any command
    in the gap the timeout does fire."""
    fed, starved = _watchdog(command_timeout=0.1), _watchdog(command_timeout=0.1)
    cmd = RadioCommand(stamp=0.0, thrust=G, rates=(0.0, 0.0, 0.0))
    for wd in (fed, starved):
        wd.on_command(cmd, 0.0)
        wd.on_offboard_state([0, 0, 1.5], [0, 0, 0], [0, 0, 0, 1], [0, 0, 0], 0.0, 0.0)
        for k in range(1, 9):
            wd.step(k * DT, (0.0, 0.0, 0.0))
    for _ in range(10):                  # 50 Hz commands during the gap, onboard clock frozen
        fed.on_command(cmd, 8 * DT)
    fed.step(8 * DT + 0.2, (0.0, 0.0, 0.0))
    starved.step(8 * DT + 0.2, (0.0, 0.0, 0.0))
    assert fed.mode is Mode.NORMAL and not fed.drain_transitions()
    assert starved.mode is Mode.EMERGENCY_HOVER
    assert starved.drain_transitions()[0].reason == 'command_timeout'


def test_first_gyro_sample_late_after_commands_is_no_timeout():
    """At start-up commands arrive before the first gyro sample (onboard clock still 0)."""
    wd = _watchdog(command_timeout=0.1)
    wd.on_command(RadioCommand(stamp=0.0, thrust=G, rates=(0.0, 0.0, 0.0)), 0.0)
    wd.on_offboard_state([0, 0, 0.1], [0, 0, 0], [0, 0, 0, 1], [0, 0, 0], 1.0, 0.0)
    wd.step(1.17, (0.0, 0.0, 0.0))
    assert wd.mode is Mode.NORMAL
