"""``fma experiment blind-hover``: the blind-hover experiment of P4 §5 (thesis Fig. 4.5).

Flies along +x at v0 in {0, 1, 2, 4, 8} m/s, cuts all mocap at x = 0 and lets the onboard
watchdog take over (emergency hover 2 s, crash landing, motors off); ``--runs`` seeded runs per
v0 (IMU, mocap and radio noise differ). Reports the mean speed magnitude after 2 s of
emergency hover (at floor/net contact if earlier) beside the thesis's 0.3 / 0.6 / 1.1 / 2.0 m/s
and 3.5 m/s at floor impact from 8 m/s; plus a command-radio loss run and a recovery run
(mocap back after 1 s). Runs in one process (:mod:`.blind_hover_loop`); ``--graph`` also
flies the given v0 once each on the real node graph. ``--profile fma_lab`` flies the realistic
arena (config/profiles/, default: the world's profile, ideal) against the thesis's real
flights; ``--vehicle-draws K`` flies every run on K draws of the profile's vehicle imperfections
and averages over them (one draw is one vehicle; the thesis's rows are one real vehicle whose
imperfections nobody knows, docs/realism.md). Above 5 m/s the run flies the arena diagonal
(the straight run does not fit in the 10 m arena; see :class:`.blind_hover_scenarios.RunUp`,
recorded per run as ``run_up`` in the JSON).
Writes ``<output>.json`` and ``<output>.png``.
"""
from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from fma_failsafe.core.blind_hover.params import BlindHoverParams
from fma_msgs_py.config import load_yaml

THESIS_SPEED = {0.0: 0.3, 1.0: 0.6, 2.0: 1.1, 4.0: 2.0, 8.0: 3.5}
PARAMS_FILE = 'config/params/failsafe_blind_hover.yaml'


def load_params(path: str | Path, overrides: list[str]) -> BlindHoverParams:
    """The watchdog parameters of the node's params file, with ``group.name=value`` overrides."""
    values = {}
    if Path(path).is_file():
        section = load_yaml(path).get('blind_hover_watchdog', {}).get('ros__parameters', {})
        values = {k: v for k, v in section.items() if '.' in k}
    for item in overrides:
        key, _, text = item.partition('=')
        default = BlindHoverParams().flat().get(key)
        if default is None:
            raise SystemExit(f'error: unknown parameter {key!r} in --set')
        values[key] = type(default)(text) if not isinstance(default, bool) else \
            text.lower() in ('1', 'true', 'yes')
    return BlindHoverParams.from_flat(values)


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('blind-hover', help='P4 §5: blind hover after mocap loss (Fig. 4.5)',
                              description=__doc__.split('\n\n')[1].replace('\n', ' '))
    p.add_argument('--speeds', type=float, nargs='+', default=list(THESIS_SPEED),
                   help='initial speeds v0 (m/s), default 0 1 2 4 8')
    p.add_argument('--runs', type=int, default=10, help='seeded runs per speed (default 10)')
    p.add_argument('--height', type=float, default=2.0, help='flight height (m, default 2)')
    p.add_argument('--world', default='config/worlds/single_p4.yaml', help='world file')
    p.add_argument('--params', default=PARAMS_FILE, help='watchdog parameter file')
    p.add_argument('--profile', default=None,
                   help="realism profile (config/profiles/<name>.yaml or a path): 'ideal' or "
                        "'fma_lab'; default: the world's (ideal)")
    p.add_argument('--vehicle-draws', type=int, default=1, metavar='K',
                   help="fly every run on K draws of the profile's vehicle imperfections "
                        '(vehicle seeds seed .. seed+K-1) and average over them (default 1: '
                        "the profile's own vehicle)")
    p.add_argument('--set', action='append', default=[], metavar='GROUP.NAME=VALUE',
                   help='override a watchdog parameter, e.g. estimator.delay_source=stamp')
    p.add_argument('--compare-delay', action='store_true',
                   help="also run every speed with estimator.delay_source=stamp")
    p.add_argument('--graph', type=float, nargs='+', default=None, metavar='V0',
                   help='also fly these v0 once each on the real node graph (real time, '
                        '~25 s per run)')
    p.add_argument('--output', default='out/blind_hover', help='output prefix (.json, .png)')
    p.add_argument('--no-png', action='store_true', help='skip the plot')
    from fma_sim.campaign import add_campaign_arguments
    add_campaign_arguments(p)
    p.set_defaults(func=run)


def _by_draw(rs: list[dict], key: str) -> list[float]:
    """Mean of ``key`` per vehicle draw (draws without a value left out)."""
    draws = sorted({r.get('vehicle_draw', 0) for r in rs})
    means = [[r[key] for r in rs if r.get('vehicle_draw', 0) == d and r.get(key) is not None]
             for d in draws]
    return [round(float(np.mean(m)), 3) for m in means if m]


