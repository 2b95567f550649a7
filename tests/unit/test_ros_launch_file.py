"""ROS 2 YAML launch files: the shipped ones use only what launch/launch_ros document, and
``fma launch`` reads them (and bad ones) into the same plan as its older format."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from fma_msgs_py.config import ConfigError
from fma_sim.cli.launch_file import load_launch_file
from fma_sim.cli.ros_launch_file import (find_package_launch_file, join_namespace,
                                         load_ros_launch_file, parse_launch_arguments)
from fma_sim.cli.ros_launch_tags import (CONDITIONS, DOCUMENTED_SUBENTITIES,
                                         DOCUMENTED_SUBSTITUTIONS, DOCUMENTED_TAGS)

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / 'src/fma_sim/launch').glob('*.launch.yaml'))
# attributes launch_yaml reads with a type other than str (everything else must be a string)
NON_STRING = {('group', 'scoped'), ('group', 'children'), ('node', 'param'), ('node', 'remap'),
              ('include', 'arg'), ('arg', 'choice'), ('param', 'value')}
PARAMS = '/**:\n  ros__parameters:\n    use_sim_time: true\n'


def documented_problems(actions: list, where: str = 'launch') -> list[str]:
    """Everything in a launch tree that the Jazzy YAML frontends would not accept."""
    problems = []
    for i, item in enumerate(actions):
        here = f'{where}[{i}]'
        if not isinstance(item, dict) or len(item) != 1:
            problems.append(f'{here}: not a single-key action')
            continue
        (tag, attrs), = item.items()
        if tag not in DOCUMENTED_TAGS:
            problems.append(f'{here}: undocumented tag {tag}')
            continue
        for key, value in attrs.items():
            if key not in DOCUMENTED_TAGS[tag] | CONDITIONS:
                problems.append(f'{here}.{tag}: undocumented attribute {key}')
            if (tag, key) not in NON_STRING and not isinstance(value, str):
                problems.append(f'{here}.{tag}.{key}: {value!r} is not a string')
            if (tag, key) in DOCUMENTED_SUBENTITIES:
                for e in value:
                    extra = set(e) - DOCUMENTED_SUBENTITIES[(tag, key)]
                    if extra:
                        problems.append(f'{here}.{tag}.{key}: undocumented {sorted(extra)}')
            for text in _strings(value):
                for kind in re.findall(r'\$\(([^\s)]+)', text):
                    if kind not in DOCUMENTED_SUBSTITUTIONS:
                        problems.append(f'{here}.{tag}.{key}: undocumented $({kind})')
        if tag == 'group':
            problems += documented_problems(attrs['children'], f'{here}.group.children')
    return problems


def _strings(value) -> list[str]:
    if isinstance(value, str):
        return [value]
    if isinstance(value, list):
        return [s for v in value for s in _strings(v)]
    if isinstance(value, dict):
        return [s for v in value.values() for s in _strings(v)]
    return []


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_shipped_files_exist_and_are_installed_by_setup_py():
    assert {p.name for p in SHIPPED} >= {'hover.launch.yaml', 'demo.launch.yaml',
                                         'relaxed_hover.launch.yaml', 'catch.launch.yaml',
                                         'uwb_hover.launch.yaml', 'fleet4.launch.yaml'}
    setup = (ROOT / 'src/fma_sim/setup.py').read_text()
    assert "glob('launch/*.launch.yaml')" in setup and "'share/' + package_name + '/launch'" in setup


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: p.name)
def test_shipped_file_uses_only_documented_launch_ros_yaml(path):
    data = yaml.safe_load(path.read_text())
    assert list(data) == ['launch']
    assert documented_problems(data['launch']) == []


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: p.name)
def test_shipped_file_reads_with_defaults_and_with_viz(path):
    if path.name == 'vehicle.launch.yaml':             # included per vehicle, needs vehicle:=
        with pytest.raises(ConfigError, match="argument 'vehicle' has no default"):
            load_launch_file(path)
        config = load_launch_file(path, arguments={'vehicle': 'cf2'})
        assert {n.label for n in config.nodes} == {'cf2/mocap_estimator', 'cf2/controller',
                                                  'cf2/mission'}
        return
    config = load_launch_file(path)
    assert config.nodes and all(n.params for n in config.nodes)
    for node in config.nodes:
        assert node.name == node.executable          # every node named: params are node-specific
    declared = yaml.safe_dump(yaml.safe_load(path.read_text()))
    if 'name: viz' in declared:
        with_viz = load_launch_file(path, arguments={'viz': 'true'})
        assert [n.label for n in with_viz.nodes] == [n.label for n in config.nodes] + ['viz']


@pytest.mark.parametrize('name, old', [('hover', 'hover'), ('demo', 'demo'),
                                       ('relaxed_hover', 'relaxed_hover'), ('catch', 'catch'),
                                       ('uwb_hover', 'uwb_hover'), ('fleet4', 'fleet')])
def test_ros_file_plans_the_graph_of_the_older_fma_file(name, old):
    new = load_launch_file(ROOT / f'src/fma_sim/launch/{name}.launch.yaml')
    older = load_launch_file(ROOT / f'config/launch/{old}.yaml')
    assert [(n.package, n.executable, n.namespace) for n in new.nodes] == \
        [(n.package, n.executable, n.namespace) for n in older.nodes]
    assert [p.name for p in new.params] == [p.name for p in older.params]
    assert (new.stop_on_event, new.timeout, new.ready_timeout) == \
        (older.stop_on_event, older.timeout, older.ready_timeout)
    # files come from the package share (an install), not from the working directory
    assert all('share/fma_sim/config/params' in str(p) for p in new.params)


def test_package_form_finds_the_installed_file():
    path = find_package_launch_file('fma_sim', 'hover.launch.yaml')
    assert path.parts[-4:] == ('share', 'fma_sim', 'launch', 'hover.launch.yaml')
    with pytest.raises(ConfigError, match=r"no launch file 'nope.launch.yaml' \(it has: catch"):
        find_package_launch_file('fma_sim', 'nope.launch.yaml')
    with pytest.raises(ConfigError, match="unknown package 'fma_nope'"):
        find_package_launch_file('fma_nope', 'hover.launch.yaml')


def test_scoping_namespaces_params_remaps_includes(tmp_path):
    a = write(tmp_path, 'a.yaml', PARAMS)
    write(tmp_path, 'inner.launch.yaml', """
