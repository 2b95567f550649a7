"""Ball model, flight prediction and the online ball estimator of the catcher (P1 §9)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_planner.core.catcher import (BallEstimator, BallEstimatorConfig, BallModel,
                                      predict_flight)
from fma_sim.core.balls import integrate_flight


def test_drag_free_flight_is_the_parabola():
    f = predict_flight(BallModel(drag=0.0), 1.0, (0, 0, 1), (2, 1, 4), end_height=0.0)
    assert f.reaches_end_height
    t_land = (4 + math.sqrt(16 + 2 * 9.81)) / 9.81
    assert f.end - 1.0 == pytest.approx(t_land, abs=1e-6)
    p, v = f.state([1.5])
    assert p[0] == pytest.approx([1.0, 0.5, 1 + 2 - 0.5 * 9.81 * 0.25], abs=1e-6)
    assert v[0] == pytest.approx([2, 1, 4 - 9.81 * 0.5], abs=1e-9)


def test_prediction_matches_the_arena_reference_flight_with_drag():
    k = 0.018
    p0, v0 = np.array([3.5, 0.2, 1.2]), np.array([-4.0, -0.2, 5.0])
    ref = integrate_flight(p0, v0, k, 9.81, t_max=1.0, floor_z=-np.inf, sample_dt=0.1,
                           rtol=1e-10, atol=1e-12)
    f = predict_flight(BallModel(drag=k), 0.0, p0, v0, end_height=-10.0, horizon=1.0)
    p, _ = f.state(ref.times)
    assert np.abs(p - ref.positions).max() < 1e-4
    nodrag = predict_flight(BallModel(drag=0.0), 0.0, p0, v0, end_height=-10.0, horizon=1.0)
    assert abs(nodrag.state([1.0])[0][0, 0] - p[-1, 0]) > 0.02     # drag matters


def test_prediction_refuses_a_non_finite_state():
    with pytest.raises(ValueError, match='not finite'):
        predict_flight(BallModel(), 0.0, (0, 0, np.nan), (0, 0, 0), 0.0)


def _throw_points(k=0.018, noise=1e-4, seed=0, rate=200.0, duration=1.0):
    rng = np.random.default_rng(seed)
    f = predict_flight(BallModel(drag=k), 0.0, (3.5, 0.0, 1.2), (-5.0, 0.3, 5.5), -10.0,
                       horizon=duration, dt=0.002)
    t = np.arange(0.0, duration, 1.0 / rate)
    p, v = f.state(t)
    return t, p + rng.normal(0, noise, p.shape), v


def test_estimator_tracks_position_velocity_and_fits_the_drag():
    t, p, v = _throw_points()
    est = BallEstimator(BallEstimatorConfig(drag_prior=0.05))      # a poor prior
    for ti, pi in zip(t, p):
        assert est.add(ti, pi, now=ti + 0.005) is None
    e = est.estimate
    assert e is not None and e.free_flight
    assert np.abs(e.velocity - v[-1]).max() < 0.02
    assert np.abs(e.position - p[-1]).max() < 2e-3
    assert est.drag == pytest.approx(0.018, rel=0.2)


def test_estimator_rejects_bad_points_and_keeps_its_state():
    t, p, _ = _throw_points(duration=0.3)
    est = BallEstimator()
    for ti, pi in zip(t, p):
        est.add(ti, pi)
    before = est.estimate
    refused = [est.add(t[-1] + 0.005, [np.nan, 0, 1]), est.add(t[-1], p[-1]),
               est.add(t[-1] + 0.01, p[-1], now=t[-1] + 0.5), est.add(t[-1] + 0.005, p[-1] + [1.0, 0, 0])]
    for problem, text in zip(refused, ('not finite', 'out of order', 'stale', 'jumps')):
        assert text in problem
    assert [r.kind for r in refused] == ['not_finite', 'out_of_order', 'stale', 'jump']
    assert est.estimate is before and est.rejected == 4


def test_estimator_restarts_when_the_ball_is_moved():
    est = BallEstimator()
    for i in range(20):
        est.add(0.005 * i, (0.0, 0.0, 1.0))
    assert est.estimate is not None and not est.estimate.free_flight      # at rest
    msgs = [est.add(0.1 + 0.005 * i, (4.0, 0.0, 1.2)) for i in range(3)]
    assert msgs[0] and msgs[1] and msgs[2] is None                     # third one restarts
    assert est.resets == 1


def test_ball_at_rest_or_carried_is_not_in_free_flight():
    est = BallEstimator()
    for i in range(40):           # carried up at constant acceleration 2 m/s^2
        t = 0.005 * i
        est.add(t, (0.0, 0.0, 1.0 + t * t))
    assert est.estimate is not None and not est.estimate.free_flight
