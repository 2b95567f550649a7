"""Switching logic of P4 §4.3: every transition and its timing to one onboard cycle."""
from __future__ import annotations

import math

import pytest

from fma_failsafe.core.blind_hover.params import SwitchingParams
from fma_failsafe.core.blind_hover.switching import Inputs, Mode, SwitchingLogic

DT = 1.25e-3


def inputs(k: int, command_at: int | None = None, mocap_lost: bool = False, armed: bool = True,
           update_age: float = 0.05, angle: float = 0.0, speed: float = 0.0,
           height: float = 2.0) -> Inputs:
    now = k * DT
    age = math.inf if command_at is None else now - command_at * DT
    return Inputs(now=now, command_age=age, armed=armed, mocap_lost=mocap_lost,
                  update_age=update_age, max_angle=angle, speed=speed, height=height)


def run_cycles(logic: SwitchingLogic, first: int, last: int, **kw) -> dict[Mode, int]:
    """Step cycles first..last; the first cycle each mode was seen."""
    seen: dict[Mode, int] = {}
    for k in range(first, last + 1):
        mode = logic.step(inputs(k, **kw))
        seen.setdefault(mode, k)
    return seen


def test_command_timeout_hover_landing_idle_cycle_exact():
    p = SwitchingParams(command_timeout=0.1, hover_duration=2.0, descent_accel=1.0)
    logic = SwitchingLogic(p)
    # last command at cycle 0, vehicle at 2 m: timeout is 80 cycles, hover 1600, landing 2 s
    seen = run_cycles(logic, 1, 6000, command_at=0)
    assert seen[Mode.EMERGENCY_HOVER] == 81          # first cycle with age > 0.1 s
    assert seen[Mode.CRASH_LANDING] == 81 + 1600      # 2 s later, to the cycle
    landing = math.sqrt(2 * 2.0 / 1.0)
    assert logic.landing_duration == pytest.approx(landing)
    assert abs(seen[Mode.IDLE] - (81 + 1600 + landing / DT)) <= 1
    assert [t.new for t in logic.transitions] == [Mode.EMERGENCY_HOVER, Mode.CRASH_LANDING,
                                                  Mode.IDLE]
    assert logic.transitions[0].reason == 'command_timeout'


def test_mocap_lost_flag_triggers_at_once_and_handback_is_immediate():
    logic = SwitchingLogic()
    assert logic.step(inputs(10, command_at=10)) is Mode.NORMAL
    assert logic.step(inputs(11, command_at=11, mocap_lost=True)) is Mode.EMERGENCY_HOVER
    assert logic.cause == 'mocap_lost'
    run_cycles(logic, 12, 500, command_at=11, mocap_lost=True)
    # mocap back: the first command without the flag hands control back in that cycle
    assert logic.step(inputs(501, command_at=501)) is Mode.NORMAL
    assert logic.transitions[-1].reason == 'mocap back'


@pytest.mark.parametrize('state_cycles', [400, 1700, 2900, 4000])
def test_handback_from_every_emergency_state(state_cycles):
    logic = SwitchingLogic()
    logic.step(inputs(0, command_at=0))
    run_cycles(logic, 1, state_cycles, command_at=0)
    assert logic.mode is not Mode.NORMAL
    k = state_cycles + 1
    assert logic.step(inputs(k, command_at=k)) is Mode.NORMAL


@pytest.mark.parametrize('kw, why', [({'update_age': 2.0}, 'update'),
                                     ({'angle': math.radians(61)}, 'angle'),
                                     ({'speed': 10.5}, 'speed')])
def test_entry_check_failure_switches_motors_off_at_once(kw, why):
    logic = SwitchingLogic()
    assert logic.step(inputs(0, command_at=0, mocap_lost=True, **kw)) is Mode.MOTORS_OFF
    assert why in logic.transitions[0].reason
    # stays off (no timer) until the cause clears
    assert run_cycles(logic, 1, 5000, command_at=0, mocap_lost=True, **kw) == \
        {Mode.MOTORS_OFF: 1}


def test_entry_check_passes_just_inside_the_limits():
    logic = SwitchingLogic()
    mode = logic.step(inputs(0, command_at=0, mocap_lost=True, update_age=1.99,
                             angle=math.radians(59.9), speed=9.99))
    assert mode is Mode.EMERGENCY_HOVER


def test_disarmed_vehicle_never_enters_the_emergency():
    logic = SwitchingLogic()
    seen = run_cycles(logic, 0, 3000, command_at=0, armed=False)
    assert seen == {Mode.NORMAL: 0}


def test_landing_time_from_the_last_height_and_floor():
    p = SwitchingParams(hover_duration=0.5, descent_accel=2.0, floor_height=0.5)
    logic = SwitchingLogic(p)
    seen = run_cycles(logic, 0, 4000, command_at=0, mocap_lost=True, height=4.5)
    expected = math.sqrt(2 * 4.0 / 2.0)            # 2 s
    assert seen[Mode.CRASH_LANDING] - seen[Mode.EMERGENCY_HOVER] == 400
    assert abs(seen[Mode.IDLE] - seen[Mode.CRASH_LANDING] - expected / DT) <= 1


def test_invalid_parameters_are_named():
    with pytest.raises(ValueError, match='hover_duration'):
        SwitchingParams(hover_duration=-1.0)
    with pytest.raises(ValueError, match='command_timeout'):
        SwitchingParams(command_timeout=float('nan'))
