"""Catch candidates, stopping primitives, the cycle search and the supervisor (P1 §9)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_planner.core.catcher import (BallModel, CatcherConfig, build_candidates, catch_times,
                                      end_normals, plan_catch, predict_flight, search_stops)
from fma_planner.core.catcher.reference import candidate_paths, plan_to_trajectory
from fma_planner.core.catcher.catch_supervisor import CatcherSupervisor, Mode
from fma_planner.core.primitives import InputFeasibility
from fma_sim.core.throws import ThrowDistribution

HOVER = np.array([0.0, 0.0, 1.5])
G = np.array([0.0, 0.0, -9.81])


def _flight(p=(3.5, 0.3, 1.2), v=(-4.0, -0.3, 5.0), cfg=CatcherConfig(), t0=0.0):
    return predict_flight(BallModel(drag=0.018), t0, p, v, cfg.min_catch_height)


def test_catch_times_respect_count_and_step():
    cfg = CatcherConfig()
    f = _flight()
    t = catch_times(f, 0.0, cfg)
    assert 1 <= t.size <= 20 and t[0] == pytest.approx(f.end)
    assert np.all(-np.diff(t) >= cfg.min_time_step - 1e-12) and t[-1] >= cfg.min_catch_time
    late = catch_times(f, f.end - 0.1, cfg)                    # 40 ms of window: 3 times
    assert late.size == 3 and np.allclose(-np.diff(late), 0.02)
    assert catch_times(f, f.end, cfg).size == 0


def test_end_normals_are_centred_on_the_opposing_direction():
    v = np.array([[1.0, 0.0, -2.0]])
    n = end_normals(v, CatcherConfig())
    assert n.shape == (1, 49, 3) and np.allclose(np.linalg.norm(n, axis=-1), 1.0)
    assert n[0, 24] == pytest.approx(-v[0] / np.linalg.norm(v))
    spread = np.degrees(np.arccos(np.clip(n[0] @ n[0, 24], -1, 1)))
    assert spread.max() <= 30 * math.sqrt(2) + 1e-9 and spread.max() > 30


def test_candidates_meet_every_end_condition():
    cfg = CatcherConfig(max_end_tilt_deg=180.0)
    c = build_candidates(0.0, HOVER, np.zeros(3), np.zeros(3), _flight(), cfg)
    assert c.enumerated == len(c.primitives) == 20 * 49 * 10
    pe, ve, ae = c.primitives.end_state()
    assert np.abs(pe - (c.ball_position - 0.18 * c.normal)).max() < 1e-9
    assert np.abs(ae - (c.thrust[:, None] * c.normal + G)).max() < 1e-8
    u = c.ball_velocity / np.linalg.norm(c.ball_velocity, axis=1, keepdims=True)
    perp = ve - np.sum(ve * u, axis=1, keepdims=True) * u
    assert np.abs(perp).max() < 1e-9
    assert np.allclose(c.primitives.thrust(c.primitives.T[:, None])[:, 0], c.thrust)
    # the rotated-frame optimum is the world optimum: cost = (1/T) int |j|^2 in any frame
    t = np.linspace(0, 1, 2001)[None, :] * c.primitives.T[:50, None]
    j = c.primitives[:50].jerk(t)
    numeric = np.trapezoid(np.sum(j * j, axis=-1), t, axis=1) / c.primitives.T[:50]
    assert numeric == pytest.approx(c.primitives.cost[:50], rel=1e-5)


def test_tilt_filter_drops_steep_normals():
    c = build_candidates(0.0, HOVER, np.zeros(3), np.zeros(3), _flight(), CatcherConfig())
    assert len(c.primitives) < c.enumerated
    tilt = np.degrees(np.arccos(c.normal[:, 2]))
    assert tilt.max() <= 60.0 + 1e-9


def test_stopping_search_takes_the_first_feasible_duration():
    cfg = CatcherConfig()
    p = np.array([[0.0, 0.0, 2.0], [0.0, 0.0, 2.0], [4.4, 0.0, 2.0]])
    v = np.array([[0.5, 0.0, 0.0], [3.0, 0.0, -2.0], [6.0, 0.0, 0.0]])
    a = np.zeros((3, 3))
    res = search_stops(p, v, a, cfg)
    assert res.choice[0] == 0                       # gentle: the 2 s stop
    assert res.choice[1] > 0                        # faster: a shorter one
    assert res.choice[2] == -1                      # into the wall at 6 m/s: none
    stop = res.primitive(0)
    _, ve, ae = stop.end_state()
    assert np.allclose(ve, 0) and np.allclose(ae, 0)


def test_search_picks_the_least_cost_survivor_that_can_stop():
    f = _flight()
    lazy = plan_catch(0.0, HOVER, np.zeros(3), np.zeros(3), f, CatcherConfig())
    full = plan_catch(0.0, HOVER, np.zeros(3), np.zeros(3), f, CatcherConfig(stop_search='all'))
    assert lazy.plan is not None and full.plan is not None
    assert lazy.plan.cost == full.plan.cost and lazy.plan.catch_time == full.plan.catch_time
    assert full.stats.stop_searched == full.stats.survivors > lazy.stats.stop_searched
    P = lazy.candidates.primitives
    ok = lazy.survivor_mask
    assert lazy.plan.cost == pytest.approx(P.cost[ok].min()) or lazy.stats.stop_searched > 1
    # the chosen primitive passes both tests itself
    one = lazy.plan.catching
    assert one.input_feasibility(5, 25, 20, 0.02)[0] == InputFeasibility.FEASIBLE
    assert one.box_feasible((-4.5, -4.5, 0.3), (4.5, 4.5, 6.0))[0]
    s = lazy.stats
    assert s.evaluated >= s.input_feasible >= s.survivors >= 1 and s.compute_ms > 0


def test_a_ball_thrown_away_has_no_feasible_catch():
    f = _flight(p=(1.0, 0.0, 1.2), v=(6.0, 0.0, 4.0))            # away from the vehicle
    r = plan_catch(0.0, HOVER, np.zeros(3), np.zeros(3), f, CatcherConfig())
    assert r.plan is None and r.stats.survivors == 0


def test_every_default_throw_of_a_sample_has_a_plan_from_hover():
    dist = ThrowDistribution()
    rng = np.random.default_rng(3)
    found = 0
    for _ in range(20):
        th = dist.draw(HOVER, rng, 0.018)
        f = predict_flight(BallModel(drag=0.018), 0.0, th.position, th.velocity, 0.4)
        # plan 0.15 s after the release (the estimator's window)
        r = plan_catch(0.15, HOVER, np.zeros(3), np.zeros(3), f, CatcherConfig())
        found += r.plan is not None
    assert found == 20


def test_plan_trajectory_is_continuous_and_ends_at_rest():
    r = plan_catch(0.0, HOVER, np.zeros(3), np.zeros(3), _flight(), CatcherConfig())
    traj = plan_to_trajectory(r.plan, rate_hz=100.0, yaw=0.3)
    times = np.array([p.time for p in traj.points])
    pos = np.array([p.position for p in traj.points])
    assert times[-1] == pytest.approx(float(r.plan.catching.T[0] + r.plan.stopping.T[0]))
    assert np.abs(np.diff(pos, axis=0)).max() < 0.1
    assert traj.points[-1].velocity == pytest.approx((0, 0, 0), abs=1e-9)
    k = int(np.argmin(np.abs(times - r.plan.catching.T[0])))
    assert pos[k] == pytest.approx(r.plan.ball_position - 0.18 * r.plan.normal, abs=1e-9)
    paths = candidate_paths(r, max_paths=21)
    assert len(paths) == 21 and paths[0].kind == 'chosen'
    assert {p.kind for p in paths} == {'chosen', 'feasible', 'rejected'}


def _fly(sup: CatcherSupervisor, ball_p, ball_v, duration=2.0, catch_radius=0.2):
    """A perfect tracker: the vehicle is wherever the plan in force says; the ball flies the
    drag model exactly. Returns (closest net-ball distance, outputs)."""
    truth = predict_flight(BallModel(drag=0.018), 0.0, ball_p, ball_v, -1.0, horizon=3.0,
                           dt=0.001)
    pos, vel = HOVER.copy(), np.zeros(3)
    best, outs = np.inf, []
    for i in range(int(duration * 200)):
        t = i * 0.005
        if t > truth.end:
            break
        bp, _ = truth.state([t])
        sup.add_ball_point(t, bp[0], now=t)
        plan = sup.plan
        if plan is not None:
            tau = t - plan.start
            P = plan.catching if tau <= plan.catching.T[0] else plan.stopping
            tt = tau if P is plan.catching else tau - plan.catching.T[0]
            tt = min(tt, float(P.T[0]))
            pos, vel = P.position(tt)[0], P.velocity(tt)[0]
            n = P.thrust_direction(tt)[0]
            best = min(best, float(np.linalg.norm(pos + 0.18 * n - bp[0])))
        if i % 4 == 0:
            sup.set_vehicle(t, t, pos, vel, 0.0)
            outs.append(sup.step(t))
    return best, outs


def test_supervisor_catches_with_a_perfect_tracker_then_commits():
    sup = CatcherSupervisor()
    best, outs = _fly(sup, (3.5, 0.3, 1.2), (-4.0, -0.3, 5.0))
    statuses = [o.status for o in outs]
    assert 'planned' in statuses and 'committed' in statuses
    assert best < 0.02
    assert outs[-1].mode is Mode.COMMITTED


def test_supervisor_reports_no_feasible_catch_for_a_ball_thrown_away():
    sup = CatcherSupervisor()
    _, outs = _fly(sup, (1.0, 0.0, 1.2), (6.0, 0.0, 4.0), duration=1.0)
    statuses = {o.status for o in outs}
    assert 'no_feasible_catch' in statuses and 'planned' not in statuses
    assert sup.plan is None


def test_supervisor_ignores_bad_vehicle_estimates():
    sup = CatcherSupervisor()
    assert 'not finite' in sup.set_vehicle(0.0, 0.0, [np.nan, 0, 1], [0, 0, 0], 0.0)
    assert sup.vehicle is None
    assert sup.step(0.0).status == 'waiting'


def test_a_late_throw_event_keeps_the_track_that_began_after_the_throw():
    sup = CatcherSupervisor()
    _, outs = _fly(sup, (3.5, 0.3, 1.2), (-4.0, -0.3, 5.0), duration=0.5)
    plan, resets = sup.plan, sup.ball.resets
    assert plan is not None and sup.mode is Mode.TRACKING
    sup.on_throw(0.0)                  # the arena's throw event, arriving late
    assert sup.plan is plan and sup.ball.resets == resets and sup.mode is Mode.TRACKING
    sup.on_throw(1.0)                  # a new throw after that track began: start over
    assert sup.plan is None and sup.ball.estimate is None and sup.mode is Mode.WAITING


def test_sparse_ball_points_keep_the_estimate():
    from fma_planner.core.catcher import BallEstimator
    truth = predict_flight(BallModel(drag=0.018), 0.0, (3.5, 0.3, 1.2), (-4.0, -0.3, 5.0),
                           -1.0, horizon=1.0, dt=0.001)
    est = BallEstimator()
    for t in np.arange(0.0, 0.2, 0.005):
        est.add(t, truth.state([t])[0][0])
    for t in np.arange(0.2, 0.5, 0.03):          # a busy receiver: every 6th point
        est.add(t, truth.state([t])[0][0])
        assert est.estimate is not None and est.estimate.free_flight
    assert np.abs(est.estimate.velocity - truth.state([t])[1][0]).max() < 0.05


def test_stop_max_distance_prefers_a_shorter_stop_after_a_hard_catch():
    p = np.array([[0.0, 0.0, 2.0]])
    v = np.array([[0.0, 0.0, -2.0]])
    a = np.array([[0.0, 0.0, 12.0]])                  # 22 m/s^2 of thrust at the catch
    free = search_stops(p, v, a, CatcherConfig())
    near = search_stops(p, v, a, CatcherConfig(stop_max_distance=1.0))
    assert free.choice[0] < near.choice[0]
    far = free.primitive(0).end_state()[0][0]
    close = near.primitive(0)
    t = np.linspace(0, float(close.T[0]), 50)
    assert np.linalg.norm(far - p[0]) > 1.0
    assert np.linalg.norm(close.position(t)[0] - p[0], axis=1).max() < 1.05
