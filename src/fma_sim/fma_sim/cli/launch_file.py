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
    record: {output: out/demo, topics: all, exclude: ''}    # optional
    stop_on_event: mission/done         # optional, a status name on /fma/events
    timeout: 120                        # optional, wall seconds before giving up
    ready_timeout: 30                   # optional, wall seconds for each "<name> ready"
    compose: false                      # optional: the nodes of each namespace in one process
    lockstep: false                     # optional: lockstep sim time (docs/lockstep.md)

A node entry may also give ``namespace: cf2`` (the node runs as ``/cf2/<name>``); the
``per_vehicle`` expansion and ``$(...)`` substitutions are in :mod:`fma_sim.cli.launch_vehicles`.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from fma_msgs_py.config import ConfigError, Section, load_yaml
from fma_sim.cli import launch_vehicles

ROS_NAME_RE = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*$')
NAMESPACE_RE = re.compile(r'^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')
PACKAGE_RE = re.compile(r'^[a-z][a-z0-9_]*$')
EVENT_RE = re.compile(r'^[A-Za-z0-9_]+/[A-Za-z0-9_]+$')
RECORDER_NAME = 'recorder'


@dataclass(frozen=True)
class NodeSpec:
    """One node process of a launch file."""

    package: str
    executable: str
    name: str | None = None                  # remaps __node when given
    params: tuple[Path, ...] = ()            # launch-wide files first, then the node's own
    args: tuple[str, ...] = ()               # extra ROS arguments, after the params files
    namespace: str | None = None             # absolute ROS namespace ('/cf2'); None = '/'
    parameters: tuple[tuple[str, Any], ...] = ()   # values that win over every params file

    @property
    def parameter_key(self) -> str:
        """The params-file key that reaches exactly this node: ``/cf2/controller``."""
        return f'{self.namespace or ""}/{self.name or "*"}'

    def parameters_yaml(self) -> dict[str, Any]:
        """:attr:`parameters` as a params file (the launcher gives it after all others)."""
        return {self.parameter_key: {'ros__parameters': dict(self.parameters)}}

    @property
    def label(self) -> str:
        """Name used in the launcher's output prefix and reports: ``cf2/controller``."""
        base = self.name or self.executable
        return f'{self.namespace.strip("/")}/{base}' if self.namespace else base

    def command(self, path: str | Path, parameters_file: str | Path | None = None) -> list[str]:
        """The ROS command line; ``parameters_file`` holds :meth:`parameters_yaml` (the
        node-specific key of a file given last beats the other files and a plain ``-p``)."""
        cmd = [str(path), '--ros-args']
        for p in self.params:
            cmd += ['--params-file', str(p)]
        if parameters_file is not None:
            cmd += ['--params-file', str(parameters_file)]
        if self.name:
            cmd += ['-r', f'__node:={self.name}']
        if self.namespace:
            cmd += ['-r', f'__ns:={self.namespace}']
        return cmd + list(self.args)


@dataclass(frozen=True)
class RecordSpec:
    output: str | None = None                # None = out/bag-<timestamp> (the recorder's default)
    topics: tuple[str, ...] = ()             # empty = all
    exclude: str = ''

    def node(self, params: tuple[Path, ...] = ()) -> NodeSpec:
        """The recorder child: launch-wide params, then node-specific ``-p`` overrides."""
        args: list[str] = []
        if self.output:
            args += ['-p', f'{RECORDER_NAME}:output:={self.output}']
        if self.topics:
            args += ['-p', f'{RECORDER_NAME}:topics:=[{",".join(self.topics)}]']
        if self.exclude:
            args += ['-p', f'{RECORDER_NAME}:exclude:={_yaml_quote(self.exclude)}']
        return NodeSpec('fma_sim', 'recorder', RECORDER_NAME, params, tuple(args))


def _yaml_quote(text: str) -> str:
    return "'" + text.replace("'", "''") + "'"


