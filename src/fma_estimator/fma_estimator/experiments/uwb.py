"""``fma experiment uwb``: the P6 experiments (UWB + IMU estimator, no mocap in the loop).

Parts (``--only`` picks some; all by default):

* ``hover``: 60 s hover on the UWB estimate, per-axis error mean / std against truth
  (thesis: 36 / 53 mm std horizontal / vertical);
* ``rectangle``: P6 §6 fast 4 x 3 m rectangle, rest-to-rest primitives at up to 3.4 m/s,
  11 laps (thesis: 41 mm mean, 123 mm std);
* ``outage``: 5 s without ranges in hover: covariance growth, recovery time;
* ``outliers``: NLOS outliers, rejection rates of the gate (P6 literal, 3-sigma, none);
* ``nees``: NEES over ``--runs`` runs with the ``first_order`` and the ``none`` reset;
* ``drag``: P6's aerodynamic drag added to the simulated vehicle (in this loop only), the
  filter with and without the drag accelerometer model (6.18): hover + 3 fast laps;
* ``graph``: the 60 s hover again on the real process graph (``config/launch/uwb_hover.yaml``).

All but ``graph`` run in one process (:mod:`.uwb_loop`, faster than real time) with the
parameters of ``config/params/uwb.yaml``. ``--profile fma_lab`` flies hover, rectangle, outage
and drag in the realistic arena (aerodynamic drag, vehicle and UWB imperfections,
config/profiles/fma_lab.yaml) against the thesis's real flights. Writes ``uwb.json`` and one PNG per part into
``--out``. Run from the repository root.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

PARTS = ('hover', 'rectangle', 'outage', 'outliers', 'nees', 'drag', 'graph')


def register(subparsers) -> None:
    p = subparsers.add_parser('uwb', help='P6: UWB + IMU estimator (hover, rectangle, outage, outliers, NEES, drag)',
                              description=__doc__.split('\n\n')[0] + ' JSON + PNG; run from the repository root.')
    p.add_argument('--out', default='out/uwb', help='output directory (default: out/uwb)')
    p.add_argument('--only', nargs='+', choices=PARTS, default=None, metavar='PART',
                   help=f'parts to run (default: all): {" ".join(PARTS)}')
    p.add_argument('--duration', type=float, default=60.0, help='hover seconds (default: 60)')
    p.add_argument('--laps', type=int, default=11, help='rectangle laps (default: 11, as P6)')
    p.add_argument('--runs', type=int, default=6, help='NEES runs per reset mode (default: 6)')
    p.add_argument('--reset-mode', choices=('first_order', 'none'), default=None,
                   help='override the reset of config/params/uwb.yaml for hover/rectangle/outage/outliers')
    p.add_argument('--seed', type=int, default=1, help='random seed of the hover (default: 1)')
    p.add_argument('--profile', default=None,
                   help="realism profile for hover, rectangle, outage, drag: 'ideal' or 'fma_lab' "
                        "(config/profiles/); default: the world's (ideal)")
    p.set_defaults(func=run)


def _json(obj):
    if isinstance(obj, dict):
        return {k: _json(v) for k, v in obj.items() if not k.startswith('_')}
    if isinstance(obj, (list, tuple)):
        return [_json(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def run(args: argparse.Namespace) -> int:
    from fma_estimator.experiments import uwb_plots as plots
    from fma_estimator.experiments import uwb_runs as runs
    from fma_msgs_py.config import ConfigError

    if not (Path.cwd() / runs.PARAMS).is_file():
        print(f'error: run from the repository root ({runs.PARAMS} not found)')
        return 2
    if not args.duration > 0 or args.laps < 1 or args.runs < 1:
        print('error: --duration must be > 0, --laps and --runs >= 1')
        return 2
    parts = args.only or list(PARTS)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    over = {'reset_mode': args.reset_mode} if args.reset_mode else {}
    lab = {'profile': args.profile} if args.profile else {}
    result: dict = {'thesis': runs.THESIS, 'parts': parts, 'profile': args.profile or 'ideal'}
    path = out / 'uwb.json'
    if path.is_file():
        try:
            result = {**json.loads(path.read_text()), 'thesis': runs.THESIS, 'parts': parts,
                      'profile': args.profile or 'ideal'}
        except ValueError:
            pass
    say = lambda line: print(line, flush=True)          # noqa: E731
    try:
        if args.profile:
            from fma_sim.core.profile import load_profile
            load_profile(args.profile)                  # a bad name fails before any part
        for part in parts:
            t0 = time.monotonic()
            say(f'{part} ...')
            if part == 'hover':
                r, tr = runs.hover(duration=args.duration, seed=args.seed, **over, **lab)
                plots.plot_hover(tr, tr['t'][-1] - args.duration, out / 'uwb_hover.png',
                                 f'UWB hover {args.duration:g} s (in process, profile {result["profile"]}): std '
                                 f'{r["std_mm"]} mm, mean {r["mean_mm"]} mm (thesis mean 50 / 244 mm)')
                say(f"  [{result['profile']}] error mean {r['mean_mm']} mm, std {r['std_mm']} mm; tracking "
                    f"RMS {r['tracking_rms_mm']} mm | thesis (real flight): mean 50 (horizontal) / 244 "
                    f"(vertical) mm, std 36 / 36 / 53 mm, tracking RMS 302 mm")
            elif part == 'rectangle':
                r, tr = runs.rectangle(laps=args.laps, **over, **lab)
                r['profile'] = result['profile']
                plots.plot_rectangle(tr, tr['t'][-1] - (r['samples'] / 200.0), out / 'uwb_rectangle.png', r)
                say(f"  [{result['profile']}] max speed {r['max_speed_m_s']} m/s; error norm mean "
                    f"{r['norm_mean_mm']} mm, std {r['norm_std_mm']} mm (thesis 41 / 123 mm); per axis "
                    f"std {r['std_mm']} mm")
            elif part == 'outage':
                r, tr = runs.outage(**over, **lab)
                plots.plot_outage(tr, r['outage_s'], out / 'uwb_outage.png')
                say(f"  sigma {r['horizontal_sigma_before_mm']} -> {r['horizontal_sigma_at_end_mm']} mm, error at "
                    f"end {r['horizontal_error_at_end_mm']} mm, recovery {r['error_recovery_s']} s")
            elif part == 'outliers':
                r = runs.outliers(**over)
                for k in ('p6_literal_d2_gt_3', 'three_sigma', 'no_gate'):
                    say(f"  {k}: outliers rejected {r[k]['outliers_rejected']}, clean rejected "
                        f"{r[k]['clean_rejected']}, error std {r[k]['error']['std_mm']} mm")
            elif part == 'nees':
                r = runs.nees_runs(runs=args.runs, progress=say)
                plots.plot_nees(r, out / 'uwb_nees.png')
                say(f"  mean NEES first_order {r['first_order']['mean_nees']}, none {r['none']['mean_nees']} "
                    f"(9 expected, 95 % band {r['band_95_of_run_average']})")
            elif part == 'drag':
                r = runs.drag(**over, **lab)
                for k in ('with_drag_model', 'without_drag_model'):
                    say(f"  {k}: rectangle error norm mean {r[k]['rectangle']['norm_mean_mm']} mm, std "
                        f"{r[k]['rectangle']['norm_std_mm']} mm, yaw error std "
                        f"{r[k]['rectangle']['yaw_error_std_deg']} deg")
            else:
                from fma_estimator.experiments.uwb_graph import graph_hover
                r, tr = graph_hover(duration=args.duration, progress=say)
                plots.plot_hover(tr, tr['t'][0], out / 'uwb_graph_hover.png',
                                 f'UWB hover {args.duration:g} s on the process graph: std {r["std_mm"]} mm')
                say(f"  graph: error mean {r['mean_mm']} mm, std {r['std_mm']} mm, complete {r['complete']}")
            r['wall_s'] = round(time.monotonic() - t0, 1)
            result[part] = r
            path.write_text(json.dumps(_json(result), indent=1))
    except ConfigError as exc:
        print(f'error: {exc}')
        return 2
    say(f'wrote {path} and PNGs in {out}')
    return 0
