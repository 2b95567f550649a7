"""ROS 2 YAML launch files (``*.launch.yaml``) for ``fma launch``: the subset of the format that
the shipped files use, read into the same :class:`LaunchConfig` as the older ``fma launch`` YAML.

The same file runs with ``ros2 launch fma_sim hover.launch.yaml`` on a ROS 2 Jazzy install::

    launch:
      - arg: {name: viz, default: 'false', description: live Foxglove view}
      - arg: {name: fma_timeout, default: '180'}        # fma launch settings, see FMA_SETTINGS
      - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/sim.yaml}
      - group:
          children:
            - push-ros-namespace: {namespace: cf1}
            - node: {pkg: fma_planner, exec: controller, name: controller,
                     param: [{from: ...yaml}, {name: rate_hz, value: 50.0}],
                     remap: [{from: /cf1/cmd, to: /cf1/nominal/cmd}]}
      - include: {file: $(dirname)/other.launch.yaml, arg: [{name: viz, value: 'true'}]}
      - node: {pkg: fma_sim, exec: viz, name: viz, if: $(var viz)}

Tags: ``arg``, ``let``, ``group`` (scoped), ``include``, ``log``, ``node``,
``push-ros-namespace``, ``set_parameter``, ``set_parameters_from_file``, ``set_remap``;
substitutions ``$(var)``, ``$(find-pkg-share)``, ``$(env)``, ``$(dirname)``; ``if`` / ``unless``.
As in ``launch_ros``: global parameters and remaps apply to the nodes after them in their scope,
include arguments are not scoped, a ``name: value`` parameter of a named node is node-specific
(it wins over the parameter files). Anything else is refused with the file and the place.
"""
from __future__ import annotations

import difflib
import os
import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from fma_msgs_py.config import ConfigError, load_yaml
from fma_sim.cli import ament
from fma_sim.cli.launch_spec import (EVENT_RE, PACKAGE_RE, ROS_NAME_RE, LaunchConfig, NodeSpec,
                                     RecordSpec, validate_params_file)
from fma_sim.cli.ros_launch_tags import (CONDITIONS, DOCUMENTED_SUBENTITIES,
                                         DOCUMENTED_SUBSTITUTIONS, DOCUMENTED_TAGS,
                                         SUPPORTED_SUBENTITIES, SUPPORTED_SUBSTITUTIONS,
                                         SUPPORTED_TAGS)

#: launch arguments that configure ``fma launch`` itself (``ros2 launch`` just ignores them)
FMA_SETTINGS = {
    'fma_stop_on_event': 'stop when this event (<source>/<kind>) arrives on /fma/events',
    'fma_timeout': 'wall seconds before giving up (empty = none)',
    'fma_ready_timeout': 'wall seconds for every node\'s "ready" line (default 30)',
    'fma_record': 'record a bag into this directory (empty = no recording)',
}
SUBSTITUTION_RE = re.compile(r'\$\(([^()]*)\)')
ARG_RE = re.compile(r'^([A-Za-z_][A-Za-z0-9_]*):=(.*)$')
NAMESPACE_RE = re.compile(r'^/?([A-Za-z_][A-Za-z0-9_]*)(/[A-Za-z_][A-Za-z0-9_]*)*$')
MAX_INCLUDE_DEPTH = 8


def is_ros_launch_data(data: Any) -> bool:
    """A ROS YAML launch file has exactly one root key, ``launch``."""
    return isinstance(data, dict) and list(data) == ['launch']


def parse_launch_arguments(items: list[str]) -> dict[str, str]:
    """``['viz:=true', ...]`` as ``ros2 launch`` takes them; a malformed one is a ConfigError."""
    out = {}
    for item in items:
        m = ARG_RE.match(item)
        if not m:
            raise ConfigError(f'launch argument {item!r}: expected NAME:=VALUE')
        out[m.group(1)] = m.group(2)
    return out