def _table(results: list[dict], speeds: list[float]) -> list[dict]:
    rows = []
    for v0 in speeds:
        rs = [r for r in results if r['v0'] == v0 and r.get('end_speed') is not None]
        ends = np.array([r['end_speed'] for r in rs])
        cut = np.array([r['speed_at_cut'] for r in rs])
        ke = [r['kinetic_energy_reduction'] for r in rs if r['kinetic_energy_reduction'] is not None]
        impact = [r['floor_impact_speed'] for r in rs if r.get('floor_impact_speed') is not None]
        rows.append({'v0': v0, 'runs': len(rs),
                     'speed_at_cut_mean': round(float(cut.mean()), 3) if rs else None,
                     'end_speed_mean': round(float(ends.mean()), 3) if rs else None,
                     'end_speed_std': round(float(ends.std()), 3) if rs else None,
                     'thesis': THESIS_SPEED.get(v0),
                     'ended_by': sorted({r['ended_by'] for r in rs}),
                     'floor_impact_speed_mean': round(float(np.mean(impact)), 3) if impact else None,
                     'floor_impacts': len(impact),
                     'kinetic_energy_reduction_mean':
                         round(float(np.mean(ke)), 3) if ke else None,
                     'end_speed_by_draw': _by_draw(rs, 'end_speed'),
                     'floor_impact_speed_by_draw': _by_draw(rs, 'floor_impact_speed')})
    return rows


def _print_table(title: str, rows: list[dict]) -> None:
    print(f'\n{title}')
    print(f'{"v0 m/s":>7} {"at cut":>7} {"after 2 s":>10} {"std":>6} {"thesis":>7}  '
          f'{"KE cut":>6}  ended by (floor impact speed, runs)')
    for r in rows:
        ke = '' if r['kinetic_energy_reduction_mean'] is None else \
            f'{100 * r["kinetic_energy_reduction_mean"]:.0f} %'
        print(f'{r["v0"]:7.1f} {r["speed_at_cut_mean"]:7.2f} {r["end_speed_mean"]:10.3f} '
              f'{r["end_speed_std"]:6.3f} {r["thesis"] if r["thesis"] is not None else "-":>7}  '
              f'{ke:>6}  {", ".join(r["ended_by"])}'
              + (f' ({r["floor_impact_speed_mean"]:.2f} m/s, {r["floor_impacts"]})'
                 if r.get('floor_impact_speed_mean') is not None else ''))
    draws = [r for r in rows if len(r.get('end_speed_by_draw', ())) > 1]
    if draws:
        print(f'per vehicle draw ({len(draws[0]["end_speed_by_draw"])}), min .. max of the '
              f'draws\' means:')
    for r in draws:
        ends, hits = r['end_speed_by_draw'], r['floor_impact_speed_by_draw']
        print(f'{r["v0"]:7.1f}  after 2 s {min(ends):.2f} .. {max(ends):.2f}'
              + (f'; floor impact {min(hits):.2f} .. {max(hits):.2f} m/s' if hits else ''))


def speed_run(trial) -> dict:
    """Campaign trial: one run of P4 §5.1 at ``v0`` with the experiment's ``seed``; the trace
    only for the first ten seeds (the plot's)."""
    from fma_failsafe.experiments.blind_hover_scenarios import speed_trial
    p = trial.params
    params = load_params(p['params_file'], p['set'])
    params = replace(params, estimator=replace(params.estimator, delay_source=p['delay_source']))
    profile = p.get('profile')
    draw = p.get('vehicle_draw', 0)
    if draw:
        from fma_msgs_py.config import load_world
        from fma_sim.core.profile import load_profile, vehicle_draw
        profile = vehicle_draw(load_profile(profile or load_world(p['world']).profile), draw)
    r = speed_trial(p['world'], p['v0'], p['seed'], params, height=p['height'],
                    profile=profile)
    trace = r.pop('trace')
    return r | {'vehicle_draw': draw} | ({'trace': trace} if p['seed'] < 10 and not draw else {})


def _sweep(args, params: BlindHoverParams, label: str) -> tuple[list[dict], list[dict]]:
    from fma_sim.campaign import make_trials, options_from_args, run_campaign
    specs = [{'v0': v0, 'seed': seed, 'world': str(Path(args.world).resolve()),
              'params_file': str(Path(args.params).resolve()), 'set': list(args.set),
              'height': args.height, 'delay_source': params.estimator.delay_source}
             | ({'profile': args.profile} if args.profile else {})
             | ({'vehicle_draw': draw} if draw else {})
             for draw in range(args.vehicle_draws) for v0 in args.speeds
             for seed in range(args.runs)]
    path = Path(args.output).with_name(f'{Path(args.output).name}.{label}.results.jsonl')
    rows = run_campaign(f'blind hover [{label}]', make_trials(0, specs), speed_run, path,
                        options_from_args(args), {'label': label})
    results, traces = [], []
    for row in rows:
        r = dict(row['result'])
        trace = r.pop('trace', None)
        if trace is not None:
            traces.append({'v0': r['v0'], 'seed': row['params']['seed'],
                           'trace': {k: np.asarray(v) for k, v in trace.items()},
                           'emergency_start': r['emergency_start']})
        results.append(r)
    return results, traces


