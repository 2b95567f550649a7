"""Unit tests of the mission state machine (fma_planner.core.mission), alone and in closed loop
with the flight manager and a small rigid-body model (same as in test_tracking_controller)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fma_planner.core.flight_manager import FlightManager, Mode
from fma_planner.core.mission import (MissionParams, MissionRunner, Phase, Waypoint,
                                      waypoints_from_flat)

G = 9.81


class Vehicle:
    """Attitude + point mass; first-order rate loop (60, 60, 25)/s, 15 ms thrust lag, floor."""

    def __init__(self, position):
        self.p = np.array(position, dtype=float)
        self.v = np.zeros(3)
        self.rot = Rotation.identity()
        self.w = np.zeros(3)
        self.c = 0.0

    def step(self, thrust, rates, armed, dt=1e-3):
        thrust, rates = (thrust, np.asarray(rates)) if armed else (0.0, np.zeros(3))
        self.w += dt * np.array([60.0, 60.0, 25.0]) * (rates - self.w)
        self.c += dt / 0.015 * (thrust - self.c)
        a = self.rot.apply([0.0, 0.0, self.c]) + np.array([0.0, 0.0, -G])
        self.p += self.v * dt + 0.5 * a * dt * dt
        self.v += a * dt
        self.rot = self.rot * Rotation.from_rotvec(self.w * dt)
        if self.p[2] <= 0.0:
            self.p[2], self.v[:] = 0.0, 0.0
            if self.c < G:
                self.w[:] = 0.0


def run_mission(params: MissionParams, duration: float, start=(0.3, -0.2, 0.0)):
    """Mission (10 Hz) -> FlightManager (50 Hz) -> Vehicle (1 kHz); estimates = truth, 200 Hz."""
    mission, fm, veh = MissionRunner(params), FlightManager(), Vehicle(start)
    events, log = [], []
    cmd = fm.step(0.0)
    for k in range(int(round(duration / 1e-3))):
        t = k * 1e-3
        if k % 5 == 0:
            fm.set_estimate(t, veh.p, veh.v, veh.rot.as_quat())
        if k % 100 == 0:
            actions = mission.step(t, veh.p.copy())
            for ev in actions.events:
                events.append((t, ev))
            if actions.setpoint is not None:
                fm.set_setpoint(t, *actions.setpoint)
            if actions.request_land:
                ok, message = fm.land(t)
                mission.on_land_response(ok, controller_idle=message == 'not flying')
        if k % 20 == 0:
            cmd = fm.step(t)
            for _, _, new in fm.mode_changes:
                mission.on_controller_mode(new.value)
            fm.mode_changes.clear()
            log.append((t, veh.p.copy(), cmd))
        veh.step(cmd.thrust, cmd.rates, cmd.armed)
        if mission.done and cmd.mode is Mode.IDLE:
            break
    return mission, events, log


def test_flat_waypoints_parse_and_validate():
    wps = waypoints_from_flat([1, 0, 1, 0, 1, 1, 1, 1.5])
    assert wps == (Waypoint((1.0, 0.0, 1.0), 0.0), Waypoint((1.0, 1.0, 1.0), 1.5))
    with pytest.raises(ValueError, match='quadruples'):
        waypoints_from_flat([1, 0, 1])
    with pytest.raises(ValueError, match='non-finite'):
        waypoints_from_flat([1, 0, float('nan'), 0])
    with pytest.raises(ValueError, match='tolerance'):
        MissionParams(tolerance=0.0)


def test_full_mission_closed_loop_emits_phases_in_order():
    params = MissionParams(hover_time=2.0, hold_time=0.5)
    mission, events, log = run_mission(params, 60.0)
    assert mission.done
    kinds = [ev.kind for _, ev in events]
    assert kinds == ['takeoff', 'hover', 'waypoint', 'waypoint', 'waypoint', 'waypoint', 'land',
                     'done']
    times = {ev.kind + ev.values.get('index', ''): t for t, ev in events}
    assert times['takeoff'] == pytest.approx(1.0)                     # start_delay
    assert times['waypoint0'] - times['hover'] == pytest.approx(2.0, abs=0.11)
    takeoff = events[0][1]
    assert takeoff.values['target'] == '0.300,-0.200,1.000'
    assert [ev.values['index'] for _, ev in events if ev.kind == 'waypoint'] == ['0', '1', '2', '3']
    assert events[2][1].values['target'] == '1.000,0.000,1.000'
    # the vehicle really got there: hover error small, landed near the last waypoint, motors off
    hover_err = [np.linalg.norm(p - [0.3, -0.2, 1.0]) for t, p, _ in log
                 if times['hover'] + 1.0 <= t < times['waypoint0']]
    assert max(hover_err) < 0.02
    t_end, p_end, cmd_end = log[-1]
    assert cmd_end.mode is Mode.IDLE and not cmd_end.armed
    assert p_end[2] == 0.0 and np.linalg.norm(p_end[:2]) < params.tolerance + 0.02
    # the controller lands straight down from where the vehicle was at the land request
    p_land = next(p for t, p, _ in log if t >= times['land'])
    assert np.linalg.norm(p_end[:2] - p_land[:2]) < 0.02
    assert t_end < 40.0


def test_mission_without_landing_ends_hovering_at_last_waypoint():
    params = MissionParams(hover_time=0.5, hold_time=0.2, land=False,
                           waypoints=(Waypoint((0.5, 0.5, 1.5), 1.0),))
    mission = MissionRunner(params)
    p = np.array([0.0, 0.0, 0.0])
    seen = []
    for k in range(200):
        t = 0.1 * k
        actions = mission.step(t, p)
        seen += [ev.kind for ev in actions.events]
        if actions.setpoint is not None:
            p = actions.setpoint[0]              # a perfect vehicle
        assert not actions.request_land
    assert seen == ['takeoff', 'hover', 'waypoint', 'done']
    assert mission.done and mission.current_setpoint() is None


def test_waits_for_estimate_and_tolerance():
    mission = MissionRunner(MissionParams(start_delay=1.0))
    assert mission.step(0.0, None).events == []
    assert mission.step(5.0, None).events == []             # no estimate yet
    assert mission.step(6.0, [0, 0, 0]).events == []        # first estimate at 6.0
    acts = mission.step(7.0, [0, 0, 0])
    assert [e.kind for e in acts.events] == ['takeoff']
    np.testing.assert_allclose(acts.setpoint[0], [0, 0, 1.0])
    assert mission.step(8.0, [0, 0, 0.85]).events == []     # 0.15 m off > tolerance
    assert mission.step(8.1, [0, 0, float('nan')]).events == []
    assert [e.kind for e in mission.step(8.2, [0, 0, 0.95]).events] == ['hover']


def test_land_is_retried_until_accepted_then_waits_for_idle():
    mission = MissionRunner(MissionParams(hover_time=0.0, waypoints=(), land_retry=1.0))
    mission.step(0.0, [0, 0, 1.0])
    mission.step(1.0, [0, 0, 1.0])                           # takeoff
    mission.step(1.1, [0, 0, 1.0])                           # hover
    acts = mission.step(1.2, [0, 0, 1.0])                    # no waypoints: land
    assert [e.kind for e in acts.events] == ['land'] and acts.request_land
    mission.on_land_response(False)                          # service refused / unavailable
    assert not mission.step(1.5, [0, 0, 1.0]).request_land
    assert mission.step(2.3, [0, 0, 1.0]).request_land
    mission.on_controller_mode('IDLE')                       # not accepted yet: ignored
    assert not mission.done
    mission.on_land_response(True)
    assert not mission.step(3.5, [0, 0, 0.5]).request_land
    mission.on_controller_mode('LANDING')
    assert mission.step(4.0, [0, 0, 0.2]).events == []
    mission.on_controller_mode('IDLE')
    acts = mission.step(5.0, [0, 0, 0.0])
    assert [e.kind for e in acts.events] == ['done'] and mission.phase is Phase.DONE


def test_land_refused_because_already_idle_finishes():
    mission = MissionRunner(MissionParams(hover_time=0.0, waypoints=()))
    for t in (0.0, 1.0, 1.1, 1.2):
        mission.step(t, [0, 0, 1.0])
    assert mission.phase is Phase.LAND
    mission.on_land_response(False, controller_idle=True)
    assert [e.kind for e in mission.step(1.3, [0, 0, 0]).events] == ['done']


def test_waypoints_from_start_are_offsets_of_the_start_xy():
    wps = (Waypoint((0.5, 0.0, 1.2)), Waypoint((0.5, 0.5, 1.0)))
    r = MissionRunner(MissionParams(hover_time=0.0, start_delay=0.0, tolerance=0.05,
                                    hold_time=0.0, waypoints=wps, waypoints_from_start=True))
    r.step(0.0, [3.0, -1.0, 0.0])
    r.step(0.1, [3.0, -1.0, 1.0])            # take-off point reached: hover (0 s) starts
    a = r.step(0.2, [3.0, -1.0, 1.0])        # first waypoint
    assert r.phase is Phase.WAYPOINT
    np.testing.assert_allclose(a.setpoint[0], [3.5, -1.0, 1.2])
    a = r.step(0.3, [3.5, -1.0, 1.2])
    np.testing.assert_allclose(a.setpoint[0], [3.5, -0.5, 1.0])


def _fly_to_first_waypoint(mission: MissionRunner) -> None:
    for t in (0.0, 1.0, 1.1):                                # estimate, takeoff, hover
        mission.step(t, [0, 0, 1.0])
    mission.on_controller_mode('FLYING')
    mission.step(1.2, [0, 0, 1.0])                           # hover_time 0: waypoint 0
    assert mission.phase is Phase.WAYPOINT


def test_gives_up_when_the_controller_cuts_the_motors_mid_mission():
    mission = MissionRunner(MissionParams(hover_time=0.0))
    _fly_to_first_waypoint(mission)
    mission.on_controller_mode('IDLE')                       # a failsafe cut the motors
    acts = mission.step(1.3, [0.2, 0, 0.0])
    assert [e.kind for e in acts.events] == ['aborted', 'done']
    aborted, done = acts.events
    assert 'IDLE' in aborted.values['reason'] and aborted.values['phase'] == 'waypoint'
    assert done.values['outcome'] == 'aborted' and mission.outcome == 'aborted'
    assert mission.done and not acts.request_land and acts.setpoint is None


def test_idle_before_the_first_flight_is_not_a_failure():
    mission = MissionRunner(MissionParams(hover_time=0.0))
    mission.step(0.0, [0, 0, 0])
    mission.on_controller_mode('IDLE')                       # still disarmed at take-off
    assert [e.kind for e in mission.step(1.0, [0, 0, 0]).events] == ['takeoff']
    assert not mission.step(1.5, [0, 0, 0.5]).events and not mission.done


def test_gives_up_when_a_waypoint_is_not_reached_in_time_but_not_while_holding():
    mission = MissionRunner(MissionParams(hover_time=0.0, phase_timeout=5.0, hold_time=10.0))
    _fly_to_first_waypoint(mission)
    assert not mission.step(6.0, [0, 0, 1.0]).events         # 4.8 s in: still trying
    acts = mission.step(6.3, [0, 0, 1.0])                    # 5.1 s: give up
    assert [e.kind for e in acts.events] == ['aborted', 'done']
    assert acts.events[0].values['reason'] == 'waypoint 0 not finished within phase_timeout 5 s'
    holding = MissionRunner(MissionParams(hover_time=0.0, phase_timeout=5.0, hold_time=10.0))
    _fly_to_first_waypoint(holding)
    holding.step(2.0, [1.0, 0, 1.0])                         # reached: holds 10 s
    assert not holding.step(9.0, [1.0, 0, 1.0]).events and not holding.done
    with pytest.raises(ValueError, match='phase_timeout'):
        MissionParams(phase_timeout=-1.0)


def test_a_completed_mission_says_so():
    mission = MissionRunner(MissionParams(hover_time=0.0, waypoints=(), land=False))
    for t in (0.0, 1.0, 1.1):
        acts = mission.step(t, [0, 0, 1.0])
    acts = mission.step(1.2, [0, 0, 1.0])
    assert [e.kind for e in acts.events] == ['done']
    assert acts.events[0].values['outcome'] == 'completed' and mission.outcome == 'completed'
