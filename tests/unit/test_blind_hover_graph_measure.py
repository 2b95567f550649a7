"""The node-graph run's measurement (:func:`measure`) and the run-up geometry (:class:`RunUp`)
on synthetic truth: the emergency entry that lasted, floor/net contact, incomplete truth."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_failsafe.experiments.blind_hover_graph import measure
from fma_failsafe.experiments.blind_hover_scenarios import ARENA_HALF, RunUp, run_up

HOVER = 2.0


def _truth(t_end: float, speed=lambda t: 2.0 * math.exp(-(t - 10.0)) if t > 10 else 2.0,
           z=lambda t: 2.0) -> np.ndarray:
    t = np.arange(0.0, t_end, 0.005)
    return np.array([[ti, 0.0, 0.0, z(ti), speed(ti), 0.0, 0.0] for ti in t])


def test_measures_from_the_entry_that_lasted_not_a_spurious_one():
    modes = [(10.0, 'emergency_hover', 'command_timeout'), (10.0, 'normal', 'commands back'),
             (10.5, 'emergency_hover', 'mocap_lost'), (12.5, 'crash_landing', '')]
    r = measure(_truth(15.0), 9.9, modes, HOVER, 0.08, ARENA_HALF)
    assert r['emergency_start'] == 10.5 and r['ended_by'] == 'hover_duration'
    assert r['end_speed'] == pytest.approx(2.0 * math.exp(-2.5), abs=0.01)
    assert r['kinetic_energy_reduction'] == pytest.approx(1 - math.exp(-5.0), abs=0.01)


def test_truth_that_stops_early_is_reported_incomplete():
    r = measure(_truth(11.0), 9.9, [(10.0, 'emergency_hover', 'mocap_lost')], HOVER, 0.08,
                ARENA_HALF)
    assert r['end_speed'] is None and 'truth ends' in r['incomplete']


def test_floor_contact_before_the_end_of_the_hover():
    arr = _truth(15.0, z=lambda t: 2.0 - max(0.0, t - 10.0))
    r = measure(arr, 9.9, [(10.0, 'emergency_hover', 'mocap_lost')], HOVER, 0.08, ARENA_HALF)
    assert r['ended_by'] == 'floor_contact' and r['end_time'] < 11.93


@pytest.mark.parametrize('v0', [1.0, 2.0, 4.0, 8.0])
def test_run_up_reaches_v0_inside_the_arena_and_cuts_after_it(v0):
    geo = RunUp.for_speed(v0)
    traj = run_up(geo.start, 2.0, v0, geo.accel, 0.0, heading_deg=geo.heading_deg)
    cruise = next(p for p in traj.points if np.hypot(*p.velocity[:2]) >= v0 - 1e-9)
    assert geo.along(cruise.position) < geo.cut_distance      # settled before the cut
    assert max(abs(c) for c in geo.start) <= ARENA_HALF - 0.4
    if v0 <= 5.0:                       # the thesis's run: +x, cut at x = 0
        assert geo.heading_deg == 0.0 and geo.cut_point == pytest.approx((0.0, 0.0))
    else:                               # the diagonal: room for the braking after the cut
        remaining = (ARENA_HALF - 0.25 - geo.cut_point[0]) * math.sqrt(2)   # to the nets
        assert geo.heading_deg == 45.0
        assert math.hypot(*geo.cut_point) <= 1.0 and remaining > 7.0
