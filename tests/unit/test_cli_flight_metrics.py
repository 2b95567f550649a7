"""Flight metrics of `fma summary` on synthetic flights with known errors."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_sim.cli import flight_metrics as fm


def test_phases_start_at_their_event_and_end_at_the_next_one_of_the_vehicle():
    events = [(5.0, 'mission/hover', 'cf1'), (1.0, 'mission/takeoff', 'cf1'),
              (2.0, 'mission/takeoff', 'cf2'), (7.0, 'mocap/outage', 'cf1'),
              (9.0, 'mission/waypoint', 'cf1'), (12.0, 'mission/land', 'cf1'),
              (15.0, 'mission/done', 'cf1'), (3.0, 'mission/unknown_kind', 'cf1')]
    phases = fm.phases_from_events(events)
    assert [(p.kind, p.start, p.end) for p in phases['cf1']] == [
        ('takeoff', 1.0, 5.0), ('hover', 5.0, 9.0), ('waypoint', 9.0, 12.0),
        ('land', 12.0, 15.0), ('done', 15.0, math.inf)]
    assert [(p.kind, p.end) for p in phases['cf2']] == [('takeoff', math.inf)]


def test_hold_and_interpolate():
    ref_t, ref_p = [2.0, 0.0], [[2, 2, 2], [0, 0, 0]]        # unsorted on purpose
    held = fm.hold(ref_t, ref_p, [-1.0, 0.0, 1.9, 2.0, 5.0])
    assert np.isnan(held[0]).all()
    assert held[1:, 0].tolist() == [0, 0, 2, 2]
    lin = fm.interpolate(ref_t, ref_p, [-1.0, 0.5, 2.0, 2.5])
    assert np.isnan(lin[0]).all() and np.isnan(lin[3]).all()
    assert lin[1:3, 1].tolist() == [0.5, 2.0]


def synthetic_flight(seed: int = 0):
    """Takeoff 0-2 s, hover 2-6 s at (0,0,1) with known offsets, waypoints 6-10 s, land, done."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 12.0, 0.005)
    truth = np.zeros((len(t), 3))
    truth[:, 2] = np.clip(t / 2, 0, 1)
    hover = (t >= 2) & (t < 6)
    noise = rng.normal(0.0, [0.003, 0.004, 0.002], size=(len(t), 3))
    truth[hover] = [0, 0, 1] + noise[hover]
    ref_t = np.arange(6.0, 10.0, 0.02)
    ref_p = np.stack([ref_t - 6, np.zeros_like(ref_t), np.ones_like(ref_t)], axis=1)
    way = (t >= 6) & (t < 10)
    truth[way] = np.stack([t[way] - 6 - 0.01, np.full(way.sum(), 0.02), np.ones(way.sum())], 1)
    events = [(0.0, 'mission/takeoff', 'cf1'), (2.0, 'mission/hover', 'cf1'),
              (6.0, 'mission/waypoint', 'cf1'), (10.0, 'mission/land', 'cf1'),
              (11.5, 'mission/done', 'cf1')]
    setpoints_t, setpoints_p = [0.0], [[0.0, 0.0, 1.0]]
    scored = hover & (t >= 2 + fm.HOVER_SETTLE)       # the hover error skips the settling second
    return t, truth, setpoints_t, setpoints_p, ref_t, ref_p, events, noise[scored]


def test_vehicle_metrics_recover_the_known_errors():
    t, truth, sp_t, sp_p, ref_t, ref_p, events, hover_noise = synthetic_flight()
    phases = fm.phases_from_events(events)['cf1']
    m = fm.vehicle_metrics('cf1', t, truth, sp_t, sp_p, ref_t, ref_p, phases)
    expected_axes = np.sqrt(np.mean(hover_noise ** 2, axis=0))
    assert m.hover.rms_axes == pytest.approx(expected_axes, rel=1e-9)
    assert m.hover.rms_3d == pytest.approx(np.sqrt(np.sum(expected_axes ** 2)), rel=1e-9)
    assert m.hover.samples == 600 and m.hover.duration == pytest.approx(2.995)
    # tracking: constant offset (-0.01, 0.02, 0) wherever the reference exists (6..9.98 s)
    assert m.tracking.rms_axes == pytest.approx((0.01, 0.02, 0.0), abs=1e-9)
    assert m.tracking.rms_3d == pytest.approx(math.hypot(0.01, 0.02), abs=1e-9)
    assert m.tracking.max_3d == pytest.approx(math.hypot(0.01, 0.02), abs=1e-9)
    assert m.max_error == pytest.approx(max(m.hover.max_3d, m.tracking.max_3d))
    assert m.flight_time == pytest.approx(11.5)


def test_missing_data_gives_empty_stats_not_a_crash():
    t = np.arange(0, 3, 0.01)
    truth = np.zeros((len(t), 3))
    m = fm.vehicle_metrics('cf1', t, truth, [], np.zeros((0, 3)), [], np.zeros((0, 3)), [])
    assert m.hover.samples == 0 and math.isnan(m.hover.rms_3d)
    assert m.flight_time is None and math.isnan(m.max_error)
    truth[150] = np.nan                     # a NaN sample is skipped, not propagated
    phases = [fm.Phase('hover', 0.0, math.inf)]
    m = fm.vehicle_metrics('cf1', t, truth, [0.0], [[0, 0, 0]], [], np.zeros((0, 3)), phases)
    settled = int(np.sum(t >= fm.HOVER_SETTLE))
    assert m.hover.samples == settled - 1 and m.hover.rms_3d == 0.0
    assert m.flight_time is None            # no takeoff event


def test_flight_time_without_done_ends_at_the_last_sample():
    phases = fm.phases_from_events([(1.0, 'mission/takeoff', 'cf1'), (3.0, 'mission/hover', 'cf1')])
    assert fm.flight_time(phases['cf1'], 8.0) == pytest.approx(7.0)
