"""Bad input gets a clear error naming the problem, and no node crashes or loses data:
malformed parameter/world files, an unknown vehicle (model or name), NaN commands."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import Joy

from fma_msgs_py import topics
from fma_msgs_py.conversions import odometry_to_state
from probe import Probe

pytestmark = pytest.mark.integration
LIB = Path(sys.executable).parent.parent / 'lib'


def run_to_exit(exe: str, *args: str, cwd: Path, timeout: float = 30.0):
    return subprocess.run([str(LIB / exe), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=dict(os.environ))


def test_malformed_params_file_is_reported_without_traceback(repo_root, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('arena:\n  ros__parameters:\n    rate: [1.0\n')
    out = run_to_exit('fma_sim/arena', '--ros-args', '--params-file', str(bad), cwd=repo_root)
    assert out.returncode == 2
    assert 'error' in out.stderr.lower() and 'Traceback' not in out.stderr


def test_malformed_world_file_names_the_line(repo_root, tmp_path):
    world = tmp_path / 'world.yaml'
    world.write_text('arena:\n  size: [10, 10\nvehicles: []\n')
    out = run_to_exit('fma_sim/arena', '--ros-args', '-p', f'world_file:={world}', cwd=repo_root)
    assert out.returncode == 2, out.stderr
    assert f'{world}:' in out.stderr and 'YAML syntax error' in out.stderr
    assert 'Traceback' not in out.stderr


def test_unknown_vehicle_model_is_named(repo_root, tmp_path):
    vehicles = tmp_path / 'vehicles'
    vehicles.mkdir()
    (vehicles / 'hummingbird.yaml').write_text(
        (repo_root / 'config/vehicles/hummingbird.yaml').read_text())
    world = tmp_path / 'world.yaml'
    world.write_text('vehicles:\n  - {name: cf1, model: crazyflie9}\n')
    out = run_to_exit('fma_sim/arena', '--ros-args', '-p', f'world_file:={world}', cwd=repo_root)
    assert out.returncode == 2
    assert "unknown vehicle model 'crazyflie9' (known: hummingbird" in out.stderr
    assert 'Traceback' not in out.stderr


def test_wrong_parameter_type_is_reported(repo_root):
    out = run_to_exit('fma_sim/arena', '--ros-args', '-p', 'rate:=fast', cwd=repo_root)
    assert out.returncode == 2 and 'rate' in out.stderr and 'Traceback' not in out.stderr


def _start(exe: str, cwd: Path, *args: str) -> subprocess.Popen:
    proc = subprocess.Popen([str(LIB / exe), '--ros-args', '--params-file',
                             str(cwd / 'config/params/sim.yaml'), *args], cwd=cwd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ))
    name = exe.split('/')[1]
    deadline = time.monotonic() + 30
    for line in proc.stdout:
        if line.strip() == f'{name} ready':
            return proc
        if time.monotonic() > deadline:
            break
    proc.kill()
    raise AssertionError(f'{exe} did not start')


def _stop(proc: subprocess.Popen) -> str:
    proc.send_signal(signal.SIGINT)
    try:
        out, _ = proc.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, _ = proc.communicate()
    return out


def test_nan_command_and_unknown_occluded_body_do_not_crash(repo_root):
    arena = _start('fma_sim/arena', repo_root)
    mocap = _start('fma_sim/mocap', repo_root)
    probe = Probe('bad_input_probe')
    try:
        truth = probe.record(topics.TRUTH_ODOM, body='cf1')
        poses = probe.record(topics.MOCAP_POSE, vehicle='cf1')
        cmd = probe.publisher(topics.RADIO_COMMAND, vehicle='cf1')
        probe.wait_for(lambda: len(probe.messages(poses)) > 10, 30, 'mocap poses')
        probe.wait_for(lambda: cmd.get_subscription_count() > 0, 10, 'the arena to subscribe')
        for bad in ([float('nan'), 0.0, 0.0, 0.0], [9.81, float('inf'), 0.0, 0.0], [9.81]):
            for _ in range(20):
                cmd.publish(Joy(axes=bad, buttons=[1, 0]))
                time.sleep(0.01)
            time.sleep(1.1)                      # the warning is throttled to once a second
        n = len(probe.messages(truth))
        probe.wait_for(lambda: len(probe.messages(truth)) > n + 50, 10, 'truth after NaN')
        state = odometry_to_state(probe.messages(truth)[-1])
        assert np.all(np.isfinite(state.position)) and state.position[2] < 0.1  # still parked

        # a valid command still flies it: NaN did not poison the firmware
        def climbing() -> bool:
            cmd.publish(Joy(axes=[12.0, 0.0, 0.0, 0.0], buttons=[1, 0]))
            return odometry_to_state(probe.messages(truth)[-1]).position[2] > 0.2
        probe.wait_for(climbing, 10, 'the vehicle to climb on a valid command', poll=0.02)

        request = SetParameters.Request(parameters=[Parameter(
            name='occluded', value=ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY,
                                                  string_array_value=['cf9']))])
        reply = probe.call(SetParameters, '/mocap/set_parameters', request)
        assert not reply.results[0].successful
        assert "unknown body 'cf9' (mocap tracks: cf1)" in reply.results[0].reason
        n = len(probe.messages(poses))
        probe.wait_for(lambda: len(probe.messages(poses)) > n + 20, 10, 'poses after rejection')
    finally:
        probe.close()
        arena_out, mocap_out = _stop(arena), _stop(mocap)
    assert arena.returncode == 0 and mocap.returncode == 0
    assert 'ignoring command: command thrust has a non-finite value' in arena_out
    assert 'ignoring command: command needs axes [thrust, p, q, r], got 1 axes' in arena_out
    assert 'Traceback' not in arena_out + mocap_out
