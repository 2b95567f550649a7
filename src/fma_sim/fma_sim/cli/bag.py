"""`fma bag info DIR` / `fma bag export DIR --csv|--png` / `fma bag scene DIR`: what a bag
holds, tables, plots and the Foxglove 3D scene.

`info` prints what `ros2 bag info` does (files, size, duration, message count, topics with
type, count and QoS); an unfinished bag (recorder killed) is scanned and the report says how
many messages were recovered and lost. `export` writes one CSV per standard topic and/or one
PNG per vehicle (position truth vs mocap vs estimate, commands, failsafe state, events); of an
unfinished bag it exports what was recovered, says what was recovered and lost, and exits 1.
"""
from __future__ import annotations

import argparse
import json
import re
import sys
from datetime import datetime, timezone
from pathlib import Path

from fma_sim.bag.reader import BagError, BagInfo, bag_info, read_messages
from fma_sim.cli import bag_export as bx
from fma_sim.cli.errors import CliError

EXIT_DAMAGED = 1      # export of a damaged (unfinished) bag: partial, see the error line


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('bag', help='bag info and export (CSV, PNG)',
                              description=__doc__.split('\n\n')[1].replace('\n', ' '))
    sub = p.add_subparsers(title='actions', metavar='<action>')
    info = sub.add_parser('info', help='topics, types, counts, duration, size (ros2 bag info)')
    info.add_argument('bag', type=Path, help='rosbag2 directory')
    info.add_argument('--fast', action='store_true',
                      help='trust metadata.yaml: do not read the files (no CRC check)')
    info.set_defaults(func=run_info)
    ex = sub.add_parser('export', help='CSV tables and PNG plots of the standard topics')
    ex.add_argument('bag', type=Path, help='rosbag2 directory')
    ex.add_argument('--csv', action='store_true', help='one CSV per standard topic')
    ex.add_argument('--png', action='store_true', help='one PNG per vehicle')
    ex.add_argument('-o', '--output', type=Path, metavar='DIR',
                    help='output directory (default: <BAG>-export beside the bag)')
    ex.set_defaults(func=run_export)
    from fma_sim.cli import bag_scene
    sc = sub.add_parser('scene', help='the Foxglove 3D scene of a flight as an MCAP beside the bag',
                        description=bag_scene.__doc__.split('\n\n')[1].replace('\n', ' '))
    bag_scene.add_arguments(sc)
    sc.set_defaults(func=bag_scene.run)
    cmp = sub.add_parser('compare', help='are two bags the same flight? (count and payload '
                         'digest per topic; wall-time fields aside)',
                         description='Compare two bags topic by topic: message count and a '
                         'digest of the payload bytes. Wall time is set aside (the wall-time '
                         'values of /diagnostics, /rosout stamps; /parameter_events is skipped). '
                         'Exit 0 when every topic is the same, 1 otherwise.')
    cmp.add_argument('first', type=Path, help='rosbag2 directory')
    cmp.add_argument('second', type=Path, help='rosbag2 directory')
    cmp.set_defaults(func=run_compare)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def run_compare(args: argparse.Namespace) -> int:
    from fma_sim.bag.compare import compare
    try:
        verdicts = compare(args.first, args.second)
    except BagError as exc:
        raise CliError(str(exc)) from None
    width = max((len(t) for t, _ in verdicts), default=10)
    for topic, verdict in verdicts:
        print(f'  {topic:<{width}}  {verdict}')
    differ = [t for t, v in verdicts if v != 'same']
    print(f'{len(verdicts) - len(differ)} of {len(verdicts)} topics the same'
          + (f'; differ: {", ".join(differ)}' if differ else ': the same flight'))
    return 1 if differ else 0


def _size(n: int) -> str:
    for unit in ('B', 'KiB', 'MiB', 'GiB'):
        if n < 1024 or unit == 'GiB':
            return f'{n:.1f} {unit}' if unit != 'B' else f'{n} B'
        n /= 1024
    return f'{n} B'


def _stamp(ns: int, sim: bool) -> str:
    if sim:
        return f'{ns * 1e-9:.3f} s (sim time)'
    return datetime.fromtimestamp(ns * 1e-9, tz=timezone.utc).strftime('%Y-%m-%d %H:%M:%S.%f UTC')


def _qos_text(qos: list[dict]) -> str:
    if not qos:
        return '-'
    return ', '.join(sorted({f'{q.get("reliability", "?")}/{q.get("durability", "?")}'
                             for q in qos}))