launch:
  - arg: {name: who, default: inner}
  - node: {pkg: fma_sim, exec: mocap, name: $(var who)}
""")
    f = write(tmp_path, 'x.launch.yaml', f"""
launch:
  - arg: {{name: vehicle, default: cf1}}
  - set_parameters_from_file: {{filename: {a}}}
  - set_parameter: {{name: use_sim_time, value: 'true'}}
  - group:
      children:
        - push-ros-namespace: {{namespace: $(var vehicle)}}
        - set_remap: {{from: cmd, to: nominal/cmd}}
        - node: {{pkg: fma_planner, exec: controller, name: controller,
                 param: [{{name: rate_hz, value: 50.0}}, {{name: gains, value: [1, 2]}}],
                 remap: [{{from: a, to: b}}]}}
  - node: {{pkg: fma_sim, exec: arena, if: 'false'}}
  - node: {{pkg: fma_sim, exec: radio, unless: 'false', namespace: /fleet, ros_args: '--log-level warn'}}
  - include: {{file: $(dirname)/inner.launch.yaml, arg: [{{name: who, value: tracker}}]}}
""")
    config = load_ros_launch_file(f)
    controller, radio, mocap = config.nodes
    assert controller.params == (a,) and config.params == (a,)
    assert (controller.namespace, controller.label) == ('/cf1', 'cf1/controller')
    # name/value parameters of a named node: node-specific, in a params file given last
    assert controller.parameters == (('rate_hz', 50.0), ('gains', [1, 2]))
    assert controller.parameters_yaml() == {
        '/cf1/controller': {'ros__parameters': {'rate_hz': 50.0, 'gains': [1, 2]}}}
    assert controller.command('/c', '/p.yaml')[1:] == [
        '--ros-args', '--params-file', str(a), '--params-file', '/p.yaml', '-r',
        '__node:=controller', '-r', '__ns:=/cf1', '-p', 'use_sim_time:=true',
        '-r', 'cmd:=nominal/cmd', '-r', 'a:=b']
    # the group's namespace and remap did not leak; the include's argument did
    assert (radio.namespace, radio.args) == ('/fleet', ('-p', 'use_sim_time:=true',
                                                        '--log-level', 'warn'))
    assert mocap.name == 'tracker' and mocap.namespace is None
    other = load_ros_launch_file(f, {'vehicle': 'cf2'})
    assert other.nodes[0].namespace == '/cf2'


def test_fma_settings_and_arguments(tmp_path):
    f = write(tmp_path, 'x.launch.yaml', """
launch:
  - arg: {name: fma_stop_on_event, default: mission/done}
  - arg: {name: fma_timeout, default: '90'}
  - arg: {name: fma_ready_timeout, default: '45'}
  - arg: {name: fma_record, default: ''}
  - node: {pkg: fma_sim, exec: arena}
