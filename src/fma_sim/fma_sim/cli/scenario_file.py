"""Scenario files (pure Python): a launch file, timed events, a recording, metrics.

```yaml
description: cf1 hovers; mocap loses it for 0.5 s
launch: ../launch/hover.yaml          # relative to this file
world: ../worlds/fleet4.yaml          # optional: replaces world: of the launch file
vehicles: [cf4]                       # optional: only these get the launch file's per_vehicle nodes
duration: 12.0                        # sim seconds (from sim time 0) before the graph is stopped
timeout: 240                          # wall seconds before giving up (default 10 x duration + 60)
record: {topics: all, exclude: '^/(rosout|parameter_events)$'}   # output: --output or out/scenarios/
events:                               # 'at' = sim seconds; setpoint, fault, service, param, throw
  - {at: 0.5, setpoint: {vehicle: cf1, position: [0, 0, 1], yaw: 0}}
  - {at: 6.0, fault: mocap-dropout, vehicle: cf1, duration: 0.5}     # same faults as fma inject
  - {at: 9.0, service: {name: /controller/land, type: std_srvs/srv/Trigger}}
  - {at: 9.5, param: {node: radio, name: command_latency, value: 0.02}}
  - {at: 4.0, throw: {vehicle: cf1, seed: 3}}          # as fma throw (world with balls:)
  - {at: 7.0, throw: {vehicle: cf1, ball: ball1, position: [4, 0, 1.2], velocity: [-4, 0, 4]}}
metrics:                              # registered names (entry points fma.scenario_metrics)
  - {metric: hover_error, vehicle: cf1, from: 3.0, to: 6.0}
```
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fma_msgs_py.config import ConfigError
from fma_sim.cli import faults as fl

EVENT_KINDS = ('setpoint', 'fault', 'service', 'param', 'throw')
_FAULT_KEYS = {'vehicle', 'duration', 'probability', 'channel', 'props'}


@dataclass(frozen=True)
class ScenarioEvent:
    at: float
    kind: str
    spec: dict[str, Any]

    def label(self) -> str:
        if self.kind == 'fault':
            return f'fault {self.spec["fault"]}'
        if self.kind == 'setpoint':
            return f'setpoint {self.spec["vehicle"]} {self.spec["position"]}'
        if self.kind == 'service':
            return f'service {self.spec["name"]}'
        if self.kind == 'throw':
            return f'throw {self.spec.get("ball") or "ball"} at {self.spec["vehicle"]}'
        return f'param /{self.spec["node"]} {self.spec["name"]}'


@dataclass(frozen=True)
class Scenario:
    path: Path
    name: str
    description: str
    launch: Path
    duration: float
    timeout: float
    record_topics: tuple[str, ...]
    record_exclude: str
    events: tuple[ScenarioEvent, ...]
    metrics: tuple[dict[str, Any], ...] = field(default_factory=tuple)
    world: Path | None = None
    vehicles: tuple[str, ...] = ()


def _err(path: Path, where: str, text: str) -> ConfigError:
    return ConfigError(f'{path}: {where}: {text}')


def _number(path: Path, where: str, value: Any, minimum: float = 0.0) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise _err(path, where, f'must be a finite number, got {value!r}')
    if value < minimum:
        raise _err(path, where, f'must be >= {minimum:g}, got {value!r}')
    return float(value)


def _vehicles(value: Any) -> list[str]:
    if value is None:
        return []
    return list(value) if isinstance(value, (list, tuple)) else [value]


def _event(path: Path, i: int, raw: Any) -> ScenarioEvent:
    where = f'events[{i}]'
    if not isinstance(raw, dict) or 'at' not in raw:
        raise _err(path, where, "must be a mapping with 'at' (sim seconds) and one of "
                   f'{", ".join(EVENT_KINDS)}')
    at = _number(path, f'{where}.at', raw['at'])
    kinds = [k for k in EVENT_KINDS if k in raw]
    if len(kinds) != 1:
        raise _err(path, where, f'needs exactly one of {", ".join(EVENT_KINDS)}, got '
                   f'{sorted(k for k in raw if k != "at")}')
    kind = kinds[0]
    if kind == 'fault':
        name = raw['fault']
        if not isinstance(name, str) or name not in fl.FAULTS:
            raise _err(path, f'{where}.fault', f'unknown fault {name!r} (known: '
                       f'{", ".join(fl.FAULTS)})')
        extra = set(raw) - _FAULT_KEYS - {'at', 'fault'}
        if extra:
            raise _err(path, where, f'unknown key(s) {sorted(extra)} for a fault (use '
                       f'{", ".join(sorted(_FAULT_KEYS))})')
        spec = {k: raw[k] for k in raw if k != 'at'}
        spec['vehicle'] = _vehicles(raw.get('vehicle'))
        if 'duration' in raw:
            spec['duration'] = _number(path, f'{where}.duration', raw['duration'])
        if 'probability' in raw:
            p = _number(path, f'{where}.probability', raw['probability'])
            if p > 1:
                raise _err(path, f'{where}.probability', f'must be in [0, 1], got {p:g}')
        try:
            fl.check_arguments(name, spec['vehicle'], spec.get('probability'),
                               spec.get('channel', 'command'), spec.get('props'),
                               spec.get('duration'))
        except fl.FaultError as exc:
            raise _err(path, where, str(exc).replace('--', '')) from None
        return ScenarioEvent(at, kind, spec)
    spec = raw[kind]
    if not isinstance(spec, dict):
        raise _err(path, f'{where}.{kind}', 'must be a mapping')
    need = {'setpoint': ('vehicle', 'position'), 'service': ('name', 'type'),
            'param': ('node', 'name', 'value'), 'throw': ('vehicle',)}[kind]
    missing = [k for k in need if k not in spec]
    if missing:
        raise _err(path, f'{where}.{kind}', f'missing {", ".join(missing)}')
    if kind == 'setpoint':
        pos = spec['position']
        if not (isinstance(pos, list) and len(pos) == 3 and
                all(isinstance(x, (int, float)) and math.isfinite(x) for x in pos)):
            raise _err(path, f'{where}.setpoint.position', f'must be [x, y, z], got {pos!r}')
        spec = {**spec, 'yaw': _number(path, f'{where}.setpoint.yaw', spec.get('yaw', 0.0),
                                       minimum=-1e3)}
        if not isinstance(spec['vehicle'], str) or not spec['vehicle']:
            raise _err(path, f'{where}.setpoint.vehicle',
                       f'must be a vehicle name, got {spec["vehicle"]!r}')
    if kind == 'throw':
        _check_throw(path, f'{where}.throw', spec)
    if kind == 'service' and len(str(spec['type']).split('/')) != 3:
        raise _err(path, f'{where}.service.type', f"must be 'pkg/srv/Name', got {spec['type']!r}")
    return ScenarioEvent(at, kind, dict(spec))


def _check_throw(path: Path, where: str, spec: dict) -> None:
    """A throw event: vehicle, optional ball, and a seed or position + velocity."""
    extra = set(spec) - {'vehicle', 'ball', 'seed', 'position', 'velocity'}
    if extra:
        raise _err(path, where, f'unknown key(s) {sorted(extra)} (use vehicle, ball, seed or '
                   f'position + velocity)')
    for key in ('position', 'velocity'):
        v = spec.get(key)
        if v is not None and not (isinstance(v, list) and len(v) == 3 and all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                for x in v)):
            raise _err(path, f'{where}.{key}', f'must be [x, y, z], got {v!r}')
    if ('position' in spec) != ('velocity' in spec):
        raise _err(path, where, 'position and velocity go together (an explicit throw)')
    if not isinstance(spec['vehicle'], str):
        raise _err(path, f'{where}.vehicle', f'must be a vehicle name, got {spec["vehicle"]!r}')
    seed = spec.get('seed')
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise _err(path, f'{where}.seed', f'must be an integer >= 0, got {seed!r}')
    if seed is not None and 'position' in spec:
        raise _err(path, where, 'a seed is for a random throw; an explicit throw has none')


def load_scenario(path: str | Path) -> Scenario:
    """Read and check a scenario file (raises ConfigError naming file, key and value)."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f'{path}: no such scenario file')
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: not valid YAML: {exc}') from None
    if not isinstance(data, dict):
        raise ConfigError(f'{path}: must be a mapping (launch, duration, events, ...)')
    known = {'description', 'launch', 'duration', 'timeout', 'record', 'events', 'metrics',
             'world', 'vehicles'}
    extra = set(data) - known
    if extra:
        raise ConfigError(f'{path}: unknown key(s) {sorted(extra)} (known: {sorted(known)})')
    if 'launch' not in data or 'duration' not in data:
        raise ConfigError(f'{path}: needs launch (a launch file) and duration (sim seconds)')
    launch = (path.parent / str(data['launch'])).resolve()
    if not launch.is_file():
        raise _err(path, 'launch', f'no such launch file {launch}')
    duration = _number(path, 'duration', data['duration'], minimum=0.1)
    timeout = _number(path, 'timeout', data.get('timeout', 10 * duration + 60), minimum=1.0)
    record = data.get('record') or {}
    if not isinstance(record, dict):
        raise _err(path, 'record', 'must be a mapping {topics, exclude}')
    topics = record.get('topics', 'all')
    if topics not in ('all', None) and not (isinstance(topics, list) and
                                            all(isinstance(t, str) for t in topics)):
        raise _err(path, 'record.topics', f"must be 'all' or a list of topics, got {topics!r}")
    topics = () if topics in ('all', None) else tuple(topics)
    raw_events = data.get('events') or []
    if not isinstance(raw_events, list):
        raise _err(path, 'events', f'must be a list of events, got {raw_events!r}')
    events = tuple(sorted((_event(path, i, e) for i, e in enumerate(raw_events)),
                          key=lambda e: e.at))
    late = [e for e in events if e.at >= duration]
    if late:
        raise _err(path, 'events', f'event at {late[0].at:g} s is after the end '
                   f'(duration {duration:g} s)')
    metrics = data.get('metrics') or []
    if not isinstance(metrics, list):
        raise _err(path, 'metrics', f'must be a list of metrics, got {metrics!r}')
    for i, m in enumerate(metrics):
        if not isinstance(m, dict) or not isinstance(m.get('metric'), str):
            raise _err(path, f'metrics[{i}]', "must be a mapping with 'metric' (a name)")
    world = None
    if data.get('world') is not None:
        world = (path.parent / str(data['world'])).resolve()
        if not world.is_file():
            raise _err(path, 'world', f'no such world file {world}')
    vehicles = data.get('vehicles') or []
    if not isinstance(vehicles, list) or not all(isinstance(v, str) for v in vehicles):
        raise _err(path, 'vehicles', f'must be a list of vehicle names, got {vehicles!r}')
    return Scenario(path, path.stem, str(data.get('description', '')), launch, duration,
                    timeout, topics, str(record.get('exclude', '')), events, tuple(metrics),
                    world, tuple(vehicles))
