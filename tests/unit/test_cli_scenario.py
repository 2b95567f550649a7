"""Scenario files: validation with clear messages, the generated launch file, metrics."""
from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from fma_msgs_py.config import ConfigError
from fma_sim.bag import BagWriter
from fma_sim.cli import scenario_metrics as sm
from fma_sim.cli.main import main
from fma_sim.cli.scenario import launch_file_for
from fma_sim.cli.scenario_file import load_scenario

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = sorted((ROOT / 'config' / 'scenarios').glob('*.yaml'))


def write(tmp_path, **fields) -> Path:
    data = {'launch': str(ROOT / 'config/launch/hover.yaml'), 'duration': 5.0, **fields}
    path = tmp_path / 'scn.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: p.name)
def test_shipped_scenarios_are_valid(path, capsys):
    assert main(['scenario', 'check', str(path)]) == 0
    assert 'ok:' in capsys.readouterr().out


def test_events_are_sorted_and_faults_checked(tmp_path):
    s = load_scenario(write(tmp_path, events=[
        {'at': 2.0, 'fault': 'mocap-dropout', 'vehicle': 'cf1', 'duration': 0.5},
        {'at': 0.5, 'setpoint': {'vehicle': 'cf1', 'position': [0, 0, 1]}}]))
    assert [e.kind for e in s.events] == ['setpoint', 'fault']
    assert s.events[1].spec['vehicle'] == ['cf1']


@pytest.mark.parametrize('fields, text', [
    ({'events': [{'at': 1.0, 'fault': 'mocap-blackout'}]}, "unknown fault 'mocap-blackout'"),
    ({'events': [{'at': -1.0, 'fault': 'mocap-outage'}]}, 'events[0].at: must be >= 0'),
    ({'events': [{'at': 9.0, 'fault': 'mocap-outage'}]}, 'after the end'),
    ({'events': [{'at': 1.0, 'fault': 'radio-loss', 'probability': 2.0}]}, 'in [0, 1]'),
    ({'events': [{'at': 1.0, 'setpoint': {'vehicle': 'cf1', 'position': [0, 1]}}]},
     'must be [x, y, z]'),
    ({'events': [{'at': 1.0}]}, 'needs exactly one of'),
    ({'duration': 'long'}, 'duration: must be a finite number'),
    ({'duration': float('inf')}, 'duration: must be a finite number'),
    ({'duration': -3.0}, 'duration: must be >= 0.1'),
    ({'events': 5}, 'events: must be a list'),
    ({'metrics': 'hover_error'}, 'metrics: must be a list'),
    ({'metrics': [{'metric': 5}]}, "must be a mapping with 'metric'"),
    ({'events': [{'at': 1.0, 'setpoint': {'vehicle': 'cf1', 'position': [0, 0, 1],
                                          'yaw': 'abc'}}]}, 'yaw: must be a finite number'),
    ({'events': [{'at': 1.0, 'fault': ['x']}]}, 'unknown fault'),
    ({'events': [{'at': 1.0, 'fault': 'mocap-outage', 'duration': float('inf')}]},
     'duration: must be a finite number'),
    ({'events': [{'at': 1.0, 'fault': 'propeller-failure', 'vehicle': 'cf1', 'props': 'x'}]},
     'props'),
    ({'record': {'topics': 5}}, 'record.topics'),
    ({'launch': 'nope.yaml'}, 'no such launch file'),
    ({'extra': 1}, "unknown key(s) ['extra']"),
])
def test_bad_scenarios_name_the_problem(tmp_path, fields, text):
    with pytest.raises(ConfigError, match=None) as info:
        load_scenario(write(tmp_path, **fields))
    assert text in str(info.value) and 'scn.yaml' in str(info.value)


def test_unknown_metric_is_refused_before_running(tmp_path, capsys):
    path = write(tmp_path, metrics=[{'metric': 'catch_rate'}])
    assert main(['scenario', 'check', str(path)]) == 2
    assert "unknown metric 'catch_rate'" in capsys.readouterr().err


def test_generated_launch_file_records_and_uses_absolute_params(tmp_path):
    s = load_scenario(write(tmp_path, record={'topics': ['/clock'], 'exclude': 'x'}))
    data = yaml.safe_load(launch_file_for(s, tmp_path / 'bag', tmp_path).read_text())
    assert data['record'] == {'output': str((tmp_path / 'bag').resolve()), 'topics': ['/clock'],
                              'exclude': 'x'}
    assert all(Path(p).is_absolute() and Path(p).is_file() for p in data['params'])


def _odom_cdr(t: float, z: float) -> bytes:
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = int(t), int(round(t % 1 * 1e9))
    msg.pose.pose.position.z = z
    msg.pose.pose.orientation.w = 1.0
    return serialize_message(msg)


def test_metrics_from_a_bag_and_plugins(tmp_path):
    bag = BagWriter(tmp_path / 'b')
    bag.add_topic('/cf1/truth/odom', 'nav_msgs/msg/Odometry')
    bag.add_topic('/mocap/cf1/pose', 'geometry_msgs/msg/PoseStamped')
    from test_bag_roundtrip import pose_cdr
    for i in range(200):                     # z alternates 0.99 / 1.01: RMS 1 cm
        t = i * 0.005
        bag.write('/cf1/truth/odom', int(t * 1e9), _odom_cdr(t, 1.0 + (0.01 if i % 2 else -0.01)))
        if not 100 <= i < 140:              # a 0.2 s mocap gap
            bag.write('/mocap/cf1/pose', int(t * 1e9), pose_cdr(t, 0.0))
    bag.close()
    out = sm.compute(tmp_path / 'b', [
        {'metric': 'hover_error', 'vehicle': 'cf1', 'position': [0, 0, 1], 'from': 0.1},
        {'metric': 'mocap_gaps', 'vehicle': 'cf1'},
        {'metric': 'test_cli_scenario:constant_metric', 'value': 3},
        {'metric': 'hover_error', 'vehicle': 'cf1'}])
    assert out[0]['result']['rms_m'] == pytest.approx(0.01)
    gaps = out[1]['result']['gaps']
    assert len(gaps) == 1 and gaps[0]['length_s'] == pytest.approx(0.205)
    assert 'unknown metric' in out[2]['result']['error']     # a module path is never imported
    assert not CALLED
    assert 'no setpoint' in out[3]['result']['error']


CALLED: list[int] = []


def constant_metric(bag, value, **_):
    CALLED.append(1)
    return {'value': value}


@pytest.mark.parametrize('name', ['this:s', 'os:system', 'test_cli_scenario:constant_metric',
                                  'subprocess:run'])
def test_a_scenario_names_metrics_never_code(tmp_path, capsys, name):
    path = write(tmp_path, metrics=[{'metric': name}])
    assert main(['scenario', 'check', str(path)]) == 2
    out = capsys.readouterr()
    assert "unknown metric" in out.err and 'Zen' not in out.out and not CALLED
    assert len(out.err.strip().splitlines()) == 1


def test_registered_metrics_are_the_entry_points():
    assert {'hover_error', 'mocap_gaps', 'events', 'estimate_error'} <= set(sm.registered())
    assert sm.resolve('hover_error') is sm.hover_error