def recorded_loss(custom_data: dict[str, str]) -> dict[str, int] | None:
    """Messages the recorder counted as lost per topic (``fma.lost``), None for a bag
    recorded without the count (another recorder, or an older fma)."""
    text = custom_data.get('fma.lost')
    if text is None:
        return None
    try:
        data = json.loads(text)
        return {str(k): int(v) for k, v in data.items()}
    except (ValueError, TypeError, AttributeError):
        return None


def describe(info: BagInfo) -> str:
    sim = info.custom_data.get('fma.time_base', 'sim' if info.start_ns < 10**17 else 'wall') == 'sim'
    lines = [f'Bag:               {info.path}']
    lines.append('Files:             ' + ', '.join(f'{f.name} ({_size(f.stat().st_size)})'
                                                   for f in info.files))
    lines.append(f'Bag size:          {_size(info.size_bytes)}')
    lines.append(f'Storage id:        {info.storage} (rosbag2 version {info.version})')
    lines.append(f'Duration:          {info.duration_ns * 1e-9:.3f} s')
    lines.append(f'Start:             {_stamp(info.start_ns, sim)}')
    lines.append(f'End:               {_stamp(info.start_ns + info.duration_ns, sim)}')
    lines.append(f'Messages:          {info.message_count}')
    if info.real_time_factor is not None:
        lines.append(f'Real-time factor:  {info.real_time_factor:.3f}')
    lost = recorded_loss(info.custom_data)
    try:
        publishers = json.loads(info.custom_data.get('fma.publishers', '{}'))
    except ValueError:
        publishers = {}
    if lost is not None:
        lines.append(f'Lost (recorder):   {sum(lost.values())}' + (
            '' if sum(lost.values()) else ' (every sample the publishers sent is in the bag)'))
    width = max([len(t) for t in info.topics] + [5])
    lines.append(f'Topics:            {len(info.topics)}')
    for name, t in sorted(info.topics.items()):
        gone = ''
        if lost and lost.get(name):
            who = publishers.get(name)
            gone = f'  lost {lost[name]}' + (f' (from {", ".join(who)})' if who else '')
        lines.append(f'  {name:<{width}}  {t.msgtype:<40} {t.count:>8}  QoS '
                     f'{_qos_text(t.offered_qos)}{gone}')
    if info.recovery is not None:
        lines.append(f'WARNING: unfinished bag: {info.recovery.describe()}')
    return '\n'.join(lines)


def run_info(args: argparse.Namespace) -> int:
    try:
        info = bag_info(args.bag, verify=not args.fast)
    except BagError as exc:
        raise CliError(str(exc)) from None
    print(describe(info))
    return 0


def run_export(args: argparse.Namespace) -> int:
    if not (args.csv or args.png):
        raise CliError('say what to export: --csv and/or --png')
    try:
        info = bag_info(args.bag)
        wanted = {name: bx.table_for(name, t.msgtype) for name, t in info.topics.items()}
        wanted = {k: v for k, v in wanted.items() if v is not None}
        data = read_messages(args.bag, list(wanted))
    except BagError as exc:
        raise CliError(str(exc)) from None
    out = args.output or args.bag.parent / f'{args.bag.name}-export'
    out.mkdir(parents=True, exist_ok=True)
    tables = {}
    for topic, (cols, build) in wanted.items():
        rows = [row for ns, m in data.get(topic, []) for row in build(ns, m)]
        tables[topic] = rows
        if args.csv:
            bx.write_csv(out / bx.csv_name(topic), cols, rows)
            print(f'{out / bx.csv_name(topic)}: {len(rows)} rows')
    skipped = sorted(set(info.topics) - set(wanted))
    if args.csv and skipped:
        print(f'not exported (not a standard fma topic): {", ".join(skipped)}')
    if args.png:
        vehicles = sorted({m.group(1) for t in info.topics
                           if (m := re.match(r'^/([A-Za-z][A-Za-z0-9_]*)/(truth|estimate)/odom$', t))}
                          | {m.group(1) for t in info.topics
                             if (m := re.match(r'^/mocap/([A-Za-z][A-Za-z0-9_]*)/pose$', t))})
        if not vehicles:
            print('no vehicle topics in the bag: no plot')
        for v in vehicles:
            png = out / f'{v}.png'
            bx.plot_vehicle(png, v, tables)
            print(f'plot: {png}')
    if info.recovery is not None:         # the export is partial: say so and fail
        print(f'error: damaged bag, exported what was recovered: {info.recovery.describe()}',
              file=sys.stderr)
        return EXIT_DAMAGED
    return 0