@dataclass(frozen=True)
class LaunchConfig:
    path: Path
    nodes: tuple[NodeSpec, ...]
    params: tuple[Path, ...] = ()
    record: RecordSpec | None = None
    stop_on_event: str | None = None
    timeout: float | None = None
    ready_timeout: float = 30.0
    extra: dict[str, Any] = field(default_factory=dict)
    world: Path | None = None                # world: / --world (absolute)
    vehicles: tuple[str, ...] = ()           # the vehicles per_vehicle was expanded for
    compose: bool = False                    # compose: true / --compose: a process per namespace
    lockstep: bool = False                   # lockstep: true / --lockstep (docs/lockstep.md)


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
    _check_values(parameters, n.origin, f'{n.path}.parameters' if n.path else 'parameters')
    n.done()
    return NodeSpec(package, executable, name, tuple(common + own), tuple(args), namespace,
                    tuple(parameters.items()))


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
    r.done()
    return RecordSpec(output, tuple(topics), exclude)


# --- ROS parameter files ------------------------------------------------------------------
def validate_params_file(path: str | Path) -> dict[str, Any]:
    """Check a ROS parameter YAML file: ``<node or /**>: {ros__parameters: {...}}``.

    Namespaces may nest (``ns: {node: {ros__parameters: ...}}``). Values must be scalars,
    homogeneous lists of scalars, or mappings (nested parameter names).
    """
    path = Path(path)
    data = load_yaml(path)
    origin = str(path)
    if data is None:
        raise ConfigError(f'{origin}: empty parameter file')
    if not isinstance(data, dict) or not data:
        raise ConfigError(f'{origin}: top level: expected a mapping of node names to '
                          f'{{ros__parameters: ...}}, got {type(data).__name__}')
    _check_node_level(data, origin, '')
    return data


def _check_node_level(data: dict, origin: str, where: str) -> None:
    for key, value in data.items():
        here = f'{where}.{key}' if where else str(key)
        if key == 'ros__parameters':
            if where == '':
                raise ConfigError(f'{origin}: ros__parameters: must be under a node name '
                                  f'or /** (e.g. "/**: {{ros__parameters: ...}}")')
            if not isinstance(value, dict):
                raise ConfigError(f'{origin}: {here}: expected a mapping of parameters, '
                                  f'got {type(value).__name__}')
            _check_values(value, origin, here)
            continue
        if not isinstance(key, str) or not re.match(r'^(/?\*\*|/?[A-Za-z_*][A-Za-z0-9_*/]*)$', key):
            raise ConfigError(f'{origin}: {here}: {key!r} is not a node name, namespace or /**')
        if not isinstance(value, dict) or not value:
            raise ConfigError(f'{origin}: {here}: expected {{ros__parameters: mapping}}, '
                              f'got {value!r}')
        _check_node_level(value, origin, here)


def _check_values(params: dict, origin: str, where: str) -> None:
    scalar = (bool, int, float, str)
    for key, value in params.items():
        here = f'{where}.{key}'
        if isinstance(value, dict):
            if not value:
                raise ConfigError(f'{origin}: {here}: empty mapping (no parameter value)')
            _check_values(value, origin, here)
        elif isinstance(value, list):
            if not value:
                raise ConfigError(f'{origin}: {here}: empty list: ROS cannot infer its type '
                                  f'(leave the parameter out to use the default)')
            kinds = {_kind(v) for v in value}
            if None in kinds or len(kinds) > 1:
                raise ConfigError(f'{origin}: {here}: list items must all be booleans, '
                                  f'integers, floats or strings, got {value!r}')
        elif value is None:
            raise ConfigError(f'{origin}: {here}: no value')
        elif not isinstance(value, scalar):
            raise ConfigError(f'{origin}: {here}: unsupported value {value!r}')


def _kind(v: Any) -> str | None:
    if isinstance(v, bool):
        return 'bool'
    if isinstance(v, int):
        return 'int'
    if isinstance(v, float):
        return 'float'
    if isinstance(v, str):
        return 'str'
    return None
