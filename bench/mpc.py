"""Interception MPC solve times over the P2 §3.2 problem set. Prints one JSON object.

From rest, N = 10 ... 200 steps of 20 ms (T = 0.2 ... 4 s, 191 horizons) x ``--per-horizon``
random end states (x_f in [-3, 3] m, v_f in [-2, 2] m/s, a_f in [-5, 5] m/s^2), limits
|a| <= 7 m/s^2, |j| <= 70 m/s^3; each problem is one axis QP (the paper's set is 1-D).
Thesis (FORCES, i7-2620M): mean 1.5 ms, max 13.7 ms over 191 000 problems.

Times are wall seconds around the whole backend call (vectors, PIQP update or first setup,
solve, jerk recovery), single thread, garbage collector paused during the sweep; ``cpu``
gives the same statistics in CPU time of the thread (what the solve costs when another
process does not preempt it on the shared machine). The slowest problem is re-solved
``--repeat-max`` times to show whether its wall time repeats. ``--compare N`` also solves N problems per horizon with
the quadprog reference backend and reports its times and the status agreement.

Usage: python bench/mpc.py [--per-horizon 1000] [--compare 50] [--seed 1] [--quiet]
"""
from __future__ import annotations

import argparse
import gc
import json
import sys
import time

import numpy as np

from fma_planner.core.interception_mpc import PiqpBackend, QuadprogBackend
from fma_planner.core.interception_mpc.problem_sets import (PAPER_HORIZONS, solve_time_ends,
                                                            sweep)


def stats(seconds: np.ndarray) -> dict:
    ms = 1e3 * seconds
    return {'count': int(len(ms)), 'mean_ms': round(float(ms.mean()), 4),
            'median_ms': round(float(np.median(ms)), 4),
            'p99_ms': round(float(np.percentile(ms, 99)), 4), 'max_ms': round(float(ms.max()), 4)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--per-horizon', type=int, default=1000,
                    help='random end states per horizon (paper: 1000 -> 191 000 problems)')
    ap.add_argument('--compare', type=int, default=50,
                    help='problems per horizon also solved by quadprog (0 = skip)')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--repeat-max', type=int, default=5,
                    help='re-solve the slowest problem this many times')
    ap.add_argument('--quiet', action='store_true', help='no progress on stderr')
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    horizons = np.repeat(np.array(PAPER_HORIZONS), args.per_horizon)
    ends = solve_time_ends(rng, len(horizons))
    wall0 = time.perf_counter()

    def progress(i: int, total: int) -> None:
        if not args.quiet and i % 10000 == 0:
            print(f'  piqp {i}/{total} ({time.perf_counter() - wall0:.0f} s)', file=sys.stderr)

    backend = PiqpBackend()
    gc.collect()
    gc.disable()
    try:
        res = sweep(backend, horizons, ends, progress=progress)
    finally:
        gc.enable()
    wall = time.perf_counter() - wall0
    worst = int(np.argmax(res.seconds))
    again = sweep(backend, np.repeat(horizons[worst], args.repeat_max),
                  np.repeat(ends[worst:worst + 1], args.repeat_max, axis=0))
    solved = res.solved
    per_t = {}
    for n in (10, 25, 50, 75, 100, 150, 200):
        sel = res.horizons == n
        per_t[f'{n * 0.02:.2f}'] = {'solved_fraction': round(float(solved[sel].mean()), 3),
                                    'mean_ms': round(float(1e3 * res.seconds[sel].mean()), 4),
                                    'max_ms': round(float(1e3 * res.seconds[sel].max()), 4)}
    out = {'problem_set': 'P2 3.2: rest -> random (x_f, v_f, a_f), T = 0.2..4 s step 0.02 s, '
                          '|a|<=7, |j|<=70',
           'thesis': {'solver': 'FORCES', 'count': 191000, 'mean_ms': 1.5, 'max_ms': 13.7},
           'piqp': {**stats(res.seconds), 'solved_fraction': round(float(solved.mean()), 4),
                    'solved_stats': stats(res.seconds[solved]) if solved.any() else None,
                    'unsolved_stats': stats(res.seconds[~solved]) if (~solved).any() else None,
                    'failed (not proven infeasible)': int(sum(
                        s.value == 'failed' for s in res.status)),
                    'by_horizon_s': per_t,
                    'cpu': stats(res.cpu_seconds),
                    'slowest': {'horizon_steps': int(horizons[worst]),
                                'end_state': [round(float(x), 4) for x in ends[worst]],
                                'status': res.status[worst].value,
                                'wall_ms': round(float(1e3 * res.seconds[worst]), 4),
                                'cpu_ms': round(float(1e3 * res.cpu_seconds[worst]), 4),
                                'resolved_wall_ms': [round(float(1e3 * t), 4)
                                                     for t in again.seconds]}},
           'wall_s': round(wall, 1),
           'goal_met': bool(1e3 * res.seconds.mean() <= 1.5 and 1e3 * res.seconds.max() <= 13.7)}
    if args.compare > 0:
        pick = np.concatenate([np.flatnonzero(horizons == n)[:args.compare] for n in PAPER_HORIZONS])
        ref = sweep(QuadprogBackend(), horizons[pick], ends[pick])
        out['quadprog'] = {**stats(ref.seconds), 'solved_fraction': round(float(ref.solved.mean()), 4)}
        out['status_agreement'] = {'count': int(len(pick)),
                                   'agree': int(np.sum(ref.solved == solved[pick])),
                                   'piqp_missed_feasible': int(np.sum(ref.solved & ~solved[pick])),
                                   'piqp_solved_infeasible': int(np.sum(~ref.solved & solved[pick]))}
    print(json.dumps(out, indent=1))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
