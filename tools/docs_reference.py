"""The generated reference pages of the docs site: nodes, topics, CLI (``mkdocs build`` runs it).

Nothing here is written by hand, so the pages cannot drift from the code:

* nodes: every node executable of the fma packages (their console-script entry points) is
  constructed in this process with its defaults; the page lists what it really declared
  (parameters with default, description, range, read-only) and created (publishers,
  subscriptions, services), for the default vehicle ``cf1``;
* topics: :data:`fma_msgs_py.topics.ALL_TOPICS` with the QoS that :func:`qos_profile` builds;
* CLI: the ``--help`` of every ``fma`` subcommand from :func:`fma_sim.cli.main.build_parser`.

Usage: python tools/docs_reference.py nodes|topics|cli   (Markdown on stdout)
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import os
import re
import sys
import tempfile
from dataclasses import dataclass
from importlib.metadata import entry_points
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ('fma_sim', 'fma_estimator', 'fma_planner', 'fma_failsafe')
STANDARD_SERVICES = ('describe_parameters', 'get_parameter_types', 'get_parameters',
                     'get_type_description', 'list_parameters', 'set_parameters',
                     'set_parameters_atomically')
STANDARD_TOPICS = ('/parameter_events', '/rosout')


@dataclass
class NodeInfo:
    package: str
    executable: str
    summary: str
    name: str
    parameters: list[tuple[str, str, str, str]]      # name, default, description, notes
    publishers: list[tuple[str, str]]
    subscriptions: list[tuple[str, str]]
    services: list[str]
    helpers: list[str]                               # extra rclpy nodes of the process


def _node_entry_points() -> list[tuple[str, str, str]]:
    found = []
    for ep in entry_points(group='console_scripts'):
        package, _, rest = ep.value.partition('.')
        if package in PACKAGES and rest.startswith('nodes.'):
            found.append((package, ep.name, ep.module))
    return sorted(found)


def _value_text(value) -> str:
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)) or hasattr(value, 'tolist'):
        return '[' + ', '.join(_value_text(v) for v in list(value)) + ']'
    return repr(value)


def _range_text(descriptor) -> str:
    notes = []
    for r in list(descriptor.floating_point_range) + list(descriptor.integer_range):
        lo, hi = r.from_value, r.to_value
        if lo > -1e299 and lo > -2**62:
            notes.append(f'≥ {lo:g}')
        if hi < 1e299 and hi < 2**62:
            notes.append(f'≤ {hi:g}')
    if descriptor.read_only:
        notes.append('read-only')
    return ', '.join(notes)


def _endpoints(nodes, kind: str) -> list[tuple[str, str]]:
    out = set()
    for node in nodes:
        items = node.publishers if kind == 'pub' else node.subscriptions
        for e in items:
            if e.topic_name not in STANDARD_TOPICS:
                msg = e.msg_type
                out.add((e.topic_name, f'{msg.__module__.split(".")[0]}/{msg.__name__}'))
    return sorted(out)


def collect_nodes() -> list[NodeInfo]:
    """Construct every node with its defaults (from the repository root) and describe it."""
    import rclpy
    from rclpy.node import Node

    from fma_sim.cli.ament import summary_line

    os.chdir(ROOT)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'OFF'    # nothing is spun: stay off the network
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    tmp = Path(tempfile.mkdtemp(prefix='fma_docs_'))
    rclpy.init(args=['--ros-args', '--log-level', 'warn', '-p', 'viz:port:=0', '-p', f'recorder:output:={tmp}/bag',
                     '-p', f'replay:bag:={ROOT}/bags/takeoff_hover'])
    infos = []
    try:
        for package, exe, module_name in _node_entry_points():
            module = importlib.import_module(module_name)
            classes = [c for c in vars(module).values() if inspect.isclass(c)
                       and issubclass(c, Node) and c.__module__ == module.__name__]
            if len(classes) != 1:
                raise RuntimeError(f'{module_name}: expected one Node class, found {classes}')
            node = classes[0]()
            try:
                helpers = [v for v in vars(node).values() if isinstance(v, Node) and v is not node]
                names = sorted(node._parameters)
                params = []
                for name, d in zip(names, node.describe_parameters(names)):
                    value = node.get_parameter(name).value
                    params.append((name, _value_text(value), d.description, _range_text(d)))
                services = sorted({s.srv_name for s in node.services
                                   if s.srv_name.rsplit('/', 1)[-1] not in STANDARD_SERVICES})
                infos.append(NodeInfo(package, exe, summary_line(module_name),
                                      node.get_fully_qualified_name(), params,
                                      _endpoints([node], 'pub'),
                                      _endpoints([node] + helpers, 'sub'), services,
                                      [h.get_fully_qualified_name() for h in helpers]))
            finally:
                for h in [v for v in vars(node).values() if isinstance(v, Node) and v is not node]:
                    h.destroy_node()
                node.destroy_node()
    finally:
        rclpy.try_shutdown()
    return infos


def _cell(text: str) -> str:
    """A table cell: no pipes, newlines, HTML-looking ``<v>`` or Sphinx roles."""
    text = re.sub(r':(mod|class|func|meth|data|attr):', '', text).replace('``', '`')
    return text.replace('|', '\\|').replace('\n', ' ').replace('<', '&lt;')


def nodes_markdown() -> str:
    infos = collect_nodes()
    lines = ['# Nodes and parameters', '',
             '*Generated at build time by `tools/docs_reference.py`: every node is constructed '
             'with its defaults (vehicle `cf1`, the default world) and this page lists what it '
             'declared and created.* Parameter files in `config/params/` override the defaults '
             '(see [Running nodes](../running.md)); every parameter can be read and set with '
             '`ros2 param`.', '']
    lines += ['| package | executable | ROS node | what it does |', '|---|---|---|---|']
    for n in infos:
        extra = ''.join(f', `{h}`' for h in n.helpers)
        lines.append(f'| `{n.package}` | [`{n.executable}`](#{n.executable}) | `{n.name}`{extra} '
                     f'| {_cell(n.summary)} |')
    for n in infos:
        lines += ['', f'## {n.executable}', '',
                  f'`ros2 run {n.package} {n.executable}` — {_cell(n.summary)}', '']
        if n.helpers:
            lines += [f'The process also runs {", ".join(f"`{h}`" for h in n.helpers)}: a '
                      'second rclpy node that only holds the subscriptions below (never '
                      'spun; no parameters or services of its own).', '']
        for title, items in (('Publishes', n.publishers), ('Subscribes', n.subscriptions)):
            if items:
                lines.append(f'**{title}:** ' + ', '.join(f'`{t}` ({m})' for t, m in items))
                lines.append('')
        if n.services:
            lines += ['**Services:** ' + ', '.join(f'`{s}`' for s in n.services), '']
        lines += ['| parameter | default | description | range |', '|---|---|---|---|']
        for name, default, desc, notes in n.parameters:
            lines.append(f'| `{name}` | `{_cell(default)}` | {_cell(desc)} | {notes} |')
    return '\n'.join(lines) + '\n'


def topics_markdown() -> str:
    from fma_msgs_py import topics

    lines = ['# Topics and QoS', '',
             '*Generated from `fma_msgs_py.topics` (the single source of every topic name, '
             'type, rate and QoS) at build time.* `{vehicle}` is a vehicle name (`cf1`), '
             '`{body}` a vehicle or ball. Only standard message types are used.', '',
             '| topic | type | rate | QoS | what |', '|---|---|---|---|---|']
    for spec in topics.ALL_TOPICS:
        rate = f'{spec.rate_hz:g} Hz' if spec.rate_hz else 'on change'
        lines.append(f'| `{spec.pattern}` | {spec.msg_type.replace("/msg/", "/")} | {rate} | '
                     f'{spec.qos.value} | {_cell(spec.description)} |')
    lines += ['', '## QoS profiles', '', '| profile | reliability | durability | depth |',
              '|---|---|---|---|']
    for kind in topics.QosKind:
        q = topics.qos_profile(kind)
        lines.append(f'| {kind.value} | {q.reliability.name.lower()} | '
                     f'{q.durability.name.lower()} | {q.depth} |')
    doc = (topics.__doc__ or '').split('Conventions documented here once:', 1)
    if len(doc) == 2:
        lines += ['', '## Message conventions', '', doc[1].strip().replace('``', '`')
                  .replace(':class:', '').replace(':func:', '')]
    return '\n'.join(lines) + '\n'


def _subparsers(parser: argparse.ArgumentParser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            yield from action.choices.items()


def cli_markdown() -> str:
    from fma_sim.cli.main import build_parser

    os.environ['COLUMNS'] = '100'
    parser = build_parser()
    lines = ['# The fma command', '',
             '*Generated at build time from the `fma` argument parsers.* Every command prints '
             'the same with `--help`. Errors are one line (`error: ...`) with exit status 2.',
             '', '```text', parser.format_help().rstrip(), '```']
    for name, sub in _subparsers(parser):
        lines += ['', f'## fma {name}', '', '```text', sub.format_help().rstrip(), '```']
        for inner, subsub in _subparsers(sub):
            lines += ['', f'### fma {name} {inner}', '', '```text',
                      subsub.format_help().rstrip(), '```']
    return '\n'.join(lines) + '\n'


PAGES = {'nodes': nodes_markdown, 'topics': topics_markdown, 'cli': cli_markdown}

if __name__ == '__main__':
    if len(sys.argv) != 2 or sys.argv[1] not in PAGES:
        sys.exit(f'usage: {sys.argv[0]} {"|".join(PAGES)}')
    sys.stdout.write(PAGES[sys.argv[1]]())
