"""``fma experiment catch``: randomised throws at the hovering catcher (P1 §9), a campaign.

Each throw is one trial (throw seeds S, S+1, ... from the arena's default throw distribution,
``fma_sim.core.throws``: launched 3-4 m away, aimed within 0.7 m of the net, 0.9-1.3 s to the
aim point), run either

* ``--mode in-process`` (default): the node graph's parts in one process, no DDS, on the
  closed-loop harness (:mod:`.catch_in_process`); faster than real time, deterministic, so
  the report's numbers (all but ``timing``) are the same for any ``--workers`` / ``--ray``; or
* ``--mode graph``: the live node graph of ``config/launch/catch.yaml`` at real time
  (:mod:`.catch_graph`), one graph per worker process in its own ROS_DOMAIN_ID.

Writes ``catch.json`` (catch rate with its 95 % Wilson interval, catch times, per throw: outcome,
catch time, distance flown, planning statistics; ``timing``: compute times per planning cycle),
``catch.png`` (one throw's ball and vehicle paths like Fig. 1.7/1.9, its thrust against the
5-25 m/s^2 limits, the compute times against the 20 ms budget and the thesis's 3.05 ms) and
``catch.results.jsonl`` (one line per finished throw; ``--resume`` continues from it).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from fma_planner.experiments import catch_report
from fma_sim.campaign import (CampaignError, add_campaign_arguments, make_trials,
                              options_from_args, run_campaign)

MODES = ('in-process', 'graph')


def trial_function(mode: str):
    if mode == 'graph':
        from fma_planner.experiments.catch_graph import run_throw
    else:
        from fma_planner.experiments.catch_in_process import run_throw
    return run_throw


def run_experiment(throws: int, seed: int, output: Path, launch: str, options,
                   mode: str = 'in-process', catcher_params: dict | None = None) -> dict:
    """Run the campaign; returns the report (also written to ``output/catch.json``)."""
    from fma_sim.closed_loop.parameters import launch_parameters
    output.mkdir(parents=True, exist_ok=True)
    launch_path = Path(launch).resolve()
    home = launch_parameters(launch_path).get('catcher', {}).get('home', [0.0, 0.0, 1.5])
    settings = {'mode': mode, 'seed': seed, 'catcher_params': catcher_params or {}}
    trials = make_trials(seed, [{'throw': i + 1, 'throw_seed': seed + i,
                                 'launch': str(launch_path), 'workdir': str(Path.cwd()),
                                 'catcher_params': catcher_params or {}, 'home': list(home)}
                                for i in range(throws)])
    wall0 = time.monotonic()
    try:
        rows = run_campaign('catch', trials, trial_function(mode),
                            output / 'catch.results.jsonl', options, settings,
                            summary=catch_report.running_line, graph=mode == 'graph')
    finally:
        if mode == 'graph':
            from fma_planner.experiments.catch_graph import close_session
            close_session()
    summary = catch_report.summarize(rows, settings)
    summary['timing']['wall_time_s'] = round(time.monotonic() - wall0, 1)
    (output / 'catch.json').write_text(json.dumps(summary, indent=1))
    catch_report.plot(rows, summary, output / 'catch.png')
    return summary


def register(subparsers) -> None:
    """``fma experiment catch`` (registered by fma_sim.cli.experiment)."""
    p = subparsers.add_parser('catch', help='P1 §9: randomised throws at the ball catcher',
                              description='Throw N balls (default distribution, seeds S, S+1, '
                              '...) at the hovering catcher; prints the catch rate with its 95 % '
                              'interval, writes JSON + PNG + JSON lines of the throws. '
                              'Run from the repository root.')
    p.add_argument('--throws', type=int, default=50, help='number of throws (default 50)')
    p.add_argument('--seed', type=int, default=0, help='seed of the first throw (default 0)')
    p.add_argument('--mode', choices=MODES, default='in-process',
                   help='in-process: the nodes\' parts in one process per worker, no DDS '
                   '(default); graph: the node graph in lockstep sim time '
                   '(FMA_GRAPH_LOCKSTEP=0: live, at real time)')
    p.add_argument('--output', default='out/catch', help='output directory (default out/catch)')
    p.add_argument('--launch', default='config/launch/catch.yaml',
                   help='launch file whose parameters both modes use '
                   '(default config/launch/catch.yaml)')
    p.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                   help='catcher parameter for this run, e.g. --set stop_max_distance=1.0 '
                   '(repeatable; YAML values)')
    add_campaign_arguments(p, graph=True)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.throws < 1 or args.seed < 0:
        print(f'error: --throws must be >= 1 and --seed >= 0, got {args.throws}, {args.seed}')
        return 2
    if not (Path.cwd() / args.launch).is_file():
        print(f'error: launch file {args.launch} not found (run from the repository root)')
        return 2
    import yaml
    params = {}
    for item in args.set:
        name, sep, value = item.partition('=')
        if not sep or not name:
            print(f'error: --set expects NAME=VALUE, got {item!r}')
            return 2
        params[name] = yaml.safe_load(value)
    try:
        options = options_from_args(args)
        summary = run_experiment(args.throws, args.seed, Path(args.output), args.launch,
                                 options, args.mode, params)
    except (CampaignError, ValueError) as exc:
        print(f'error: {exc}')
        return 2
    lo, hi = summary['catch_rate_95']
    timing = summary['timing']
    ms = (f'planning cycle median {timing["compute_ms_median"]:.2f} ms, '
          f'p99 {timing["compute_ms_p99"]:.2f} ms; ' if timing['compute_ms_median'] else '')
    print(f'caught {summary["caught"]} of {summary["throws"]} '
          f'({100 * summary["catch_rate"]:.1f} %, 95 % interval {100 * lo:.1f}-{100 * hi:.1f} %, '
          f'{summary["mode"]}); {ms}wall {timing["wall_time_s"]} s; '
          f'{args.output}/catch.json, {args.output}/catch.png')
    return 0
