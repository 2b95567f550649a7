"""`fma replay DIR`: publish a bag's messages with their recorded QoS and timing.

Like `ros2 bag play`: `--rate` speeds up or slows down, `--loop` repeats, `--clock`
publishes /clock from the bag time (nodes with use_sim_time then run on bag time, e.g. an
estimator fed with the recorded mocap poses), `--topics` / `--exclude` choose what is
replayed, `--start-offset` skips the beginning, `--remap /a:=/b` renames. Bags written by
rosbags, the mcap libraries or `ros2 bag record` replay the same way; an unfinished bag is
recovered first (with a warning), a damaged one is refused with the file and the problem.
"""
from __future__ import annotations

import argparse
import os
import signal
import subprocess
import tempfile
from pathlib import Path

import yaml

from fma_sim.bag.playback import Playback, PlaybackError, PlaybackOptions, parse_remaps
from fma_sim.bag.source import BagError, BagSource
from fma_sim.cli.ament import find_executable
from fma_sim.cli.errors import CliError


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('replay', help='replay a bag (like ros2 bag play)',
                              description=__doc__.split('\n\n')[1].replace('\n', ' '))
    p.add_argument('bag', type=Path, help='rosbag2 directory')
    p.add_argument('--rate', type=float, default=1.0, help='speed factor (default 1)')
    p.add_argument('--loop', action='store_true', help='start again at the end')
    p.add_argument('--clock', action='store_true', help='publish /clock from the bag time')
    p.add_argument('--clock-rate', type=float, default=200.0, metavar='HZ',
                   help='/clock rate with --clock (default 200)')
    p.add_argument('--topics', nargs='+', default=[], metavar='TOPIC',
                   help='replay only these topics')
    p.add_argument('--exclude', default='', metavar='REGEX', help='do not replay these topics')
    p.add_argument('--start-offset', type=float, default=0.0, metavar='S',
                   help='skip the first S seconds of the bag')
    p.add_argument('--remap', nargs='+', default=[], metavar='OLD:=NEW',
                   help='rename topics, e.g. /cf1/estimate/odom:=/cf1/recorded/estimate')
    p.add_argument('--wait-for-subscribers', type=float, default=0.0, metavar='S',
                   help='wait up to S wall seconds for a subscriber on every topic first')
    p.set_defaults(func=run)


def node_params(args: argparse.Namespace) -> dict:
    """Validated parameters of the replay node for these options (raises CliError)."""
    try:
        options = PlaybackOptions(rate=args.rate, topics=list(args.topics) or None,
                                  exclude=args.exclude, start_offset_s=args.start_offset,
                                  remap=parse_remaps(list(args.remap)), loop=args.loop)
        Playback(BagSource(args.bag, verify=True), options)
    except (BagError, PlaybackError) as exc:
        raise CliError(str(exc)) from None
    if not args.clock_rate > 0:
        raise CliError(f'--clock-rate must be > 0, got {args.clock_rate:g}')
    return {'bag': str(args.bag), 'rate': float(args.rate), 'loop': bool(args.loop),
            'clock': bool(args.clock), 'clock_rate_hz': float(args.clock_rate),
            'topics': list(args.topics) or [''], 'exclude': args.exclude,
            'start_offset': float(args.start_offset), 'remap': list(args.remap) or [''],
            'wait_for_subscribers': float(args.wait_for_subscribers)}


def run(args: argparse.Namespace) -> int:
    params = node_params(args)
    exe = find_executable('fma_sim', 'replay').path
    with tempfile.TemporaryDirectory(prefix='fma_replay_') as tmp:
        file = Path(tmp) / 'replay.yaml'
        file.write_text(yaml.safe_dump({'replay': {'ros__parameters': params}}))
        proc = subprocess.Popen([str(exe), '--ros-args', '--params-file', str(file)],
                                env=dict(os.environ))
        try:
            return proc.wait()
        except KeyboardInterrupt:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
            return 130
