"""`fma bag scene BAG`: the live view's 3D scene for a recorded flight, as an MCAP file.

Feeds the bag's messages, in log-time order, to the same scene builder the viz node uses and
writes a frame every 1/``--rate-hz`` sim seconds into ``<BAG>-scene.mcap`` (beside the bag:
a second .mcap inside a rosbag2 directory would be taken for one of its storage files when
the bag has to be recovered). Log times are the bag's (sim time), so Foxglove opens the
bag and the scene file together and replays the flight with the 3D view and the plots of
``config/foxglove/fma_layout.json``.
"""
from __future__ import annotations

import argparse
import heapq
import sys
from pathlib import Path

from fma_msgs_py.config import ConfigError, load_world
from fma_sim.bag.reader import BagError, bag_info, read_messages
from fma_sim.cli.errors import CliError

DEFAULT_WORLD = Path('config/worlds/single.yaml')


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument('bag', type=Path, help='rosbag2 directory (or one .mcap file)')
    p.add_argument('-o', '--output', type=Path, metavar='FILE',
                   help='scene MCAP to write (default: <BAG>-scene.mcap beside the bag)')
    p.add_argument('--world', type=Path, default=DEFAULT_WORLD,
                   help=f'world file of the flight: room size, vehicle models (default {DEFAULT_WORLD})')
    p.add_argument('--rate-hz', type=float, default=30.0, help='scene frames per sim second (30)')
    p.add_argument('--overwrite', action='store_true', help='replace an existing output file')
    p.add_argument('--quiet', action='store_true', help='no progress on stderr')


def _bodies(topic_kinds: dict[str, tuple[str, str]], world_vehicles: list[str],
            world_balls: list[str]) -> tuple[list[str], list[str]]:
    """Vehicles (bodies with vehicle-only topics or in the world) and balls (the others).

    ``/<b>/estimate/odom`` is a vehicle's or a ball's estimate (one pattern): not a clue."""
    vehicle_kinds = {'rotors', 'mocap_pose', 'failsafe', 'trajectory', 'reference'}
    named = {name for kind, name in topic_kinds.values() if name}
    vehicles = sorted(({n for kind, n in topic_kinds.values() if kind in vehicle_kinds}
                       | (named & set(world_vehicles))) - set(world_balls))
    balls = sorted({n for kind, n in topic_kinds.values()
                    if kind in ('truth', 'mocap_point', 'ball_prediction')} - set(vehicles))
    return vehicles, balls


def write_scene(bag: Path, output: Path, world_file: Path, rate_hz: float, *,
                overwrite: bool = False, progress: bool = True) -> dict:
    """Write the scene MCAP of ``bag``; returns counts (frames, messages used, rejected)."""
    from fma_sim.viz.channels import SceneChannels, open_mcap
    from fma_sim.viz.scene_builder import SceneBuilder
    from fma_sim.viz.scene_inputs import SceneInputs
    from fma_sim.viz.topic_map import classify

    if not rate_hz > 0:
        raise CliError(f'--rate-hz must be > 0, got {rate_hz:g}')
    if output.exists() and not overwrite:
        raise CliError(f'{output} exists (use --overwrite)')
    try:
        world = load_world(world_file)
        info = bag_info(bag)
    except (ConfigError, BagError) as exc:
        raise CliError(str(exc)) from None
    kinds = {t: k for t, ti in info.topics.items() if (k := classify(t, ti.msgtype)) is not None}
    vehicles, balls = _bodies(kinds, world.vehicle_names,
                              [b.name for b in getattr(world, 'balls', ())])
    unknown = [v for v in vehicles if v not in world.vehicle_names]
    if unknown:
        raise CliError(f'vehicle(s) {", ".join(unknown)} of the bag are not in {world_file} '
                       f'(it has {", ".join(world.vehicle_names)}): pass the flight\'s --world')
    if not vehicles:
        raise CliError(f'{bag}: no vehicle topics (truth, rotors, mocap, estimate) to draw')
    kinds = {t: (k, n) for t, (k, n) in kinds.items()
             if not (k == 'estimate' and n not in vehicles)}      # ball estimates: not drawn
    try:
        data = read_messages(bag, list(kinds))
    except BagError as exc:
        raise CliError(str(exc)) from None
    stream = heapq.merge(*[[(ns, i, topic, m) for i, (ns, m) in enumerate(msgs)]
                           for topic, msgs in data.items()], key=lambda item: (item[0], item[1]))
    inputs = SceneInputs(vehicles, balls)
    builder = SceneBuilder(world)
    channels = SceneChannels(vehicles)
    period = int(round(1e9 / rate_hz))
    start = info.start_ns
    end = start + info.duration_ns
    next_frame = start
    frames = used = 0
    last_shown = -1
    output.parent.mkdir(parents=True, exist_ok=True)
    if output.exists():
        output.unlink()
    with open_mcap(channels, output):
        channels.log_arena(builder.arena(start * 1e-9), start * 1e-9)
        for ns, _, topic, msg in stream:
            while ns >= next_frame:
                channels.log(builder.frame(inputs, next_frame * 1e-9))
                frames += 1
                next_frame += period
            kind, name = kinds[topic]
            used += inputs.ingest(kind, name, msg)
            percent = int(100 * (ns - start) / max(end - start, 1))
            if progress and percent // 10 != last_shown:
                last_shown = percent // 10
                print(f'  {percent:3d} % ({(ns - start) * 1e-9:.1f} s of {info.duration_ns * 1e-9:.1f} s)',
                      file=sys.stderr, flush=True)
        channels.log(builder.frame(inputs, next_frame * 1e-9))
        frames += 1
    return {'frames': frames, 'messages': used, 'rejected': dict(inputs.rejected),
            'last_error': dict(inputs.last_error), 'vehicles': vehicles, 'balls': balls,
            'topics': channels.topics()}


def run(args: argparse.Namespace) -> int:
    bag = args.bag
    output = args.output or bag.parent / f'{bag.name.removesuffix(".mcap")}-scene.mcap'
    result = write_scene(bag, output, args.world, args.rate_hz, overwrite=args.overwrite,
                         progress=not args.quiet)
    print(f'{output}: {result["frames"]} frames at {args.rate_hz:g} Hz from '
          f'{result["messages"]} messages ({", ".join(result["vehicles"])}'
          f'{"; balls " + ", ".join(result["balls"]) if result["balls"] else ""})')
    for key, count in result['rejected'].items():
        print(f'  dropped {count} unusable {key} message(s), last: {result["last_error"][key]}')
    print('  open it in Foxglove together with the bag; layout: config/foxglove/fma_layout.json')
    return 0