""")
    c = load_ros_launch_file(f)
    assert (c.stop_on_event, c.timeout, c.ready_timeout, c.record) == ('mission/done', 90, 45,
                                                                       None)
    c = load_ros_launch_file(f, {'fma_record': 'out/x', 'fma_timeout': '5'})
    assert c.record.output == 'out/x' and c.timeout == 5
    assert parse_launch_arguments(['a:=1', 'b:=x:=y']) == {'a': '1', 'b': 'x:=y'}
    with pytest.raises(ConfigError, match="expected NAME:=VALUE"):
        parse_launch_arguments(['a=1'])


def test_join_namespace():
    assert join_namespace('', 'cf1') == '/cf1'
    assert join_namespace('/fleet', 'cf1') == '/fleet/cf1'
    assert join_namespace('/fleet', '/cf1') == '/cf1'
    assert join_namespace('/fleet', '') == '/fleet'


BAD = [
    ("  - nod: {pkg: fma_sim, exec: arena}", r"launch\[0\]\.nod: unknown launch tag 'nod' "
                                            r"\(did you mean node\?\)"),
    ("  - timer: {period: '1', children: []}", "ROS launch tag 'timer' is not supported"),
    ("  - node: {pkg: fma_sim, exec: arena, respawn: 'true'}",
     r"node\.respawn: not supported by fma launch"),
    ("  - node: {pkg: fma_sim, exec: arena, pakage: x}", r"node\.pakage: unknown attribute"),
    ("  - node: {pkg: fma_sim, exec: arena, name: 3}", "name: must be a string"),
    ("  - arg: {name: viz, default: false}", r"must be a string \(quote it: 'false'\)"),
    ("  - arg: {name: viz}", "argument 'viz' has no default"),
    ("  - arg: {name: viz, default: x, choice: [{value: a}]}", "is not one of a"),
    ("  - node: {pkg: fma_sim, exec: $(var nope)}", r"\$\(var nope\): no such launch argument"),
    ("  - node: {pkg: fma_sim, exec: $(eval 1)}", r"\$\(eval \.\.\.\): not supported"),
    ("  - node: {pkg: fma_sim, exec: $(bogus)}", "unknown substitution"),
    ("  - node: {pkg: fma_sim, exec: arena, if: maybe}", "'maybe' is not a condition"),
    ("  - set_parameters_from_file: {filename: nope.yaml}", "file 'nope.yaml' not found"),
    ("  - node: {pkg: fma_sim, exec: arena}\n  - node: {pkg: fma_sim, exec: arena}",
     "duplicate node 'arena'"),
    ("  - arg: {name: fma_timout, default: '1'}", "did you mean fma_timeout"),
    ("  - arg: {name: fma_timeout, default: '-1'}", "fma_timeout: must be a number of seconds"),
    ("  - node: {pkg: fma_sim, exec: arena, namespace: 'a b'}", "is not a ROS namespace"),
    ("  - include: {file: $(dirname)/x.launch.yaml}", "includes nested deeper"),
    ("  - node: {pkg: fma_sim, exec: arena, param: [{from: x, name: y}]}",
     "mutually exclusive"),
    ("  - node: [pkg]", "expected a mapping of attributes"),
]


@pytest.mark.parametrize('body, message', BAD, ids=[m[:30] for _, m in BAD])
def test_bad_file_is_one_clear_config_error(tmp_path, body, message):
    f = write(tmp_path, 'x.launch.yaml', 'launch:\n' + body + '\n')
    with pytest.raises(ConfigError, match=message) as info:
        load_launch_file(f)
    assert str(info.value).startswith(str(f)) and '\n' not in str(info.value)


def test_unknown_command_line_argument_and_older_format_with_arguments(tmp_path):
    f = write(tmp_path, 'x.launch.yaml', "launch:\n  - arg: {name: viz, default: 'false'}\n")
    with pytest.raises(ConfigError, match=r"unknown launch argument 'vis' \(declared: viz\)"):
        load_launch_file(f, arguments={'vis': 'true'})
    old = write(tmp_path, 'old.yaml', 'nodes:\n  - {package: fma_sim, executable: arena}\n')
    with pytest.raises(ConfigError, match='need a ROS launch file'):
        load_launch_file(old, arguments={'viz': 'true'})


def test_fma_launch_refuses_a_bad_file_with_exit_2_and_one_line(tmp_path):
    f = write(tmp_path, 'x.launch.yaml', 'launch:\n  - nod: {pkg: fma_sim, exec: arena}\n')
    fma = Path(sys.executable).parent / 'fma'
    out = subprocess.run([str(fma), 'launch', str(f)], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 2
    assert out.stderr.strip().count('\n') == 0 and "unknown launch tag 'nod'" in out.stderr
    out = subprocess.run([str(fma), 'launch', 'fma_sim', 'hover.launch.yaml', 'vis:=1'],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "unknown launch argument 'vis'" in out.stderr
