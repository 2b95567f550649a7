"""The recorded fleet scenario (bags/fleet_faults: config/scenarios/fleet_faults.yaml on the node
graph, 19 processes) still reads, and still shows what each failsafe promises: cf1 (mocap lost)
and cf3 (command radio lost) hover blind for 2 s and crash-land where they were, cf2 (propeller 4
lost) holds a relaxed hover, cf4 flies on untouched; the crossing keeps 0.6 m, nobody collides."""
from __future__ import annotations

import pytest

from fma_sim.cli import scenario_metrics

BAG = 'bags/fleet_faults'


@pytest.fixture(scope='module')
def bag(request):
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    return scenario_metrics.BagData(root / BAG)


@pytest.mark.parametrize('vehicle, fault_at', [('cf1', 15.5), ('cf3', 18.5)])
def test_blind_hover_then_crash_landing_where_it_was(bag, vehicle, fault_at):
    r = scenario_metrics.resolve('failsafe_outcome')(bag, vehicle, fault_at, 'blind_hover')
    t = r['transitions_s']
    assert t['emergency_hover'] < 0.3                     # 0.1 s estimate / 0.2 s command timeout
    assert r['emergency_hover_s'] == pytest.approx(2.0, abs=0.01)
    assert t['idle'] > t['crash_landing'] > t['emergency_hover']
    assert r['hover_drift_m'] < 0.15 and r['hover_mean_speed_mps'] < 0.1
    assert r['touchdown'] is not None and r['touchdown']['distance_m'] < 0.3
    assert r['touchdown']['speed_mps'] < 2.5


def test_relaxed_hover_after_the_propeller_loss(bag):
    r = scenario_metrics.resolve('failsafe_outcome')(bag, 'cf2', 17.0, 'relaxed_hover')
    assert r['transitions_s']['engaged'] < 0.1 and 'entry_done' in r['transitions_s']
    assert r['min_height_m'] > 0.3                        # it never reached the floor
    assert r['settled_after_s'] is not None and r['settled_after_s'] < 5.0
    assert r['rms_last_5s_m'] < 0.03


def test_the_untouched_vehicle_and_the_separation(bag):
    fleet = scenario_metrics.resolve('fleet')(bag, vehicles=['cf4'], start=1.0)['vehicles']
    assert fleet['cf4']['events'] == []                   # no fault, no failsafe touched it
    assert fleet['cf4']['tracking']['rms_m'] < 0.05
    assert fleet['cf4']['final_position'] == pytest.approx([1.0, -1.0, 2.8], abs=0.1)
    sep = scenario_metrics.resolve('min_separation')(bag, start=1.0)
    assert sep['collisions'] == []
    assert sep['vehicles'] == ['cf1', 'cf2', 'cf3', 'cf4']       # found in the bag
    assert sep['min_m'] > 0.5 and len(sep['pairs']) == 6
