"""Per-vehicle node groups of `fma launch` (launch_vehicles + launch_file; no process started)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.namespaces import vehicle_from_namespace
from fma_sim.cli.launch_file import load_launch_file

WORLD = """arena: {size: [10.0, 10.0, 10.0]}
vehicles:
  - {name: cf1, model: hummingbird, position: [-1.0, 0.0, 0.0]}
  - {name: cf2, model: hummingbird, position: [1.0, 0.0, 0.0]}
  - {name: cf3, model: hummingbird, position: [3.0, 0.0, 0.0]}
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.fixture
def fleet_dir(tmp_path, repo_root):
    write(tmp_path, 'vehicles/hummingbird.yaml',
          (repo_root / 'config/vehicles/hummingbird.yaml').read_text())
    write(tmp_path, 'worlds/w3.yaml', WORLD)
    write(tmp_path, 'params/p.yaml', '/**/controller:\n  ros__parameters:\n    rate_hz: 50.0\n')
    return tmp_path


LAUNCH = """world: ../worlds/w3.yaml
params: [../params/p.yaml]
nodes:
  - {package: fma_sim, executable: arena, parameters: {world_file: $(world)}}
  - {package: fma_sim, executable: mocap, parameters: {vehicles: $(vehicles)},
     args: ['-p', 'mocap:vehicles:=$(vehicles)']}
per_vehicle:
  - {package: fma_planner, executable: controller, args: ['-r', '/$(vehicle)/cmd:=/$(vehicle)/nominal/cmd']}
  - {package: fma_planner, executable: mission, parameters: {tag: $(vehicle)_x}}
"""


def test_per_vehicle_nodes_expand_in_the_vehicles_namespaces(fleet_dir):
    cfg = load_launch_file(write(fleet_dir, 'launch/f.yaml', LAUNCH))
    world = (fleet_dir / 'worlds/w3.yaml').resolve()
    assert cfg.world == world and cfg.vehicles == ('cf1', 'cf2', 'cf3')
    assert [n.label for n in cfg.nodes] == [
        'arena', 'mocap', 'cf1/controller', 'cf1/mission', 'cf2/controller', 'cf2/mission',
        'cf3/controller', 'cf3/mission']
    arena, mocap, ctl2 = cfg.nodes[0], cfg.nodes[1], cfg.nodes[4]
    assert arena.namespace is None and dict(arena.parameters) == {'world_file': str(world)}
    assert dict(mocap.parameters) == {'vehicles': ['cf1', 'cf2', 'cf3']}
    assert mocap.args == ('-p', 'mocap:vehicles:=[cf1,cf2,cf3]')
    assert ctl2.namespace == '/cf2' and ctl2.name is None
    params = str((fleet_dir / 'params/p.yaml').resolve())
    assert ctl2.command('/bin/c') == ['/bin/c', '--ros-args', '--params-file', params,
                                      '-r', '__ns:=/cf2', '-r', '/cf2/cmd:=/cf2/nominal/cmd']
    mission3 = cfg.nodes[7]
    assert mission3.parameters_yaml() == {'/cf3/*': {'ros__parameters': {'tag': 'cf3_x'}}}
    assert mission3.command('/bin/m', '/tmp/own.yaml')[-4:] == [
        '--params-file', '/tmp/own.yaml', '-r', '__ns:=/cf3']


def test_world_and_vehicles_from_the_command_line(fleet_dir, repo_root):
    f = write(fleet_dir, 'launch/f.yaml', LAUNCH)
    cfg = load_launch_file(f, vehicles=['cf3', 'cf1'])
    assert cfg.vehicles == ('cf3', 'cf1')
    assert [n.label for n in cfg.nodes][2:] == ['cf3/controller', 'cf3/mission',
                                                'cf1/controller', 'cf1/mission']
    cfg = load_launch_file(f, world=repo_root / 'config/worlds/fleet16.yaml')
    assert len(cfg.vehicles) == 16 and len(cfg.nodes) == 2 + 2 * 16
    with pytest.raises(ConfigError, match=r'--vehicles: cf9 not in .*w3.yaml \(it has cf1, cf2, cf3\)'):
        load_launch_file(f, vehicles=['cf9'])
    with pytest.raises(ConfigError, match='--world: no such world file'):
        load_launch_file(f, world=fleet_dir / 'nope.yaml')


