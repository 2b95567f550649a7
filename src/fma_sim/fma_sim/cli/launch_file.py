"""Launch files of ``fma launch`` and the ROS parameter files they name: schema and validation.

Everything is checked before any process starts; each problem is a ``ConfigError`` naming
the file and the key, e.g. ``config/launch/x.yaml: nodes[2].package: missing (required)``.

Schema::

    params: [../params/sim.yaml]        # given to every node, relative to the launch file
    nodes:
      - {package: fma_sim, executable: arena}
      - {package: fma_planner, executable: controller, name: controller,
         params: [...], args: ['-p', 'vehicle:=cf1']}
    world: ../worlds/fleet4.yaml        # optional: vehicles of per_vehicle, $(world)
    vehicles: [cf1, cf3]                # optional: only these of the world get per_vehicle nodes
    per_vehicle:                        # optional: started once per vehicle in /<vehicle>
      - {package: fma_planner, executable: controller}
    record: {output: out/demo, topics: all, exclude: '', own_process: false}  # optional
    stop_on_event: mission/done         # optional, a status name on /fma/events
    timeout: 120                        # optional, wall seconds before giving up
    ready_timeout: 30                   # optional, wall seconds for each "<name> ready"
    compose: false                      # optional: the nodes of each namespace in one process
    lockstep: false                     # optional: lockstep sim time (docs/lockstep.md)

A node entry may also give ``namespace: cf2`` (the node runs as ``/cf2/<name>``) and
``own_process: true`` (composed, it keeps a process of its own; composed, the recorder joins
the root nodes' process unless ``record: {own_process: true}``); the
``per_vehicle`` expansion and ``$(...)`` substitutions are in :mod:`fma_sim.cli.launch_vehicles`.
"""
from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path
from typing import Any

from fma_msgs_py.config import ConfigError, Section, load_yaml
from fma_sim.cli import launch_vehicles
from fma_sim.cli.launch_spec import (EVENT_RE, NAMESPACE_RE, PACKAGE_RE, RECORDER_NAME,  # noqa: F401
                                     ROS_NAME_RE, LaunchConfig, NodeSpec, RecordSpec,
                                     check_parameter_values, validate_params_file)

def _optional_string(s: Section, key: str) -> str | None:
    if s.data.get(key) is None:
        s._used.add(key)
        return None
    return s.string(key)


def _string_list(s: Section, key: str) -> list[str]:
    value = s._get(key, [])
    if value is None:
        return []
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise s.error(key, f'must be a list of strings, got {value!r}')
    return value


def _param_paths(s: Section, key: str, base: Path) -> list[Path]:
    out = []
    for i, text in enumerate(_string_list(s, key)):
        path = (base / text).resolve() if not Path(text).is_absolute() else Path(text)
        if not path.is_file():
            raise s.error(f'{key}[{i}]', f'params file {text!r} not found (looked at {path})')
        out.append(path)
    return out


def _node_entry(n: Section, base: Path, common: list[Path], namespace_key: bool = True
                ) -> NodeSpec:
    package = n.string('package', pattern=PACKAGE_RE)
    executable = n.string('executable')
    if not executable or '/' in executable:
        raise n.error('executable', f'{executable!r} is not an executable name')
    name = _optional_string(n, 'name')
    if name is not None and not ROS_NAME_RE.match(name):
        raise n.error('name', f'{name!r} is not a valid ROS node name')
    namespace = _optional_string(n, 'namespace') if namespace_key else None
    if namespace is not None:
        if not NAMESPACE_RE.match(namespace):
            raise n.error('namespace', f'{namespace!r} is not a valid ROS namespace')
        namespace = '/' + namespace.strip('/')
    own = _param_paths(n, 'params', base)
    args = _string_list(n, 'args')
    parameters = n._get('parameters', {}) or {}
    if not isinstance(parameters, dict) or not all(isinstance(k, str) for k in parameters):
        raise n.error('parameters', f'must be a mapping of parameter names to values, '
                      f'got {parameters!r}')
    check_parameter_values(parameters, n.origin, f'{n.path}.parameters' if n.path else 'parameters')
    own_process = n.boolean('own_process', False)
    n.done()
    return NodeSpec(package, executable, name, tuple(common + own), tuple(args), namespace,
                    tuple(parameters.items()), own_process)


def _substituted(spec: NodeSpec, values: dict[str, str], where: str,
                 fleet: list[str]) -> NodeSpec:
    """``$(...)`` replaced in the args and in the string (array) values of ``parameters``;
    a parameter whose whole value is ``$(vehicles)`` becomes the list of vehicle names."""
    def value(v: Any, key: str) -> Any:
        if isinstance(v, str) and v.strip() == '$(vehicles)' and fleet:
            return list(fleet)
        if isinstance(v, str):
            return launch_vehicles.substitute([v], values, f'{where}.parameters.{key}')[0]
        if isinstance(v, list):
            return [value(x, key) for x in v]
        return v

    return replace(spec, args=launch_vehicles.substitute(spec.args, values, where),
                   parameters=tuple((k, value(v, k)) for k, v in spec.parameters))


