"""ROS parameters of a launch file's nodes without ROS: what each node would read.

For each node: the ``/**`` and ``<node>`` sections of its params files in order (later files
win), then its ``-p <node>:<name>:=<value>`` launch arguments (YAML values), like rcl does.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from fma_msgs_py.config import load_yaml


def _sections(data: Any, node: str) -> list[dict]:
    if not isinstance(data, dict):
        return []
    out = []
    for key in ('/**', node, f'/{node}'):
        value = data.get(key)
        if isinstance(value, dict) and isinstance(value.get('ros__parameters'), dict):
            out.append(value['ros__parameters'])
    return out


def _argument_overrides(args: tuple[str, ...], node: str) -> dict:
    out = {}
    for a, b in zip(args, args[1:]):
        if a != '-p':
            continue
        target, sep, value = b.partition(':=')
        owner, colon, name = target.rpartition(':')
        if sep and (not colon or owner == node):
            out[name] = yaml.safe_load(value)
    return out


def launch_parameters(launch_file: str | Path) -> dict[str, dict]:
    """``{node label: {parameter: value}}`` of every node of ``launch_file``."""
    from fma_sim.cli.launch_file import load_launch_file
    config = load_launch_file(launch_file)
    out: dict[str, dict] = {}
    for spec in config.nodes:
        params: dict = {}
        for path in spec.params:
            for section in _sections(load_yaml(path), spec.label):
                params.update(section)
        params.update(_argument_overrides(spec.args, spec.label))
        out[spec.label] = params
    return out


@dataclass(frozen=True)
class LoopRates:
    """The rates (Hz) an in-process loop runs its parts at, as the graph's nodes would."""

    mocap: float           # mocap: captures (rate_hz)
    controller: float      # controller: commands (rate_hz)
    truth: float           # arena: truth and rotor loads (truth_rate_hz)
    data: float            # radio: the data channel to the vehicle (data_rate_hz)
    ranging: float         # uwb: range exchanges (rate_hz)


@functools.lru_cache(maxsize=16)
def _rates(launch_file: str) -> LoopRates:
    p = launch_parameters(launch_file)
    get = lambda node, name, default: float(p.get(node, {}).get(name, default))
    return LoopRates(mocap=get('mocap', 'rate_hz', 200.0),
                     controller=get('controller', 'rate_hz', 50.0),
                     truth=get('arena', 'truth_rate_hz', 200.0),
                     data=get('radio', 'data_rate_hz', 10.0),
                     ranging=get('uwb', 'rate_hz', 200.0))


def loop_rates(launch_file: str | Path) -> LoopRates:
    """The :class:`LoopRates` of the nodes of ``launch_file`` (defaults: the nodes' own)."""
    return _rates(str(Path(launch_file).resolve()))
