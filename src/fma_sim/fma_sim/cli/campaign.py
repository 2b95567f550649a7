"""``fma campaign faults``: the project's fault campaign against one recorded blind-hover flight.

>= 200 faults of every kind (bad messages into every input, a command flood, bad runtime
parameters, owner-timed radio dropouts, mocap dropouts and radio loss) while the vehicle hovers
at 1 m on the graph of config/launch/blind_hover.yaml; prints node crashes, unintended floor
contacts, counted and uncounted lost messages, refused parameters and the blind-hover
watchdog's switch latency in cycles, then the whole JSON. Run from the repository root.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from fma_sim.cli.errors import CliError

EXIT_FAILED = 1          # a crash, an accepted bad parameter or a refused fault window

_EXAMPLES = """examples:
  fma campaign faults                              # 280 faults (20 of each kind), ~2-4 min
  fma campaign faults --faults 60 --output out/fault_campaign --json out/faults.json
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('campaign', help='run a project campaign (faults)',
                              description='Project campaigns. '
                              "'fma campaign <name> --help' lists its options.")
    sub = p.add_subparsers(title='campaigns', metavar='<name>')
    f = sub.add_parser('faults', help='>= 200 faults of every kind over one recorded '
                       'blind-hover flight', description=__doc__.split('\n\n')[1].replace(
                           '\n', ' '), epilog=_EXAMPLES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    f.add_argument('--faults', type=int, default=280,
                   help='number of faults, cycling through the kinds (default 280)')
    f.add_argument('--spacing', type=float, default=0.15,
                   help='sim seconds between two faults (default 0.15)')
    f.add_argument('--output', type=Path, default=None,
                   help='bag directory of the flight (default out/fault_campaign-<time>)')
    f.add_argument('--json', type=Path, default=None, help='also write the figures here')
    f.add_argument('--launch', type=Path, default=Path('config/launch/blind_hover.yaml'),
                   help='the graph (default config/launch/blind_hover.yaml)')
    f.set_defaults(func=run_faults)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def _progress(done: int, total: int, sim_time: float, started: float) -> None:
    if sys.stderr.isatty() or done % 20 == 0 or done == total:
        wall = time.monotonic() - started
        left = wall / done * (total - done)
        end = '\r' if sys.stderr.isatty() and done < total else '\n'
        print(f'faults {done}/{total}  sim t = {sim_time:6.1f} s  {wall:5.0f} s wall, '
              f'~{left:.0f} s left', end=end, file=sys.stderr, flush=True)


def run_faults(args: argparse.Namespace) -> int:
    if args.faults < 1:
        raise CliError(f'--faults must be >= 1, got {args.faults}')
    if not args.spacing > 0:
        raise CliError(f'--spacing must be > 0 sim seconds, got {args.spacing:g}')
    if not args.launch.is_file():
        raise CliError(f'launch file {args.launch} not found (run from the repository root)')
    output = args.output or Path('out') / f'fault_campaign-{time.strftime("%Y%m%d-%H%M%S")}'
    if output.exists():
        raise CliError(f'bag output {output} exists already (bags are never overwritten)')
    from fma_sim.fault_campaign import run_campaign
    from fma_sim.fault_campaign.figures import summary_lines

    started = time.monotonic()
    print(f'fault campaign: {args.faults} faults, one every {args.spacing:g} sim s; bag '
          f'{output}', file=sys.stderr, flush=True)
    try:
        r = run_campaign(args.faults, args.spacing, output, launch=args.launch,
                         progress=lambda d, n, t: _progress(d, n, t, started))
    except (FileNotFoundError, RuntimeError) as exc:
        raise CliError(str(exc).splitlines()[0], EXIT_FAILED) from None
    for line in summary_lines(r):
        print(line)
    text = json.dumps(r, indent=1)
    print(text)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text)
    bad = r['node_crashes'] or r['bad_parameters_accepted'] or r['fault_windows_refused']
    return EXIT_FAILED if bad else 0
