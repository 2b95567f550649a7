"""What a launch file describes, whatever its format (fma YAML or a ROS 2 launch file): the
node, recording and launch specs, the name patterns they are checked with, and the validation
of the ROS parameter files they name. A leaf: :mod:`fma_sim.cli.launch_file` and
:mod:`fma_sim.cli.ros_launch_file` both build on it."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from fma_msgs_py.config import ConfigError, load_yaml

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
    own_process: bool = False                # composed: a process of its own all the same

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
    own_process: bool = False                # composed: keep the recorder out of the root process

    def node(self, params: tuple[Path, ...] = ()) -> NodeSpec:
        """The recorder child: launch-wide params, then node-specific ``-p`` overrides."""
        args: list[str] = []
        if self.output:
            args += ['-p', f'{RECORDER_NAME}:output:={self.output}']
        if self.topics:
            args += ['-p', f'{RECORDER_NAME}:topics:=[{",".join(self.topics)}]']
        if self.exclude:
            args += ['-p', f'{RECORDER_NAME}:exclude:={yaml_quote(self.exclude)}']
        return NodeSpec('fma_sim', 'recorder', RECORDER_NAME, params, tuple(args))


def yaml_quote(text: str) -> str:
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
            check_parameter_values(value, origin, here)
            continue
        if not isinstance(key, str) or not re.match(r'^(/?\*\*|/?[A-Za-z_*][A-Za-z0-9_*/]*)$', key):
            raise ConfigError(f'{origin}: {here}: {key!r} is not a node name, namespace or /**')
        if not isinstance(value, dict) or not value:
            raise ConfigError(f'{origin}: {here}: expected {{ros__parameters: mapping}}, '
                              f'got {value!r}')
        _check_node_level(value, origin, here)


def check_parameter_values(params: dict, origin: str, where: str) -> None:
    scalar = (bool, int, float, str)
    for key, value in params.items():
        here = f'{where}.{key}'
        if isinstance(value, dict):
            if not value:
                raise ConfigError(f'{origin}: {here}: empty mapping (no parameter value)')
            check_parameter_values(value, origin, here)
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
