"""``fma demo``: take off, hover, fly waypoints, land; record a bag; print the flight summary.

Runs ``fma launch config/launch/demo.yaml --record out/demo-<timestamp>`` (the launch file stops
on ``mission/done`` and has a wall-clock timeout), then ``fma summary`` of the bag.
"""
from __future__ import annotations

import argparse
from dataclasses import replace
from datetime import datetime
from pathlib import Path

from fma_msgs_py.config import ConfigError
from fma_sim.cli.errors import CliError
from fma_sim.cli.launch import EXIT_OK, Launcher
from fma_sim.cli.launch_file import RecordSpec, load_launch_file
from fma_sim.cli.summary import summarize

REPO_CONFIG = Path(__file__).resolve().parents[4] / 'config'


def default_launch_file() -> Path:
    """``config/launch/demo.yaml`` of the working directory, else of the source checkout."""
    local = Path('config/launch/demo.yaml')
    return local if local.is_file() else REPO_CONFIG / 'launch' / 'demo.yaml'


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('demo', help='fly the demo mission, record it, print a summary',
                              description=__doc__.split('\n\n')[0].split(': ', 1)[1] + ' '
                              + __doc__.split('\n\n')[1].replace('\n', ' '))
    p.add_argument('--output', type=Path, metavar='DIR',
                   help='bag directory (default out/demo-<timestamp>; must not exist)')
    p.add_argument('--file', type=Path, metavar='FILE',
                   help='launch file (default config/launch/demo.yaml)')
    p.add_argument('--timeout', type=float, metavar='S',
                   help='wall seconds before giving up (default: timeout: of the launch file)')
    p.add_argument('--quiet', action='store_true', help="don't echo the nodes' output")
    p.add_argument('--compose', action='store_true',
                   help='the nodes of each namespace in one process (as fma launch --compose)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    file = args.file or default_launch_file()
    output = args.output or Path('out') / f'demo-{datetime.now().strftime("%Y%m%d-%H%M%S")}'
    if output.exists():
        raise CliError(f'{output} exists already (bags are never overwritten)')
    try:
        config = load_launch_file(file)
    except ConfigError as exc:
        raise CliError(str(exc)) from None
    config = replace(config, record=replace(config.record or RecordSpec(), output=str(output)))
    if args.timeout is not None:
        config = replace(config, timeout=args.timeout)
    if args.compose:
        config = replace(config, compose=True)
    status = Launcher(config, quiet=args.quiet).run()
    if not (output / 'metadata.yaml').is_file():
        print(f'no bag written ({output}); launch exit status {status}')
        return status or 1
    print(f'\nbag: {output}')
    print(summarize(output, output.parent / f'{output.name}-summary.png'))
    return status if status != EXIT_OK else 0
