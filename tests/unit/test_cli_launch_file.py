"""Launch-file and ROS params-file validation of `fma launch` (no process is started)."""
from __future__ import annotations

from pathlib import Path

import pytest

from fma_msgs_py.config import ConfigError
from fma_sim.cli.launch_file import load_launch_file, validate_params_file

GOOD_PARAMS = '/**:\n  ros__parameters:\n    use_sim_time: true\nrec:\n  ros__parameters:\n    x: [1, 2]\n'


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_valid_file_resolves_params_relative_to_the_launch_file(tmp_path):
    write(tmp_path, 'params/a.yaml', GOOD_PARAMS)
    write(tmp_path, 'params/b.yaml', 'ctl:\n  ros__parameters:\n    gain: 2.0\n')
    f = write(tmp_path, 'launch/x.yaml', """
params: [../params/a.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_planner, executable: controller, name: ctl, params: [../params/b.yaml],
     args: ['-p', 'vehicle:=cf1']}
record: {output: out/x, topics: [/clock], exclude: rosout}
stop_on_event: mission/done
timeout: 60
""")
    cfg = load_launch_file(f)
    assert [n.label for n in cfg.nodes] == ['arena', 'ctl']
    a, b = (tmp_path / 'params/a.yaml').resolve(), (tmp_path / 'params/b.yaml').resolve()
    assert cfg.nodes[0].params == (a,)
    assert cfg.nodes[1].params == (a, b)
    assert cfg.nodes[1].command('/bin/ctl') == [
        '/bin/ctl', '--ros-args', '--params-file', str(a), '--params-file', str(b),
        '-r', '__node:=ctl', '-p', 'vehicle:=cf1']
    assert cfg.stop_on_event == 'mission/done' and cfg.timeout == 60.0
    rec = cfg.record.node(cfg.params)
    assert rec.params == (a,) and rec.name == 'recorder'
    assert rec.args == ('-p', 'recorder:output:=out/x', '-p', 'recorder:topics:=[/clock]',
                        '-p', "recorder:exclude:='rosout'")


@pytest.mark.parametrize('body, message', [
    ('nodes:\n  - {package: fma_sim, executable: a}\n  - {package: fma_sim, executable: b}\n'
     '  - {executable: c}\n', 'x.yaml: nodes[2].package: missing (required)'),
    ('nodes: []\n', 'nodes: must be a non-empty list'),
    ('nodes:\n  - {package: fma_sim, executable: a, nmae: z}\n',
     "nodes[0].nmae: unknown key (did you mean 'name'?)"),
    ('nodes:\n  - {package: fma_sim, executable: a}\nstop_on_events: mission/done\n',
     "stop_on_events: unknown key (did you mean 'stop_on_event'?)"),
    ('nodes:\n  - {package: fma_sim, executable: a, name: \'bad name\'}\n',
     "nodes[0].name: 'bad name' is not a valid ROS node name"),
    ('nodes:\n  - {package: fma_sim, executable: a}\n  - {package: fma_sim, executable: a}\n',
     "nodes[1]: duplicate node name 'a'"),
    ('nodes:\n  - {package: fma_sim, executable: recorder}\nrecord: {}\n',
     "record: duplicate node name 'recorder'"),
    ('nodes:\n  - {package: fma_sim, executable: a, params: [nope.yaml]}\n',
     "nodes[0].params[0]: params file 'nope.yaml' not found"),
    ('nodes:\n  - {package: fma_sim, executable: a, args: -p}\n',
     'nodes[0].args: must be a list of strings'),
    ('nodes:\n  - {package: fma_sim, executable: a}\nrecord: {topics: clock}\n',
     "record.topics: must be 'all' or a list of topic names"),
    ('nodes:\n  - {package: fma_sim, executable: a}\nrecord: {exclude: "("}\n',
     'record.exclude: invalid regular expression'),
    ('nodes:\n  - {package: fma_sim, executable: a}\nstop_on_event: done\n',
     "stop_on_event: 'done' is not an event name"),
    ('nodes:\n  - {package: fma_sim, executable: a}\ntimeout: -3\n', 'timeout: must be > 0'),
    ('nodes:\n  - {package: fma_sim, executable: a\n', 'x.yaml:3:1: YAML syntax error'),
    ('- a\n- b\n', 'top level: expected a mapping'),
])
def test_launch_file_errors_name_the_key(tmp_path, body, message):
    f = write(tmp_path, 'x.yaml', body)
    with pytest.raises(ConfigError) as err:
        load_launch_file(f)
    assert message in str(err.value)
    assert str(f) in str(err.value)


def test_params_files_are_validated_before_anything_starts(tmp_path):
    write(tmp_path, 'bad.yaml', 'rec:\n  ros__parameters:\n    x: [1\n')
    f = write(tmp_path, 'x.yaml', 'params: [bad.yaml]\nnodes:\n'
                                 '  - {package: fma_sim, executable: a}\n')
    with pytest.raises(ConfigError, match=r'bad.yaml:4:1: YAML syntax error'):
        load_launch_file(f)


@pytest.mark.parametrize('body, message', [
    ('', 'empty parameter file'),
    ('[1, 2]\n', 'top level: expected a mapping'),
    ('ros__parameters:\n  x: 1\n', 'ros__parameters: must be under a node name or /**'),
    ('node:\n  ros__parameters: [1, 2]\n', 'node.ros__parameters: expected a mapping'),
    ('node: 3\n', 'node: expected {ros__parameters: mapping}'),
    ('node:\n  ros__parameters:\n    x: []\n', 'node.ros__parameters.x: empty list'),
    ('node:\n  ros__parameters:\n    x: [1, a]\n', 'node.ros__parameters.x: list items'),
    ('node:\n  ros__parameters:\n    x:\n', 'node.ros__parameters.x: no value'),
    ('node:\n  ros__parameters:\n    x: [{a: 1}]\n', 'list items must all be'),
    ('"bad key!":\n  ros__parameters:\n    x: 1\n', "'bad key!' is not a node name"),
    ('node:\n  ros__parameters:\n    x: 1\n  y: 2\n', 'node.y: expected {ros__parameters'),
])
def test_params_file_structure_errors(tmp_path, body, message):
    f = write(tmp_path, 'p.yaml', body)
    with pytest.raises(ConfigError) as err:
        validate_params_file(f)
    assert message in str(err.value) and str(f) in str(err.value)


def test_params_file_accepts_nested_namespaces_and_parameters(tmp_path):
    f = write(tmp_path, 'p.yaml', GOOD_PARAMS + 'ns:\n  ctl:\n    ros__parameters:\n'
                                  '      gains: {p: 1.0, d: [0.5, 0.25]}\n      name: x\n')
    assert set(validate_params_file(f)) == {'/**', 'rec', 'ns'}


def test_repository_launch_files_parse_when_their_params_exist(repo_root):
    for name in ('demo.yaml', 'hover.yaml'):
        path = repo_root / 'config' / 'launch' / name
        if not (repo_root / 'config' / 'params' / 'control.yaml').is_file():
            with pytest.raises(ConfigError, match='control.yaml'):
                load_launch_file(path)
            continue
        cfg = load_launch_file(path)
        assert {n.executable for n in cfg.nodes} >= {'arena', 'mocap', 'radio', 'controller'}
