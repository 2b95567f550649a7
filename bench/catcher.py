"""Per-cycle compute of the ball catcher's search (P1 §9) on one core. Prints one JSON object.

Throws come from the arena's default throw distribution (``fma_sim.core.throws``) at a vehicle
hovering at (0, 0, 1.5) m; the ball flies the drag model (k = 0.037 1/m, the catch world's
ball). Each throw is flown closed loop in one process: every 20 ms the catcher predicts the
flight from the true ball state and searches from the vehicle's state, and the vehicle follows
the plan in force exactly (a perfect tracker), so the cycles cover a whole catch from the
release to the commit. Timed per cycle: flight prediction + the full search (candidate
generation, input test, box test, stopping search, selection), as wall time and as process
CPU time (robust against other processes on a shared machine).

Configurations:

* ``paper_full``: every one of the 20 x 49 x 10 candidates evaluated (no tilt filter) and a
  stopping search for every survivor (``stop_search='all'``), as P1 §9 words it;
* ``full_lazy``: the same 9 800 candidates, stopping searched in cost order (same choice);
* ``node_default``: the node's defaults (end normals steeper than 60 deg dropped, lazy stops).

``message_ms`` is the node's extra work per new plan: the trajectory (catch 50 Hz, stop
20 Hz) as a MultiDOFJointTrajectory. Goal (issue 4): <= 5 ms median, <= 20 ms p99 per cycle.

Usage: python bench/catcher.py [--throws 20] [--seed 1]
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

HOME = np.array([0.0, 0.0, 1.5])
DRAG = 0.037
DT = 0.02


def _configs():
    from fma_planner.core.catcher import CatcherConfig
    return {'paper_full': CatcherConfig(max_end_tilt_deg=180.0, stop_search='all'),
            'full_lazy': CatcherConfig(max_end_tilt_deg=180.0),
            'node_default': CatcherConfig()}


def fly_throw(throw, config, stats: list, message_ms: list | None = None) -> bool:
    """One closed-loop catch; appends per-cycle rows to ``stats``; True when a plan reached
    its catch instant."""
    from fma_msgs_py.conversions import trajectory_to_msg
    from fma_planner.core.catcher import BallModel, plan_catch, predict_flight
    from fma_planner.core.catcher.reference import plan_to_trajectory

    model = BallModel(drag=DRAG)
    truth = predict_flight(model, 0.0, throw.position, throw.velocity, -1.0, horizon=4.0,
                           dt=0.002)
    p, v, a = HOME.copy(), np.zeros(3), np.zeros(3)
    plan = None
    t = 0.1                                      # the estimator needs ~0.1 s of points
    while t < truth.end:
        if plan is not None and plan.catch_time - t < config.min_catch_time:
            return True
        bp, bv = truth.state([t])
        w0, c0 = time.perf_counter(), time.process_time()
        flight = predict_flight(model, t, bp[0], bv[0], config.min_catch_height)
        res = plan_catch(t, p, v, a, flight, config)
        w1, c1 = time.perf_counter(), time.process_time()
        s = res.stats
        stats.append((1e3 * (w1 - w0), 1e3 * (c1 - c0), s.evaluated, s.survivors,
                      s.stop_primitives, res.plan is not None))
        if res.plan is not None:
            plan = res.plan
            if message_ms is not None:
                m0 = time.perf_counter()
                trajectory_to_msg(plan_to_trajectory(plan, 50.0, stop_rate_hz=20.0), 'cf1')
                message_ms.append(1e3 * (time.perf_counter() - m0))
        t += DT
        if plan is not None:                     # the perfect tracker: state of the plan
            tau = min(t - plan.start, float(plan.catching.T[0]))
            p, v, a = (x[0] for x in (plan.catching.position(tau), plan.catching.velocity(tau),
                                      plan.catching.acceleration(tau)))
    return plan is not None


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--throws', type=int, default=20,
                    help='closed-loop default throws whose planning cycles are timed (default 20)')
    ap.add_argument('--seed', type=int, default=1, help='seed of the throw distribution (default 1)')
    args = ap.parse_args()
    from fma_planner.core.catcher import BallModel, plan_catch, predict_flight
    from fma_sim.core.throws import ThrowDistribution

    rng = np.random.default_rng(args.seed)
    dist = ThrowDistribution()
    throws = [dist.draw(HOME, rng, DRAG) for _ in range(args.throws)]
    out: dict = {'throws': args.throws, 'seed': args.seed, 'cycle_s': DT, 'ball_drag': DRAG,
                 'goal_ms': {'median': 5.0, 'p99': 20.0}}
    w0 = time.perf_counter()
    flight = predict_flight(BallModel(drag=DRAG), 0.0, throws[0].position, throws[0].velocity,
                            0.4)
    for cfg in _configs().values():                  # compile / load the kernels once
        plan_catch(0.1, HOME, np.zeros(3), np.zeros(3), flight, cfg)
    out['first_call_s'] = round(time.perf_counter() - w0, 3)
    for name, cfg in _configs().items():
        rows: list = []
        msg_ms: list = []
        reached = 0
        for i, th in enumerate(throws):
            reached += fly_throw(th, cfg, rows, msg_ms if name == 'node_default' else None)
            print(f'  {name}: throw {i + 1}/{len(throws)}', file=sys.stderr)
        arr = np.array(rows, dtype=float)
        wall, cpu = arr[:, 0], arr[:, 1]
        entry = {
            'cycles': len(rows), 'throws_with_plan_to_catch': reached,
            'wall_ms': {'median': round(float(np.median(wall)), 3),
                        'p99': round(float(np.percentile(wall, 99)), 3),
                        'max': round(float(wall.max()), 3)},
            'cpu_ms': {'median': round(float(np.median(cpu)), 3),
                       'p99': round(float(np.percentile(cpu, 99)), 3),
                       'max': round(float(cpu.max()), 3)},
            'evaluated_median': int(np.median(arr[:, 2])),
            'survivors_median': int(np.median(arr[:, 3])),
            'stop_primitives_median': int(np.median(arr[:, 4])),
            'cycles_with_plan_percent': round(100.0 * float(arr[:, 5].mean()), 1),
            'catching_per_s_cpu': round(float(arr[:, 2].sum() / max(cpu.sum() / 1e3, 1e-9))),
        }
        entry['meets_goal_wall'] = bool(entry['wall_ms']['median'] <= 5.0
                                        and entry['wall_ms']['p99'] <= 20.0)
        if msg_ms:
            entry['message_ms'] = {'median': round(float(np.median(msg_ms)), 3),
                                   'p99': round(float(np.percentile(msg_ms, 99)), 3)}
        out[name] = entry
    out['thesis'] = {'fig_1_7_cycle': '2 812 candidates in 3.05 ms (C++, i7-3720QM)',
                     'fig_1_9_catch': '375 985 primitives in 1.63 s'}
    print(json.dumps(out, indent=1))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