def find_package_launch_file(package: str, name: str) -> Path:
    """``share/<package>/**/<name>`` in the ament prefixes, as ``ros2 launch PKG FILE`` finds it."""
    share = package_share(package, f'launch file {name!r}')
    files = [Path(d) / f for d, _, names in os.walk(share, followlinks=True) for f in names]
    found = sorted(p for p in files if p.name == name)
    if not found:
        known = sorted(p.name for p in files if p.name.endswith('.launch.yaml'))
        raise ConfigError(f'package {package} has no launch file {name!r} '
                          f'(it has: {", ".join(known) or "none"}; looked under {share})')
    return found[0]


def package_share(package: str, what: str) -> Path:
    prefixes = ament.prefixes()
    for prefix in prefixes:
        if (prefix / ament.MARKERS / package).exists():
            return prefix / 'share' / package
    known = ', '.join(p for p in ament.packages(prefixes) if p.startswith('fma_')) or 'none'
    raise ConfigError(f'{what}: unknown package {package!r} (fma packages: {known}; ament '
                      f'prefixes: {":".join(map(str, prefixes))})')


@dataclass
class _Scope:
    """What ``group`` scopes in launch_ros: configurations, namespace, global params, remaps."""

    configs: dict[str, str]
    namespace: str = ''
    global_params: list[Path | tuple[str, Any]] = field(default_factory=list)
    remaps: list[tuple[str, str]] = field(default_factory=list)

    def copy(self) -> _Scope:
        return _Scope(dict(self.configs), self.namespace, list(self.global_params),
                      list(self.remaps))


