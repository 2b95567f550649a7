"""The watchdog in the in-process closed loop (sim core + mocap + radio + offboard side)."""
from __future__ import annotations

from pathlib import Path

from fma_failsafe.experiments.blind_hover_scenarios import (command_loss_trial, recovery_trial,
                                                            speed_trial)

WORLD = Path(__file__).resolve().parents[2] / 'config/worlds/single_p4.yaml'


def test_command_radio_loss_ends_in_a_soft_crash_landing():
    r = command_loss_trial(WORLD, seed=3, height=1.5)
    assert [t[2] for t in r['transitions']] == ['EMERGENCY_HOVER', 'CRASH_LANDING', 'IDLE']
    assert r['transitions'][0][3] == 'command_timeout'
    assert r['touchdown_vertical_speed'] < 2.5
    assert r['drift_m'] < 0.5


def test_short_mocap_outage_hands_back_without_touching_the_floor():
    r = recovery_trial(WORLD, seed=4, height=1.5, outage=1.0)
    assert [t[2] for t in r['transitions']] == ['EMERGENCY_HOVER', 'NORMAL']
    assert 0.0 <= r['handback_delay'] < 0.1
    assert not r['crashed'] and r['min_height'] > 1.2 and r['final_error_m'] < 0.2


def test_emergency_hover_from_2_m_s_brakes_below_the_thesis():
    r = speed_trial(WORLD, 2.0, seed=5)
    assert r['speed_at_cut'] > 1.8 and r['ended_by'] == 'hover_duration'
    assert r['end_speed'] < 1.1            # thesis P4 §5.3: 1.1 m/s
