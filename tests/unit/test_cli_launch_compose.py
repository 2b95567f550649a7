"""fma launch --compose: grouping by namespace and node-targeted ROS arguments."""
from __future__ import annotations

from pathlib import Path

import pytest

from fma_msgs_py.config import ConfigError
from fma_sim.cli.launch_compose import compose, recorder_joins, targeted_args
from fma_sim.cli.launch_file import NodeSpec, RecordSpec

SIM = Path('config/params/sim.yaml').resolve()
CONTROL = Path('config/params/control.yaml').resolve()


def _node(exe: str, pkg: str = 'fma_sim', ns: str | None = None, **kw) -> NodeSpec:
    return NodeSpec(pkg, exe, params=(SIM, CONTROL), namespace=ns, **kw)


def test_one_process_per_namespace_in_order() -> None:
    nodes = [_node('arena'), _node('mocap'), _node('radio'),
             _node('controller', 'fma_planner', '/cf1'), _node('mission', 'fma_planner', '/cf1'),
             _node('catcher', 'fma_planner', '/cf1'), _node('controller', 'fma_planner', '/cf2')]
    groups = compose(nodes)
    assert [(g.namespace, [n.executable for n in g.nodes]) for g in groups] == [
        (None, ['arena', 'mocap', 'radio']), ('/cf1', ['controller', 'mission']),
        ('/cf1', ['catcher']), ('/cf2', ['controller'])]          # planners: alone
    assert [g.name for g in groups] == ['root_nodes', 'cf1_nodes', 'cf1_catcher', 'cf2_nodes']
    assert groups[1].label == 'cf1/[controller+mission]'


def test_own_process_keeps_a_node_apart() -> None:
    nodes = [_node('arena', own_process=True), _node('mocap'), _node('radio')]
    groups = compose(nodes)
    assert [[n.executable for n in g.nodes] for g in groups] == [['arena'], ['mocap', 'radio']]
    assert [g.name for g in groups] == ['root_arena', 'root_nodes']
    assert groups[0].label == '[arena]'


def test_own_process_is_read_from_the_launch_file(tmp_path) -> None:
    from fma_sim.cli.launch_file import load_launch_file
    f = tmp_path / 'l.yaml'
    f.write_text('nodes:\n  - {package: fma_sim, executable: arena, own_process: true}\n'
                 '  - {package: fma_sim, executable: mocap}\n')
    nodes = load_launch_file(f).nodes
    assert [n.own_process for n in nodes] == [True, False]
    f.write_text('nodes:\n  - {package: fma_sim, executable: arena, own_process: maybe}\n')
    with pytest.raises(ConfigError, match='own_process'):
        load_launch_file(f)


def test_the_recorder_joins_the_root_process_first_unless_told_or_in_lockstep(tmp_path) -> None:
    from fma_sim.cli.launch_file import load_launch_file
    record = RecordSpec('out/x')
    assert recorder_joins(record, lockstep=False)
    assert not recorder_joins(record, lockstep=True)
    assert not recorder_joins(RecordSpec('out/x', own_process=True), lockstep=False)
    assert not recorder_joins(None, lockstep=False)
    nodes = [record.node((SIM,)), _node('arena'), _node('controller', 'fma_planner', '/cf1')]
    groups = compose(nodes)
    assert [[n.executable for n in g.nodes] for g in groups] == [['recorder', 'arena'],
                                                                  ['controller']]
    assert 'recorder:output:=out/x' in groups[0].command({})
    f = tmp_path / 'l.yaml'
    f.write_text('nodes:\n  - {package: fma_sim, executable: arena}\n'
                 'record: {output: out/y, own_process: true}\n')
    assert load_launch_file(f).record == RecordSpec('out/y', own_process=True)
    f.write_text('nodes:\n  - {package: fma_sim, executable: arena}\n'
                 'record: {own_process: 1}\n')
    with pytest.raises(ConfigError, match='record.own_process'):
        load_launch_file(f)


def test_node_arguments_are_aimed_at_their_node() -> None:
    spec = _node('controller', 'fma_planner', args=(
        '-p', 'max_tilt_deg:=60.0', '-p', 'controller:max_rate:=20.0', '-r', '/cf1/cmd:=/x',
        '--log-level', 'warn'))
    assert targeted_args(spec) == ['-p', 'controller:max_tilt_deg:=60.0', '-p',
                                   'controller:max_rate:=20.0', '-r', 'controller:/cf1/cmd:=/x',
                                   '--log-level', 'warn']


def test_command_line_of_a_vehicle_container() -> None:
    renamed = _node('controller', 'fma_planner', '/cf2', name='ctl', args=('-p', 'a:=1'))
    cmd = compose([renamed, _node('mission', 'fma_planner', '/cf2')])[0].command(
        {renamed.label: Path('/tmp/ctl.yaml')})
    i = cmd.index('--ros-args')
    assert cmd[1:i] == ['-m', 'fma_msgs_py.container', '--name', 'cf2_nodes',
                        'fma_planner/controller', 'fma_planner/mission']
    rest = cmd[i + 1:]
    assert rest[:6] == ['--params-file', str(SIM), '--params-file', str(CONTROL),
                        '--params-file', '/tmp/ctl.yaml']          # node parameters: last
    assert ['-r', '__ns:=/cf2'] == rest[6:8]
    assert ['-r', 'controller:__node:=ctl', '-p', 'ctl:a:=1'] == rest[8:]


def test_private_shared_parameters_and_duplicates_are_refused(tmp_path) -> None:
    private = tmp_path / 'private.yaml'
    private.write_text('/**:\n  ros__parameters:\n    vehicle: cf9\n')
    nodes = [_node('arena'), NodeSpec('fma_sim', 'mocap', params=(SIM, CONTROL, private))]
    with pytest.raises(ConfigError, match='private.yaml: its /\\*\\* parameters'):
        compose(nodes)
    with pytest.raises(ConfigError, match='several nodes named mocap'):
        compose([_node('mocap'), _node('mocap')])