def run(args: argparse.Namespace) -> int:
    from fma_sim.campaign import CampaignError
    try:
        return _run(args)
    except (CampaignError, ValueError) as exc:
        print(f'error: {exc}')
        return 2


def _run(args: argparse.Namespace) -> int:
    from fma_failsafe.experiments.blind_hover_scenarios import command_loss_trial, recovery_trial
    if args.runs < 1 or not args.speeds or args.vehicle_draws < 1:
        raise SystemExit('error: --runs and --vehicle-draws must be >= 1 and --speeds non-empty')
    if not Path(args.world).is_file():
        raise SystemExit(f'error: world file {args.world!r} not found (run from the repository '
                         'root)')
    params = load_params(args.params, args.set)
    from fma_msgs_py.config import load_world
    from fma_sim.core.profile import load_profile
    profile = load_profile(args.profile or load_world(args.world).profile)
    out = Path(args.output)
    out.parent.mkdir(parents=True, exist_ok=True)
    report: dict = {'experiment': 'blind_hover', 'paper': 'P4 §5', 'params': params.flat(),
                    'world': args.world, 'height': args.height, 'runs': args.runs,
                    'vehicle_draws': args.vehicle_draws, 'profile': profile.name}
    results, traces = _sweep(args, params, params.estimator.delay_source)
    report['table'] = _table(results, args.speeds)
    report['results'] = results
    _print_table(f'mean speed after 2 s of emergency hover [profile {profile.name}; thesis = '
                 f'real flights, P4 §5] (delay_source='
                 f'{params.estimator.delay_source}, N={params.estimator.delay_cycles})',
                 report['table'])
    if args.compare_delay:
        other = replace(params, estimator=replace(params.estimator, delay_source='stamp'
                                                  if params.estimator.delay_source == 'fixed'
                                                  else 'fixed'))
        res2, _ = _sweep(args, other, other.estimator.delay_source)
        report['table_' + other.estimator.delay_source] = _table(res2, args.speeds)
        _print_table(f'same with delay_source={other.estimator.delay_source}',
                     report['table_' + other.estimator.delay_source])
    print('command-radio loss run ...', file=sys.stderr, flush=True)
    loss = command_loss_trial(args.world, 0, params, height=args.height, profile=profile)
    loss_trace = loss.pop('trace')
    print('recovery run ...', file=sys.stderr, flush=True)
    rec = recovery_trial(args.world, 0, params, height=args.height, profile=profile)
    rec_trace = rec.pop('trace')
    report['command_loss'], report['recovery'] = loss, rec
    print(f'\ncommand radio down in hover: {" -> ".join(t[2] for t in loss["transitions"])}; '
          f'touchdown at {loss["touchdown_vertical_speed"]:.2f} m/s vertical, drift '
          f'{loss["drift_m"]:.2f} m')
    print(f'mocap out for 1 s in hover: {" -> ".join(t[2] for t in rec["transitions"])}; '
          f'hand-back {rec["handback_delay"]:.4f} s after mocap returned, min height '
          f'{rec["min_height"]:.2f} m, crashed: {rec["crashed"]}')
    if args.graph is not None:
        from fma_failsafe.experiments.blind_hover_graph import graph_trial
        changed = {k: v for k, v in params.flat().items()
                   if v != BlindHoverParams().flat()[k]}
        report['graph'] = []
        for v0 in args.graph:
            print(f'node graph run at v0={v0:g} ...', file=sys.stderr, flush=True)
            g = graph_trial(v0, height=args.height, watchdog_params=changed)
            report['graph'].append(g)
            print(f'node graph, v0={v0:g}: speed at cut {g.get("speed_at_cut")}, after 2 s '
                  f'{g.get("end_speed")} m/s ({g.get("ended_by") or g.get("incomplete")}); '
                  f'transitions {[m[:2] for m in g.get("modes", [])]}', flush=True)
    json_path = out.with_suffix('.json')
    json_path.write_text(json.dumps(report, indent=1, default=float))
    print(f'json: {json_path}')
    if not args.no_png:
        from fma_failsafe.experiments.blind_hover_plot import plot
        png = out.with_suffix('.png')
        label = profile.name + (f', {args.vehicle_draws} vehicle draws (traces: draw 0)'
                                if args.vehicle_draws > 1 else '')
        plot(png, traces, report['table'], loss_trace, rec_trace, profile=label)
        print(f'plot: {png}')
    return 0