def load_launch_file(path: str | Path, world: str | Path | None = None,
                     vehicles: list[str] | None = None,
                     arguments: dict[str, str] | None = None) -> LaunchConfig:
    """Parse and validate a launch file and every params file it names.

    ``world`` (relative to the working directory) replaces the file's ``world:``;
    ``vehicles`` replaces the world's vehicle list for the ``per_vehicle`` nodes.
    A ROS 2 YAML launch file (root key ``launch:``) is read by
    :mod:`fma_sim.cli.ros_launch_file` with ``arguments`` (``name:=value``); there
    ``world`` and ``vehicles`` are the launch arguments of those names.
    """
    path = Path(path)
    origin = str(path)
    data = load_yaml(path)
    from fma_sim.cli.ros_launch_file import is_ros_launch_data, load_ros_launch_file
    if is_ros_launch_data(data):
        arguments = dict(arguments or {})
        if world is not None:
            arguments['world'] = str(Path(world).resolve())
        if vehicles:
            arguments['vehicles'] = ','.join(vehicles)
        return load_ros_launch_file(path, arguments)
    if arguments:
        raise ConfigError(f'{origin}: launch arguments ({", ".join(arguments)}) need a ROS '
                          f'launch file (*.launch.yaml, root key launch:)')
    s = Section(data, origin)
    base = path.resolve().parent
    common = _param_paths(s, 'params', base)
    nodes = [_node_entry(n, base, common) for n in s.sections('nodes')]
    world_text = _optional_string(s, 'world')
    if world is not None:
        world_path: Path | None = Path(world).resolve()
        if not world_path.is_file():
            raise ConfigError(f'--world: no such world file {world}')
    elif world_text is not None:
        world_path = (base / world_text).resolve()
        if not world_path.is_file():
            raise s.error('world', f'world file {world_text!r} not found (looked at '
                          f'{world_path})')
    else:
        world_path = None
    if vehicles is None and s.data.get('vehicles') is not None:
        vehicles = _string_list(s, 'vehicles')
    s._used.add('vehicles')
    templates = ([_node_entry(n, base, common, namespace_key=False)
                  for n in s.sections('per_vehicle')] if s.data.get('per_vehicle') else [])
    s._used.add('per_vehicle')
    fleet: list[str] = []
    if templates or vehicles:
        fleet = launch_vehicles.fleet(world_path, vehicles, origin)
    elif world_path is not None:
        fleet = launch_vehicles.world_vehicles(world_path)
    values = {'vehicles': launch_vehicles.ros_string_array(fleet)} if fleet else {}
    if world_path is not None:
        values['world'] = str(world_path)
    nodes = [_substituted(n, values, f'{origin}: nodes[{i}]', fleet)
             for i, n in enumerate(nodes)]
    for vehicle in fleet:
        for i, t in enumerate(templates):
            nodes.append(replace(_substituted(t, {**values, 'vehicle': vehicle},
                                              f'{origin}: per_vehicle[{i}]', fleet),
                                 namespace=f'/{vehicle}'))
    record = None
    if 'record' in s.data:
        record = _record(s.section('record'))
    stop_on_event = _optional_string(s, 'stop_on_event')
    if stop_on_event is not None and not EVENT_RE.match(stop_on_event):
        raise s.error('stop_on_event', f'{stop_on_event!r} is not an event name <source>/<kind>')
    timeout = s.positive('timeout', None) if s.data.get('timeout') is not None else None
    s._used.add('timeout')
    ready_timeout = s.positive('ready_timeout', 30.0)
    compose = s.data.get('compose', False)
    s._used.add('compose')
    if not isinstance(compose, bool):
        raise s.error('compose', f'must be true or false (a process per namespace), '
                                 f'got {compose!r}')
    lockstep = s.data.get('lockstep', False)
    s._used.add('lockstep')
    if not isinstance(lockstep, bool):
        raise s.error('lockstep', f'must be true or false (lockstep sim time), got {lockstep!r}')
    s.done()
    labels = [n.label for n in nodes] + ([RECORDER_NAME] if record else [])
    for i, label in enumerate(labels):
        if labels.index(label) != i:
            where = f'nodes[{i}]' if i < len(nodes) else 'record'
            raise ConfigError(f'{origin}: {where}: duplicate node name {label!r} '
                              f'(give each node a distinct name:)')
    config = LaunchConfig(path, tuple(nodes), tuple(common), record, stop_on_event, timeout,
                          ready_timeout, world=world_path, vehicles=tuple(fleet),
                          compose=compose, lockstep=lockstep)
    for p in sorted({p for n in nodes for p in n.params}):
        validate_params_file(p)
    return config


def _record(r: Section) -> RecordSpec:
    output = _optional_string(r, 'output')
    topics = r.data.get('topics', 'all')
    r._used.add('topics')
    if topics == 'all' or topics is None:
        topics = []
    elif not isinstance(topics, list) or not all(isinstance(t, str) and t.startswith('/')
                                                 for t in topics):
        raise r.error('topics', f"must be 'all' or a list of topic names (/...), got {topics!r}")
    exclude = r.string('exclude', '')
    try:
        re.compile(exclude)
    except re.error as exc:
        raise r.error('exclude', f'invalid regular expression {exclude!r}: {exc}') from None
    own_process = r.boolean('own_process', False)
    r.done()
    return RecordSpec(output, tuple(topics), exclude, own_process)