@pytest.mark.parametrize('body, message', [
    ('nodes:\n  - {package: fma_sim, executable: arena}\nper_vehicle:\n'
     '  - {package: fma_planner, executable: controller}\n',
     'per_vehicle: needs the vehicles: give world: in the launch file, --world FILE or --vehicles'),
    ('nodes:\n  - {package: fma_sim, executable: arena, args: [$(vehicle)]}\n',
     'nodes[0]: $(vehicle) is not available here (only in per_vehicle nodes)'),
    ('nodes:\n  - {package: fma_sim, executable: arena, args: [$(world)]}\n',
     'nodes[0]: $(world) is not available here (no world file'),
    ('nodes:\n  - {package: fma_sim, executable: arena, args: [$(wrld)]}\n',
     'nodes[0]: unknown substitution $(wrld)'),
    ('world: ../worlds/none.yaml\nnodes:\n  - {package: fma_sim, executable: arena}\n',
     "world: world file '../worlds/none.yaml' not found"),
    ('world: ../worlds/w3.yaml\nnodes:\n  - {package: fma_sim, executable: arena}\n'
     'per_vehicle:\n  - {package: fma_planner, executable: c, namespace: x}\n',
     'per_vehicle[0].namespace: unknown key'),
    ('nodes:\n  - {package: fma_sim, executable: arena, namespace: "a b"}\n',
     "nodes[0].namespace: 'a b' is not a valid ROS namespace"),
    ('nodes:\n  - {package: fma_sim, executable: arena, parameters: {x: []}}\n',
     'nodes[0].parameters.x: empty list'),
    ('nodes:\n  - {package: fma_sim, executable: arena, parameters: [x]}\n',
     'nodes[0].parameters: must be a mapping'),
])
def test_fleet_launch_errors_name_the_key(fleet_dir, body, message):
    f = write(fleet_dir, 'launch/x.yaml', body)
    with pytest.raises(ConfigError) as err:
        load_launch_file(f)
    assert message in str(err.value) and str(f) in str(err.value)


def test_a_plain_node_can_have_a_namespace(fleet_dir):
    f = write(fleet_dir, 'launch/x.yaml', 'nodes:\n  - {package: fma_planner, executable: '
                                          'controller, name: ctl, namespace: cf2}\n')
    node = load_launch_file(f).nodes[0]
    assert node.namespace == '/cf2' and node.label == 'cf2/ctl'
    assert node.parameter_key == '/cf2/ctl'


def test_repository_fleet_launch_files_expand(repo_root):
    for n in (2, 4, 8, 16):
        cfg = load_launch_file(repo_root / 'config/launch/fleet.yaml',
                               world=repo_root / f'config/worlds/fleet{n}.yaml')
        assert len(cfg.vehicles) == n
        assert sum(1 for x in cfg.nodes if x.namespace) == 3 * n
        spawns = np.array([v.position for v in load_world(cfg.world).vehicles])
        gaps = np.linalg.norm(spawns[:, None] - spawns[None], axis=-1) + 1e9 * np.eye(n)
        assert gaps.min() >= 2.0 - 1e-9            # each vehicle has a 2 x 2 m cell


@pytest.mark.parametrize('namespace, vehicle', [
    ('/', 'cf1'), ('', 'cf1'), ('/cf2', 'cf2'), ('/arena1/cf7', 'cf7'), ('/cf2/', 'cf2'),
    ('/_x', 'cf1')])
def test_vehicle_defaults_to_the_namespace(namespace, vehicle):
    assert vehicle_from_namespace(namespace) == vehicle
