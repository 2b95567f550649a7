"""`fma throw`: throw a ball in the running arena (P1 §9's person with a ball).

Sets the arena's `throw_*` parameters through SetParameters (as `ros2 param set` would)
and calls its `/arena/throw` service (std_srvs/Trigger), whose reply is the throw as JSON.
Without --position/--velocity the throw is drawn from the default throw distribution
(fma_sim/core/throws.py: launched 3-4 m from the vehicle, aimed to pass within 0.7 m of
its net); --seed picks a reproducible one. With --wait the command waits for the outcome:
the arena's `catch` or `ball_landed` event on /fma/events.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from typing import Any

from fma_sim.cli.errors import CliError

EXIT_FAILED = 1
OUTCOMES = ('catch', 'ball_landed')

_EXAMPLES = """examples:
  fma throw --vehicle cf1                       # a random throw of the default distribution
  fma throw --vehicle cf1 --seed 7 --wait 5     # a reproducible one; wait for catch / landing
  fma throw --vehicle cf1 --ball ball1 --position 4 0 1.2 --velocity -4 0 4
"""


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'must be finite, got {text!r}')
    return value


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('throw', help='throw a ball in the running arena (random, seeded '
                              'or explicit)', description=__doc__.split('\n\n')[1].replace(
                                  '\n', ' '), epilog=_EXAMPLES,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--vehicle', default='cf1', help='vehicle a random throw is aimed at '
                   '(default cf1)')
    p.add_argument('--ball', default='', help="ball to throw (default: the world's first)")
    p.add_argument('--position', nargs=3, type=_finite, metavar=('X', 'Y', 'Z'),
                   help='explicit launch position (m, map); needs --velocity')
    p.add_argument('--velocity', nargs=3, type=_finite, metavar=('VX', 'VY', 'VZ'),
                   help='explicit launch velocity (m/s, map); needs --position')
    p.add_argument('--seed', type=int, metavar='S',
                   help='seed of a random throw (default: the arena\'s next one)')
    p.add_argument('--wait', type=float, default=0.0, metavar='S',
                   help='wait up to S (sim) seconds for the catch or landing event')
    p.add_argument('--timeout', type=float, default=10.0, metavar='S',
                   help='wall seconds to wait for the arena\'s services (default 10)')
    p.set_defaults(func=run)


def throw_settings(vehicle: str, ball: str = '', position=None, velocity=None,
                   seed: int | None = None) -> dict[str, Any]:
    """The arena's throw_* parameter values for one throw (checked here first)."""
    if (position is None) != (velocity is None):
        raise CliError('--position and --velocity go together (an explicit throw needs both)')
    if position is not None and seed is not None:
        raise CliError('--seed is for a random throw; an explicit throw has no seed')
    if seed is not None and seed < 0:
        raise CliError(f'--seed must be >= 0, got {seed}')
    from fma_sim.core.throws import check_thrower_settings
    try:                 # the world is not known here: the default 10 m arena, no name checks
        check_thrower_settings({k: v for k, v in (('throw_seed', seed),
                                                  ('throw_position', position),
                                                  ('throw_velocity', velocity))
                                if v is not None}, None, None)
    except ValueError as exc:
        raise CliError(f'--{str(exc).replace("throw_", "", 1)}') from None
    settings: dict[str, Any] = {'throw_vehicle': vehicle, 'throw_ball': ball,
                                'throw_mode': 'random' if position is None else 'explicit',
                                'throw_seed': -1 if seed is None else int(seed)}
    if position is not None:
        settings['throw_position'] = [float(x) for x in position]
        settings['throw_velocity'] = [float(x) for x in velocity]
    return settings


def request_throw(client, settings: dict[str, Any], node: str = 'arena') -> dict[str, Any]:
    """Set the throw_* parameters of ``/<node>`` and call its ``~/throw`` service; returns
    the reply's throw (raises CliError with the arena's reason when it refuses)."""
    from std_srvs.srv import Trigger

    try:
        client.set_parameters(node, settings)
    except CliError as exc:
        if 'refused' not in str(exc):       # not running / no answer: keep its message and code
            raise
        raise CliError(f'the throw settings were refused: {exc}', EXIT_FAILED) from None
    result = client.call_service(Trigger, node, 'throw', Trigger.Request())
    if not result.success:
        raise CliError(f'/{node}/throw: {result.message}', EXIT_FAILED)
    return json.loads(result.message)


class OutcomeWatcher:
    """Collects the arena's catch / ball_landed events of one ball after a time."""

    def __init__(self, client) -> None:
        from fma_msgs_py import topics
        from fma_msgs_py.conversions import msg_to_events

        self.events: list = []
        self._to_events = msg_to_events
        client.node.create_subscription(
            topics.message_class(topics.EVENTS.msg_type), topics.EVENTS.pattern,
            lambda msg: self.events.extend(self._to_events(msg)),
            topics.qos_profile(topics.EVENTS.qos))

    def outcome(self, ball: str, since: float):
        for e in self.events:
            if (e.source == 'arena' and e.kind in OUTCOMES and e.values.get('ball') == ball
                    and e.stamp >= since - 1e-6):
                return e
        return None


def run(args: argparse.Namespace) -> int:
    settings = throw_settings(args.vehicle, args.ball, args.position, args.velocity, args.seed)
    from fma_sim.cli.param_client import GraphClient   # rclpy only when really throwing

    with GraphClient('fma_throw', service_timeout=args.timeout) as client:
        watcher = OutcomeWatcher(client) if args.wait > 0 else None
        client.wait_for_clock(timeout=1.0)
        thrown = request_throw(client, settings)
        print(json.dumps(thrown), flush=True)
        if watcher is None:
            return 0
        end_sim = thrown['time'] + args.wait
        end_wall = time.monotonic() + 10 * args.wait + 10
        while time.monotonic() < end_wall and client.now() < end_sim:
            client.spin_for(0.02)
            event = watcher.outcome(thrown['ball'], thrown['time'])
            if event is not None:
                print(f'{event.kind}: {event.message} (t = {event.stamp:.3f} s, '
                      f'{json.dumps(event.values)})', flush=True)
                return 0
        print(f'no catch or landing of {thrown["ball"]} within {args.wait:g} s', flush=True)
        return EXIT_FAILED
