"""``fma launch --compose``: the nodes of one namespace in one process (composition).

Every node stays the same rclpy node (name, namespace, parameters, topics, services); only its
process is shared with the other nodes of its namespace: the arena, mocap, radio and the other
root-namespace nodes in one process, each vehicle's ``/<vehicle>/...`` nodes in another. Inside
a process Fast DDS delivers messages without the shared-memory transport and ``/clock`` arrives
once per process instead of once per node process, which is what the graph saves (above all the
200 Hz truth and the commands between the arena, mocap and radio: the hover graph costs a
quarter less with the arena in the root process than beside it).

The planners and the viewer (:data:`ALONE`) and any node with ``own_process: true`` in the
launch file keep a process of their own. The arena shares its thread with the root nodes, so a
long callback of theirs delays its next tick; it makes up such delays (up to its ``catch_up_s``,
:mod:`fma_sim.core.pacing`). A graph whose root nodes take long callbacks gives the arena
``own_process: true``.

The recorder of ``--record`` / ``record:`` joins the root nodes' process too
(:func:`recorder_joins`), as rosbag2's recorder component does in a component container. It
comes first: it is built, and subscribes to what exists, before them, and closes after them.
The 200-800 Hz streams then reach it in-process instead of through shared memory (the demo
graph with its recorder: 0.45-0.47 cores instead of 0.53). It takes what has arrived every
10 ms (polled, no wake-up per message), which delays the arena's ticks by about a millisecond.
``record: {own_process: true}`` keeps it apart (a graph whose root thread is busy already, a
fleet of 16), and so does lockstep, where the graph runs many times faster than real time and
the recorder's work is better done on the other core.

Node-specific ROS arguments are rewritten with the node-name prefix rcl understands
(``-p x:=1`` of the controller becomes ``-p controller:x:=1``, ``-r /a:=/b`` becomes
``-r controller:/a:=/b``), so they reach only that node, as in a process of its own. A
parameters file given to one node only must not set ``/**`` parameters (they would reach the
other nodes of the process): that is refused with the file's name.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

from fma_msgs_py.config import ConfigError
from fma_sim.cli.launch_file import NodeSpec
from fma_sim.cli.launch_spec import RecordSpec

_NODE_RULE_FLAGS = ('-p', '--param', '-r', '--remap')
# nodes that keep a process of their own: the planners and the viewer compute for milliseconds
# per cycle (in a shared thread that would delay every other node's callbacks, the controller's
# command loop and the arena's physics among them)
ALONE = ('catcher', 'mpc', 'viz')


def alone(spec: NodeSpec) -> bool:
    """Whether a composed launch gives the node a process of its own."""
    return spec.own_process or spec.executable in ALONE


def recorder_joins(record: RecordSpec | None, lockstep: bool) -> bool:
    """Whether a composed launch runs its recorder in the root nodes' process."""
    return record is not None and not record.own_process and not lockstep


def node_name(spec: NodeSpec) -> str:
    """The node's ROS name: ``name:`` of the launch file, else its executable (fma's nodes
    are named after their executable)."""
    return spec.name or spec.executable


def _targeted(rule: str, name: str) -> str:
    """``x:=v`` -> ``name:x:=v``; a rule that already names a node stays as it is."""
    cut = rule.find(':=')
    if cut < 0 or ':' in rule[:cut]:
        return rule
    return f'{name}:{rule}'


def targeted_args(spec: NodeSpec) -> list[str]:
    """The node's own ROS arguments with every parameter and remap rule aimed at it."""
    out: list[str] = []
    args = list(spec.args)
    i = 0
    while i < len(args):
        a = args[i]
        if a in _NODE_RULE_FLAGS and i + 1 < len(args):
            out += [a, _targeted(args[i + 1], node_name(spec))]
            i += 2
            continue
        out.append(a)
        i += 1
    return out


@dataclass(frozen=True)
class ContainerSpec:
    """The nodes of one namespace, started as one process (``python -m fma_msgs_py.container``)."""

    namespace: str | None
    nodes: tuple[NodeSpec, ...]

    @property
    def name(self) -> str:
        """The container's ready name: ``cf2_nodes``, ``root_nodes`` (``root_arena`` for a
        node in a process of its own)."""
        base = (self.namespace or '/root').strip('/').replace('/', '_')
        if len(self.nodes) == 1 and alone(self.nodes[0]):
            return f'{base}_{node_name(self.nodes[0])}'
        return f'{base}_nodes'

    @property
    def label(self) -> str:
        names = '+'.join(node_name(n) for n in self.nodes)
        return f'{self.namespace.strip("/")}/[{names}]' if self.namespace else f'[{names}]'

    @property
    def what(self) -> str:
        return 'container ' + ' '.join(f'{n.package}/{n.executable}' for n in self.nodes)

    def command(self, parameters_files: dict[str, Path | None]) -> list[str]:
        """The container's command line; ``parameters_files`` maps a node label to the file
        holding its ``parameters:`` (they go last, as for a node of its own)."""
        files: list[str] = []
        for spec in self.nodes:
            for p in spec.params:
                if str(p) not in files:
                    files.append(str(p))
        cmd = [sys.executable, '-m', 'fma_msgs_py.container', '--name', self.name]
        cmd += [f'{n.package}/{n.executable}' for n in self.nodes]
        cmd += ['--ros-args']
        for f in files:
            cmd += ['--params-file', f]
        for spec in self.nodes:
            extra = parameters_files.get(spec.label)
            if extra is not None:
                cmd += ['--params-file', str(extra)]
        if self.namespace:
            cmd += ['-r', f'__ns:={self.namespace}']
        for spec in self.nodes:
            if spec.name and spec.name != spec.executable:
                cmd += ['-r', f'{spec.executable}:__node:={spec.name}']
            cmd += targeted_args(spec)
        return cmd


def _shared_params(spec: NodeSpec, everyone: set[Path]) -> None:
    """Refuse a file given to this node only that sets ``/**`` parameters (besides
    ``use_sim_time``, which every fma node gets anyway)."""
    for path in spec.params:
        if path in everyone:
            continue
        try:
            data = yaml.safe_load(Path(path).read_text()) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ConfigError(f'{path}: cannot read for composition: {exc}') from None
        for key, section in (data.items() if isinstance(data, dict) else ()):
            params = (section or {}).get('ros__parameters', {}) if isinstance(section, dict) \
                else {}
            if key in ('/**', '**') and set(params) - {'use_sim_time'}:
                raise ConfigError(f'{path}: its /** parameters are given to {spec.label} only; '
                                  f'composed, they would reach every node of the process '
                                  f'(give the file to every node, or key it by node name)')


def compose(nodes: tuple[NodeSpec, ...] | list[NodeSpec]) -> list[ContainerSpec]:
    """One :class:`ContainerSpec` per namespace, in the order the namespaces first appear; a
    node of :data:`ALONE` or with ``own_process`` gets one of its own."""
    nodes = list(nodes)
    if not nodes:
        return []
    everyone = set(nodes[0].params).intersection(*(set(n.params) for n in nodes))
    groups: dict[object, list[NodeSpec]] = {}
    for spec in nodes:
        _shared_params(spec, everyone)
        key = (spec.namespace, spec.label) if alone(spec) else spec.namespace
        groups.setdefault(key, []).append(spec)
    out = []
    for members in groups.values():
        namespace = members[0].namespace
        names = [node_name(n) for n in members]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ConfigError(f'cannot compose namespace {namespace or "/"}: several nodes '
                              f'named {", ".join(dup)}')
        out.append(ContainerSpec(namespace, tuple(members)))
    return out
