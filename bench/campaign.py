"""Campaign runner: speed-up of local workers and per-trial overhead of the pool and of Ray.

    python bench/campaign.py [--throws 16] [--ray ADDRESS] [--trivial 200]
    python bench/campaign.py --throws 40 --trivial 0       # the --workers 2 vs 1 speed-up only
    python bench/campaign.py --throws 0 --ray 127.0.0.1:6379   # the Ray overhead only

1. An in-process catch campaign (``--throws`` throws, seed 7) with ``--workers 1`` and
   ``--workers 2``: wall time, CPU time of this process and its children, speed-up (goal >= 1.8x
   on two idle cores), and that both reports agree (all but ``timing``).
2. ``--trivial`` trials that do nothing: the runner's cost per trial in this process, on two
   local workers and (with ``--ray``) on the Ray cluster at ADDRESS.

The machine's load (1-minute load average before and after) is part of the JSON: on a shared
machine the wall-time speed-up says little without it. Prints one JSON object.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def trivial(trial) -> dict:
    """A trial that does nothing (pickled by value for Ray, re-imported by local workers)."""
    return {'index': trial.index}


def _cpu() -> float:
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _timed(fn) -> tuple[object, float, float]:
    w, c = time.monotonic(), _cpu()
    out = fn()
    return out, time.monotonic() - w, _cpu() - c


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--throws', type=int, default=16,
                    help='throws of the in-process catch campaign, run with --workers 1 and '
                    '--workers 2 (0 = skip the speed-up)')
    ap.add_argument('--trivial', type=int, default=200,
                    help='do-nothing trials per backend for the overhead (0 = skip)')
    ap.add_argument('--ray', default=None, metavar='ADDRESS')
    args = ap.parse_args()
    os.chdir(ROOT)
    from fma_planner.experiments.catch import run_experiment
    from fma_sim.campaign import CampaignOptions, make_trials, run_campaign
    out: dict = {'load_1min_before': os.getloadavg()[0], 'cores': os.cpu_count()}
    tmp = Path(tempfile.mkdtemp(prefix='fma_bench_campaign_'))
    reports = {}
    for workers in (1, 2) if args.throws > 0 else ():
        rep, wall, cpu = _timed(lambda: run_experiment(
            args.throws, 7, tmp / f'w{workers}', 'config/launch/catch.yaml',
            CampaignOptions(workers=workers, progress=False)))
        reports[workers] = {k: v for k, v in rep.items() if k != 'timing'}
        out[f'catch_workers_{workers}'] = {'throws': args.throws, 'wall_s': round(wall, 2),
                                           'cpu_s': round(cpu, 2)}
    if args.throws > 0:
        out['catch_speedup_wall'] = round(out['catch_workers_1']['wall_s']
                                          / out['catch_workers_2']['wall_s'], 3)
        out['catch_reports_equal'] = reports[1] == reports[2]
    trials = make_trials(0, [{}] * args.trivial)
    backends = {'inline': CampaignOptions(workers=1, progress=False),
                'local_2_workers': CampaignOptions(workers=2, progress=False)}
    if args.ray:
        backends['ray'] = CampaignOptions(ray=args.ray, progress=False)
    for name, options in backends.items() if args.trivial > 0 else ():
        _, wall, _ = _timed(lambda: run_campaign('trivial', trials, trivial,
                                                 tmp / f'{name}.jsonl', options))
        out[f'overhead_ms_per_trial_{name}'] = round(1e3 * wall / args.trivial, 3)
    out['load_1min_after'] = os.getloadavg()[0]
    print(json.dumps(out, indent=1))
    return 0


if __name__ == '__main__':
    sys.exit(main())
