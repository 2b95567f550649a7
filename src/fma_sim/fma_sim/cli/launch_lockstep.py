"""``fma launch --lockstep``: the launch configuration of a lockstep graph (docs/lockstep.md).

Every node process gets ``FMA_LOCKSTEP=1`` in its environment (the recorder does not: it is
not part of the barrier, it reads reliable topics with deep queues and counts what it missed);
the arena gets ``lockstep: true``, the number of other processes to wait for, ``rate: 0`` (as
fast as the graph goes; ``--rate`` caps it), ``run_until`` (the ``--duration``: the run ends
at that exact sim time) and ``hold_on_event`` (the launch file's ``stop_on_event``).
"""
from __future__ import annotations

from dataclasses import replace
from typing import Any

from fma_msgs_py.lockstep_protocol import ENV
from fma_sim.cli.errors import CliError
from fma_sim.cli.launch_file import LaunchConfig

STALLED_EVENT = 'arena/lockstep_stalled'


def lockstep_config(config: LaunchConfig, processes: int, duration: float | None,
                    drop_stalled: bool, rate: float | None) -> LaunchConfig:
    """``config`` with the arena's lockstep parameters; ``processes`` = node processes in all."""
    arenas = [i for i, n in enumerate(config.nodes)
              if (n.package, n.executable) == ('fma_sim', 'arena')]
    if len(arenas) != 1:
        raise CliError(f'--lockstep needs exactly one arena in the graph '
                       f'({config.path} has {len(arenas)})')
    values: dict[str, Any] = {'lockstep': True, 'lockstep_members': processes - 1,
                              'rate': float(rate) if rate is not None else 0.0,
                              'lockstep_drop_stalled': drop_stalled}
    if duration is not None:
        values['run_until'] = float(duration)
    if config.stop_on_event:
        values['hold_on_event'] = config.stop_on_event
    nodes = list(config.nodes)
    arena = nodes[arenas[0]]
    nodes[arenas[0]] = replace(arena, parameters=tuple(
        (k, v) for k, v in arena.parameters if k not in values) + tuple(values.items()))
    return replace(config, nodes=tuple(nodes), lockstep=True)


def member_env(environ: dict[str, str]) -> dict[str, str]:
    return {**environ, ENV: '1'}