class _Reader:
    def __init__(self, arguments: dict[str, str]) -> None:
        self.arguments = arguments
        self.declared: dict[str, str] = {}          # arg name -> description
        self.nodes: list[tuple[str, NodeSpec]] = []  # (where, spec)
        self.top_params: list[Path] = []

    # --- walking ----------------------------------------------------------------------------
    def read_file(self, path: Path, scope: _Scope, depth: int = 0) -> None:
        if depth > MAX_INCLUDE_DEPTH:
            raise ConfigError(f'{path}: includes nested deeper than {MAX_INCLUDE_DEPTH} '
                              f'(an include cycle?)')
        data = load_yaml(path)
        if not is_ros_launch_data(data):
            raise ConfigError(f'{path}: not a ROS launch file (expected one root key launch:, '
                              f'got {sorted(data) if isinstance(data, dict) else type(data).__name__})')
        actions = data['launch']
        if not isinstance(actions, list):
            raise ConfigError(f'{path}: launch: expected a list of actions, got '
                              f'{type(actions).__name__}')
        self.actions(actions, path, 'launch', scope, depth)
        if depth == 0:
            self.top_params = [p for p in scope.global_params if isinstance(p, Path)]

    def actions(self, items: list, path: Path, where: str, scope: _Scope, depth: int) -> None:
        for i, item in enumerate(items):
            here = f'{where}[{i}]'
            if not isinstance(item, dict) or len(item) != 1:
                raise ConfigError(f'{path}: {here}: expected one action {{tag: {{...}}}}, '
                                  f'got {item!r}')
            tag, attrs = next(iter(item.items()))
            here = f'{here}.{tag}'
            check_tag(tag, attrs, path, here)
            if not self.condition(attrs, path, here, scope):
                continue
            getattr(self, 'do_' + tag.replace('-', '_'))(attrs, path, here, scope, depth)

    def condition(self, attrs: dict, path: Path, where: str, scope: _Scope) -> bool:
        result = True
        for key in CONDITIONS & set(attrs):
            text = self.text(attrs, key, path, where, scope).strip().lower()
            if text not in ('true', 'false', '1', '0'):
                raise ConfigError(f'{path}: {where}.{key}: {text!r} is not a condition '
                                  f'(true, false, 1 or 0)')
            value = text in ('true', '1')
            result = result and (value if key == 'if' else not value)
        return result

    # --- tags ------------------------------------------------------------------------------
    def do_arg(self, a: dict, path: Path, where: str, scope: _Scope, _depth: int) -> None:
        name = self.raw_string(a, 'name', path, where)
        if not ROS_NAME_RE.match(name):
            raise ConfigError(f'{path}: {where}.name: {name!r} is not an argument name')
        if name.startswith('fma_') and name not in FMA_SETTINGS:
            close = difflib.get_close_matches(name, FMA_SETTINGS, n=1)
            hint = f'did you mean {close[0]}? ' if close else ''
            raise ConfigError(f'{path}: {where}.name: unknown fma launch setting {name!r} '
                              f'({hint}known: {", ".join(FMA_SETTINGS)})')
        self.declared[name] = a.get('description', '') or ''
        if name in self.arguments:
            scope.configs[name] = self.arguments[name]
        elif name not in scope.configs:
            if 'default' not in a:
                raise ConfigError(f'{path}: {where}: argument {name!r} has no default: give '
                                  f'it on the command line as {name}:=VALUE')
            scope.configs[name] = self.text(a, 'default', path, where, scope)
        choices = [self.raw_string(c, 'value', path, f'{where}.choice')
                   for c in self.entities(a, 'arg', 'choice', path, where)]
        if choices and scope.configs[name] not in choices:
            raise ConfigError(f'{path}: {where}: argument {name}={scope.configs[name]!r} is not '
                              f'one of {", ".join(choices)}')

    def do_let(self, a: dict, path: Path, where: str, scope: _Scope, _depth: int) -> None:
        scope.configs[self.text(a, 'name', path, where, scope)] = \
            self.text(a, 'value', path, where, scope)

    def do_log(self, a: dict, path: Path, where: str, scope: _Scope, _depth: int) -> None:
        self.text(a, 'message', path, where, scope)     # checked; fma launch prints nothing

    def do_group(self, a: dict, path: Path, where: str, scope: _Scope, depth: int) -> None:
        scoped = a.get('scoped', True)
        if not isinstance(scoped, bool):
            raise ConfigError(f'{path}: {where}.scoped: must be true or false, got {scoped!r}')
        children = a.get('children')
        if not isinstance(children, list):
            raise ConfigError(f'{path}: {where}.children: expected a list of actions')
        inner = scope.copy() if scoped else scope
        self.actions(children, path, f'{where}.children', inner, depth)

    def do_include(self, a: dict, path: Path, where: str, scope: _Scope, depth: int) -> None:
        for e in self.entities(a, 'include', 'arg', path, where):
            scope.configs[self.text(e, 'name', path, f'{where}.arg', scope)] = \
                self.text(e, 'value', path, f'{where}.arg', scope)
        file = self.file(a, 'file', path, where, scope)
        self.read_file(file, scope, depth + 1)

    def do_push_ros_namespace(self, a: dict, path: Path, where: str, scope: _Scope,
                              _depth: int) -> None:
        scope.namespace = join_namespace(scope.namespace,
                                         self.namespace(a, path, where, scope))

    def do_set_parameter(self, a: dict, path: Path, where: str, scope: _Scope,
                         _depth: int) -> None:
        scope.global_params.append((self.text(a, 'name', path, where, scope),
                                    self.text(a, 'value', path, where, scope)))

    def do_set_parameters_from_file(self, a: dict, path: Path, where: str, scope: _Scope,
                                    _depth: int) -> None:
        scope.global_params.append(self.file(a, 'filename', path, where, scope))

    def do_set_remap(self, a: dict, path: Path, where: str, scope: _Scope, _depth: int) -> None:
        scope.remaps.append((self.text(a, 'from', path, where, scope),
                             self.text(a, 'to', path, where, scope)))

    def do_node(self, a: dict, path: Path, where: str, scope: _Scope, _depth: int) -> None:
        package = self.text(a, 'pkg', path, where, scope)
        if not PACKAGE_RE.match(package):
            raise ConfigError(f'{path}: {where}.pkg: {package!r} is not a package name')
        executable = self.text(a, 'exec', path, where, scope)
        if not executable or '/' in executable:
            raise ConfigError(f'{path}: {where}.exec: {executable!r} is not an executable name')
        name = self.text(a, 'name', path, where, scope) if 'name' in a else None
        if name is not None and not ROS_NAME_RE.match(name):
            raise ConfigError(f'{path}: {where}.name: {name!r} is not a valid ROS node name')
        namespace = scope.namespace
        if 'namespace' in a:
            namespace = join_namespace(namespace, self.namespace(a, path, where, scope))
        if 'output' in a and self.text(a, 'output', path, where, scope) not in (
                'screen', 'log', 'both'):
            raise ConfigError(f'{path}: {where}.output: expected screen, log or both')
        files: list[Path] = []
        rules: list[str] = []
        for p in scope.global_params:
            if isinstance(p, Path):
                files.append(p)
            else:
                rules += ['-p', f'{p[0]}:={format_value(p[1])}']
        own: list[tuple[str, Any]] = []   # node-specific (named node): wins over the files
        for e in self.entities(a, 'node', 'param', path, where):
            if 'from' in e:
                if 'name' in e or 'value' in e:
                    raise ConfigError(f'{path}: {where}.param: from and name/value are '
                                      f'mutually exclusive')
                files.append(self.file(e, 'from', path, f'{where}.param', scope))
                continue
            pname = self.text(e, 'name', path, f'{where}.param', scope)
            if 'value' not in e:
                raise ConfigError(f'{path}: {where}.param {pname!r}: missing value')
            value = self.value(e['value'], path, f'{where}.param {pname!r}', scope)
            if name:
                own.append((pname, yaml_value(value)))
            else:                          # launch_ros: under /** (loses to node sections)
                rules += ['-p', f'{pname}:={format_value(value)}']
        remaps = list(scope.remaps) + [
            (self.text(e, 'from', path, f'{where}.remap', scope),
             self.text(e, 'to', path, f'{where}.remap', scope))
            for e in self.entities(a, 'node', 'remap', path, where)]
        args = list(rules)
        for src, dst in remaps:
            args += ['-r', f'{src}:={dst}']
        if 'ros_args' in a:
            try:
                args += shlex.split(self.text(a, 'ros_args', path, where, scope))
            except ValueError as exc:
                raise ConfigError(f'{path}: {where}.ros_args: {exc}') from None
        spec = NodeSpec(package, executable, name, tuple(files), tuple(args), namespace or None,
                        tuple(own))
        self.nodes.append((f'{path}: {where}', (spec, spec.label)))

    # --- values ----------------------------------------------------------------------------
    def raw_string(self, a: dict, key: str, path: Path, where: str) -> str:
        if key not in a:
            raise ConfigError(f'{path}: {where}.{key}: missing (required)')
        value = a[key]
        if not isinstance(value, str):
            raise ConfigError(f'{path}: {where}.{key}: must be a string (quote it: '
                              f"'{format_value(value)}'), got {type(value).__name__}")
        return value

    def text(self, a: dict, key: str, path: Path, where: str, scope: _Scope) -> str:
        return self.substitute(self.raw_string(a, key, path, where), path, f'{where}.{key}',
                               scope)

    def value(self, value: Any, path: Path, where: str, scope: _Scope) -> Any:
        if isinstance(value, str):
            return self.substitute(value, path, where, scope)
        if isinstance(value, list):
            return [self.value(v, path, where, scope) for v in value]
        if isinstance(value, (bool, int, float)):
            return value
        raise ConfigError(f'{path}: {where}: unsupported value {value!r}')

    def file(self, a: dict, key: str, path: Path, where: str, scope: _Scope) -> Path:
        text = self.text(a, key, path, where, scope)
        file = Path(text) if Path(text).is_absolute() else (path.parent / text).resolve()
        if not file.is_file():
            raise ConfigError(f'{path}: {where}.{key}: file {text!r} not found')
        return file

    def namespace(self, a: dict, path: Path, where: str, scope: _Scope) -> str:
        ns = self.text(a, 'namespace', path, where, scope)
        if ns and not NAMESPACE_RE.match(ns):
            raise ConfigError(f'{path}: {where}.namespace: {ns!r} is not a ROS namespace')
        return ns

    def entities(self, a: dict, tag: str, key: str, path: Path, where: str) -> list[dict]:
        items = a.get(key, [])
        if not isinstance(items, list) or not all(isinstance(e, dict) for e in items):
            raise ConfigError(f'{path}: {where}.{key}: expected a list of mappings')
        allowed = SUPPORTED_SUBENTITIES[(tag, key)]
        for e in items:
            unknown = sorted(set(e) - allowed)
            if unknown:
                documented = DOCUMENTED_SUBENTITIES.get((tag, key), frozenset())
                why = 'not supported by fma launch' if unknown[0] in documented \
                    else 'unknown attribute'
                raise ConfigError(f'{path}: {where}.{key}.{unknown[0]}: {why} (allowed: '
                                  f'{", ".join(sorted(allowed))})')
        return items

    def substitute(self, text: str, path: Path, where: str, scope: _Scope) -> str:
        def one(m: re.Match) -> str:
            words = m.group(1).split()
            if not words:
                raise ConfigError(f'{path}: {where}: empty substitution $()')
            kind, rest = words[0], words[1:]
            if kind not in SUPPORTED_SUBSTITUTIONS:
                why = 'not supported by fma launch' if kind in DOCUMENTED_SUBSTITUTIONS \
                    else 'unknown substitution'
                raise ConfigError(f'{path}: {where}: $({kind} ...): {why} (supported: '
                                  f'{", ".join(sorted(SUPPORTED_SUBSTITUTIONS))})')
            if kind == 'dirname':
                return str(path.resolve().parent)
            if kind == 'find-pkg-share' and len(rest) == 1:
                return str(package_share(rest[0], f'{path}: {where}'))
            if kind == 'var' and len(rest) == 1:
                if rest[0] not in scope.configs:
                    raise ConfigError(f'{path}: {where}: $(var {rest[0]}): no such launch '
                                      f'argument (declared: {", ".join(scope.configs) or "none"})')
                return scope.configs[rest[0]]
            if kind == 'env' and len(rest) in (1, 2):
                if rest[0] in os.environ:
                    return os.environ[rest[0]]
                if len(rest) == 2:
                    return rest[1]
                raise ConfigError(f'{path}: {where}: $(env {rest[0]}): environment variable '
                                  f'not set (give a default: $(env {rest[0]} VALUE))')
            raise ConfigError(f'{path}: {where}: $({m.group(1)}): wrong number of arguments')

        out = SUBSTITUTION_RE.sub(one, text)
        if '$(' in out:
            raise ConfigError(f'{path}: {where}: unbalanced or nested substitution in {text!r}')
        return out


