"""``fma``: the command-line tool of fma (launch, nodes, demo, summary, ...).

Each subcommand is a module of :mod:`fma_sim.cli` with ``register(subparsers)``, which adds
its parser and sets ``func`` to a ``run(args) -> int``. Add new subcommands to SUBCOMMANDS.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path

from fma_msgs_py.config import ConfigError
from fma_sim.cli.errors import EXIT_USAGE, CliError

# loopback-only UDP + shared memory, fast discovery (docs/hardening.md, "Sockets")
LOOPBACK_PROFILE = Path(__file__).resolve().parents[4] / 'config' / 'fastdds_test_profile.xml'


def keep_dds_on_loopback(env: dict = os.environ) -> None:
    """With LOCALHOST discovery and no profile of the user's, every node ``fma`` starts uses
    the project's loopback profile (the DDS sockets then bind 127.0.0.1 only)."""
    if (env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '') == 'LOCALHOST'
            and 'FASTRTPS_DEFAULT_PROFILES_FILE' not in env
            and 'FASTDDS_DEFAULT_PROFILES_FILE' not in env and LOOPBACK_PROFILE.is_file()):
        env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(LOOPBACK_PROFILE)


# number options that are amounts of time or rates: finite and >= 0 (durations: each command
# checks its own range); every other float option must at least be finite
NON_NEGATIVE = ('timeout', 'wait', 'start_in', 'rate', 'rate_hz', 'clock_rate',
                'flush_period', 'max_bag_duration', 'wait_for_subscribers', 'start_offset',
                'probability', 'spacing')


def check_numbers(args: argparse.Namespace) -> None:
    """Refuse NaN, +-Inf and negative times in the options before any node is contacted."""
    import math
    for name, value in vars(args).items():
        values = value if isinstance(value, (list, tuple)) else [value]
        for v in values:
            if isinstance(v, float) and not math.isfinite(v):
                raise CliError(f'--{name.replace("_", "-")} must be a finite number, got {v}')
            if isinstance(v, (int, float)) and not isinstance(v, bool) and name in NON_NEGATIVE \
                    and v < 0:
                raise CliError(f'--{name.replace("_", "-")} must be >= 0, got {v:g}')


SUBCOMMANDS = ('launch', 'nodes', 'demo', 'summary', 'inject', 'record', 'replay', 'bag', 'scenario', 'experiment',
               'throw', 'campaign')


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='fma', description='fma: a ROS 2 simulation of the Flying Machine Arena. '
        "Run 'fma <command> --help' for the options of a command.")
    sub = parser.add_subparsers(title='commands', metavar='<command>')
    for name in SUBCOMMANDS:
        importlib.import_module(f'fma_sim.cli.{name}').register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not hasattr(args, 'func'):
        parser.print_help(sys.stderr)
        return EXIT_USAGE
    keep_dds_on_loopback()
    try:
        check_numbers(args)
        return int(args.func(args) or 0)
    except (CliError, ConfigError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        return getattr(exc, 'code', EXIT_USAGE)
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:
        return 0


if __name__ == '__main__':
    sys.exit(main())
