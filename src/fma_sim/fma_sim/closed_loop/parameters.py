"""ROS parameters of a launch file's nodes without ROS: what each node would read.

For each node: the ``/**`` and ``<node>`` sections of its params files in order (later files
win), then its ``-p <node>:<name>:=<value>`` launch arguments (YAML values), like rcl does.
"""
from __future__ import annotations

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