def check_tag(tag: Any, attrs: Any, path: Path, where: str) -> None:
    """A documented ROS tag that fma launch supports, with only known attributes."""
    if tag not in DOCUMENTED_TAGS:
        close = difflib.get_close_matches(str(tag), DOCUMENTED_TAGS, n=1)
        hint = f' (did you mean {close[0]}?)' if close else ''
        raise ConfigError(f'{path}: {where}: unknown launch tag {tag!r}{hint}')
    if tag not in SUPPORTED_TAGS:
        raise ConfigError(f'{path}: {where}: ROS launch tag {tag!r} is not supported by fma '
                          f'launch (supported: {", ".join(sorted(SUPPORTED_TAGS))})')
    if not isinstance(attrs, dict):
        raise ConfigError(f'{path}: {where}: expected a mapping of attributes, got {attrs!r}')
    allowed = SUPPORTED_TAGS[tag] | CONDITIONS
    for key in attrs:
        if key not in allowed:
            why = 'not supported by fma launch' if key in DOCUMENTED_TAGS[tag] \
                else 'unknown attribute'
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f'did you mean {close[0]}? ' if close and why != 'not supported by fma launch' \
                else ''
            raise ConfigError(f'{path}: {where}.{key}: {why} ({hint}allowed: '
                              f'{", ".join(sorted(allowed))})')


