"""`fma record -o DIR [TOPICS... | --all]`: record a running graph into a rosbag2 MCAP bag.

Like `ros2 bag record`: the recorder node subscribes to every (or the listed) topic by the
type discovered at run time, raw CDR with the publishers' QoS, and writes a rosbag2 v9
directory with MCAP storage. Stop with Ctrl-C or `--duration`. Log times are sim time when
`/clock` runs (else wall time). The bag is flushed four times a second, so even a recorder
killed with SIGKILL leaves a bag that `fma bag info` recovers.
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

from fma_sim.cli.errors import CliError
from fma_sim.cli.launch import Launcher
from fma_sim.cli.launch_spec import RECORDER_NAME, LaunchConfig, NodeSpec, yaml_quote


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('record', help='record topics into a rosbag2 MCAP bag '
                              '(like ros2 bag record)',
                              description=__doc__.split('\n\n')[1].replace('\n', ' '))
    p.add_argument('topics', nargs='*', metavar='TOPIC', help='topics to record (default: all)')
    p.add_argument('-o', '--output', type=Path, required=True, metavar='DIR',
                   help='bag directory to create (must not exist)')
    p.add_argument('-a', '--all', action='store_true', help='record every topic (the default '
                   'when no TOPIC is given)')
    p.add_argument('--exclude', default='', metavar='REGEX',
                   help='do not record topics matching this regular expression')
    p.add_argument('--max-bag-size', type=int, default=0, metavar='BYTES',
                   help='split into a new .mcap file after BYTES (0 = never)')
    p.add_argument('--max-bag-duration', type=float, default=0.0, metavar='S',
                   help='split into a new .mcap file every S seconds of log time (0 = never)')
    p.add_argument('--duration', type=float, metavar='S',
                   help='stop after S seconds (sim time when /clock runs, else wall time)')
    p.add_argument('--wall-time', action='store_true',
                   help='stamp with wall time even when /clock runs')
    p.add_argument('--flush-period', type=float, default=0.25, metavar='S',
                   help='wall seconds between flushes to disk (default 0.25)')
    p.add_argument('--quiet', action='store_true', help="don't echo the recorder's log")
    p.set_defaults(func=run)


def recorder_spec(output: Path, topics: list[str], exclude: str = '', max_bytes: int = 0,
                  max_duration: float = 0.0, sim_time: bool = True,
                  flush_period: float = 0.25) -> NodeSpec:
    """The recorder node process for these options (also used by ``fma scenario``)."""
    bad = [t for t in topics if not t.startswith('/')]
    if bad:
        raise CliError(f'topic names start with /: {", ".join(bad)}')
    try:
        re.compile(exclude)
    except re.error as exc:
        raise CliError(f'--exclude: invalid regular expression {exclude!r}: {exc}') from None
    if max_bytes < 0 or max_duration < 0:
        raise CliError('--max-bag-size and --max-bag-duration must be >= 0')
    if not flush_period > 0:
        raise CliError(f'--flush-period must be > 0, got {flush_period:g}')
    if output.exists():
        raise CliError(f'bag output {output} exists already (bags are never overwritten)')
    args = ['-p', f'output:={output}', '-p', f'use_sim_time:={"true" if sim_time else "false"}',
            '-p', f'max_bag_size:={int(max_bytes)}', '-p', f'max_bag_duration:={float(max_duration)}',
            '-p', f'flush_period:={float(flush_period)}']
    if topics:
        args += ['-p', f'topics:=[{",".join(topics)}]']
    if exclude:
        args += ['-p', f'exclude:={yaml_quote(exclude)}']
    return NodeSpec('fma_sim', 'recorder', RECORDER_NAME, (), tuple(args))


def run(args: argparse.Namespace) -> int:
    if args.all and args.topics:
        raise CliError('give either TOPIC names or --all, not both')
    if args.duration is not None and not args.duration > 0:
        raise CliError(f'--duration must be > 0, got {args.duration}')
    spec = recorder_spec(args.output, list(args.topics), args.exclude, args.max_bag_size,
                         args.max_bag_duration, not args.wall_time, args.flush_period)
    config = LaunchConfig(path=Path('fma record'), nodes=(spec,))
    return Launcher(config, duration=args.duration, quiet=args.quiet).run()