def join_namespace(outer: str, inner: str) -> str:
    """launch_ros: an absolute namespace replaces the pushed one, a relative one is appended."""
    if not inner:
        return outer
    if inner.startswith('/'):
        return inner.rstrip('/')
    return f'{outer.rstrip("/")}/{inner}'.rstrip('/') if outer else f'/{inner}'


def yaml_value(value: Any) -> Any:
    """A substituted string parameter value read as YAML, as launch_ros does ('8765' -> 8765)."""
    if isinstance(value, list):
        return [yaml_value(v) for v in value]
    if not isinstance(value, str):
        return value
    try:
        parsed = yaml.safe_load(value)
    except yaml.YAMLError:
        return value
    return parsed if isinstance(parsed, (bool, int, float, str, list)) else value


def format_value(value: Any) -> str:
    """A parameter value for ``-p name:=value`` (rcl reads it as YAML)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, list):
        return '[' + ','.join(format_value(v) for v in value) + ']'
    return str(value)


def _setting(configs: dict[str, str], name: str) -> str:
    return configs.get(name, '').strip()


def load_ros_launch_file(path: str | Path, arguments: dict[str, str] | None = None) -> LaunchConfig:
    """Read a ROS YAML launch file (and its includes, params files) into a launch plan."""
    path = Path(path)
    arguments = dict(arguments or {})
    reader = _Reader(arguments)
    scope = _Scope(configs={})
    reader.read_file(path, scope)
    unknown = sorted(set(arguments) - set(reader.declared))
    if unknown:
        raise ConfigError(f'{path}: unknown launch argument {unknown[0]!r} (declared: '
                          f'{", ".join(sorted(reader.declared)) or "none"})')
    labels: dict[str, str] = {}
    for where, (spec, label) in reader.nodes:
        if label in labels:
            raise ConfigError(f'{where}: duplicate node {label!r} (also at {labels[label]}; '
                              f'give each node a distinct name or namespace)')
        labels[label] = where
    configs = scope.configs
    origin = str(path)
    stop = _setting(configs, 'fma_stop_on_event') or None
    if stop is not None and not EVENT_RE.match(stop):
        raise ConfigError(f'{origin}: fma_stop_on_event: {stop!r} is not an event name '
                          f'<source>/<kind>')
    timeout = _seconds(configs, 'fma_timeout', origin)
    ready_timeout = _seconds(configs, 'fma_ready_timeout', origin) or 30.0
    output = _setting(configs, 'fma_record')
    record = RecordSpec(output=output) if output else None
    nodes = tuple(spec for _, (spec, _label) in reader.nodes)
    if record is not None and any(n.label == 'recorder' for n in nodes):
        raise ConfigError(f'{origin}: fma_record: the file already has a node named recorder')
    for p in sorted({p for n in nodes for p in n.params}):
        validate_params_file(p)
    return LaunchConfig(path, nodes, tuple(reader.top_params), record, stop, timeout,
                        ready_timeout, extra={'arguments': dict(configs)})


def _seconds(configs: dict[str, str], name: str, origin: str) -> float | None:
    text = _setting(configs, name)
    if not text:
        return None
    try:
        value = float(text)
    except ValueError:
        value = float('nan')
    if not value > 0:
        raise ConfigError(f'{origin}: {name}: must be a number of seconds > 0, got {text!r}')
    return value


def resolve_launch_command(first: Path, rest: list[str]) -> tuple[Path, dict[str, str]]:
    """``FILE [NAME:=VALUE ...]`` or ``PACKAGE FILE_NAME [NAME:=VALUE ...]`` (as ros2 launch)."""
    if rest and ':=' not in rest[0] and not first.is_file() and PACKAGE_RE.match(str(first)):
        return find_package_launch_file(str(first), rest[0]), parse_launch_arguments(rest[1:])
    return first, parse_launch_arguments(rest)
