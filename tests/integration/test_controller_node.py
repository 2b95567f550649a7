"""The mocap_estimator and controller nodes as real processes over DDS (system time, no arena):
the test publishes mocap poses at 200 Hz, then checks estimates, commands, the mocap_lost hand-over,
NaN setpoints and the land / arm services."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from std_srvs.srv import SetBool, Trigger

from fma_msgs_py import topics
from fma_msgs_py.conversions import (joy_to_command, msg_to_events, odometry_to_state,
                                     pose_stamped, seconds, setpoint_msg)
from probe import Probe

pytestmark = pytest.mark.integration
POSE = np.array([0.2, -0.1, 0.02])        # standing on the floor
PREFIX = os.path.dirname(os.path.dirname(sys.executable))   # the venv is the ament prefix


class NodeProcess:
    """A node started with `ros2 run`-style arguments; waits for its "<name> ready" line."""

    def __init__(self, package: str, name: str, *params: str) -> None:
        executable = os.path.join(PREFIX, 'lib', package, name)    # what `ros2 run` starts
        args = [executable, '--ros-args'] + [a for p in params for a in ('-p', p)]
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     text=True, env=os.environ)
        self.lines: list[str] = []
        self.ready = threading.Event()
        self.name = name
        threading.Thread(target=self._read, daemon=True).start()
        if not self.ready.wait(20.0):
            self.stop()
            raise AssertionError(f'{name} did not start:\n{self.output()}')

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)
            if line.strip() == f'{self.name} ready':
                self.ready.set()

    def output(self) -> str:
        return ''.join(self.lines)

    def stop(self) -> int | None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5.0)
        return self.proc.returncode


class PosePublisher:
    """Publishes POSE at 200 Hz (stamp = now) while ``enabled``."""

    def __init__(self, probe: Probe) -> None:
        self.pub = probe.publisher(topics.MOCAP_POSE, vehicle='cf1')
        self.enabled = threading.Event()
        self.enabled.set()
        self._stop = threading.Event()
        self.stamps: list[float] = []
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.is_set():
            if self.enabled.is_set():
                stamp = time.time()
                self.pub.publish(pose_stamped(stamp, POSE, [0.0, 0.0, 0.0, 1.0]))
                self.stamps.append(stamp)
            time.sleep(0.005)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)


def _commands(probe, topic):
    return [joy_to_command(m) for m in probe.messages(topic)]


def _modes(probe, topic):
    return [e.values.get('to') for m in probe.messages(topic) for e in msg_to_events(m)
            if e.source == 'controller' and e.kind == 'mode']


def _stop_cleanly(nodes: list[NodeProcess], poses, probe: Probe) -> None:
    """Stop the pose feed, the nodes and the probe; every node must exit 0, no traceback."""
    if poses is not None:
        poses.close()
    codes = [n.stop() for n in nodes]
    probe.close()
    for n, code in zip(nodes, codes):
        assert code == 0, n.output()
        assert 'Traceback' not in n.output(), n.output()


def test_estimator_and_controller_nodes(repo_root):
    probe = Probe('controller_node_test')
    nodes: list[NodeProcess] = []
    poses = None
    try:
        odom = probe.record(topics.ESTIMATE_ODOM, vehicle='cf1')
        cmd = probe.record(topics.COMMAND, vehicle='cf1')
        ref = probe.record(topics.REFERENCE, vehicle='cf1')
        events = probe.record(topics.EVENTS)
        diag = probe.record(topics.DIAGNOSTICS)
        setpoint = probe.publisher(topics.SETPOINT, vehicle='cf1')
        nodes.append(NodeProcess('fma_estimator', 'mocap_estimator', 'vehicle:=cf1'))
        nodes.append(NodeProcess('fma_planner', 'controller', 'vehicle:=cf1'))
        poses = PosePublisher(probe)

        # estimates: one per pose, stamped with the capture time, at the pose
        probe.wait_for(lambda: len(probe.messages(odom)) > 50, 20, 'estimates')
        states = [odometry_to_state(m) for m in probe.messages(odom)]
        assert {round(s.stamp, 6) for s in states} <= {round(t, 6) for t in poses.stamps}
        np.testing.assert_allclose(states[-1].position, POSE, atol=1e-6)
        assert states[-1].pose_covariance[0, 0] > 0 and states[-1].twist_covariance[0, 0] > 0
        # IDLE: disarmed, zero thrust, at about 50 Hz
        probe.wait_for(lambda: len(probe.messages(cmd)) > 20, 10, 'idle commands')
        idle = _commands(probe, cmd)[-1]
        assert not idle.armed and idle.thrust == 0.0

        # a NaN setpoint is ignored (no arming, no crash)
        setpoint.publish(setpoint_msg(0.0, [float('nan'), 0.0, 1.0]))
        time.sleep(0.3)                       # give a wrong arming the chance to show up
        assert 'FLYING' not in _modes(probe, events)
        assert not _commands(probe, cmd)[-1].armed

        # a good setpoint arms; the reference starts at the vehicle and climbs
        probe.wait_for(lambda: (setpoint.publish(setpoint_msg(0.0, [0.2, -0.1, 1.0])) or
                                'FLYING' in _modes(probe, events)), 10, 'arming', poll=0.2)
        probe.wait_for(lambda: _commands(probe, cmd)[-1].armed, 5, 'armed commands')
        probe.wait_for(lambda: len(probe.messages(ref)) > 5, 5, 'reference')
        first_ref = odometry_to_state(probe.messages(ref)[0])
        assert first_ref.position[2] < 0.1
        flying = _commands(probe, cmd)[-1]
        assert flying.thrust > 9.81 and not flying.mocap_lost  # below the reference: climb

        # mocap lost: estimator reports it, controller flags its commands, level, c = g
        poses.enabled.clear()

        def lost_diag() -> bool:
            return any(s.message == 'mocap lost' for m in probe.messages(diag) for s in m.status
                       if s.name.startswith('mocap_estimator'))
        probe.wait_for(lost_diag, 5, 'mocap lost on /diagnostics')
        probe.wait_for(lambda: _commands(probe, cmd)[-1].mocap_lost, 5, 'mocap_lost commands')
        blind = _commands(probe, cmd)[-1]
        assert blind.armed and blind.rates == (0.0, 0.0, 0.0)
        assert blind.thrust == pytest.approx(9.81)
        n_odom = len(probe.messages(odom))
        time.sleep(0.2)
        assert len(probe.messages(odom)) == n_odom            # nothing published while blind
        poses.enabled.set()
        probe.wait_for(lambda: not _commands(probe, cmd)[-1].mocap_lost, 5, 'tracking again')

        # land: the vehicle is on the floor and still -> straight to IDLE
        reply = probe.call(Trigger, '/controller/land', Trigger.Request())
        assert reply.success, reply.message
        probe.wait_for(lambda: _modes(probe, events)[-1:] == ['IDLE'], 5, 'IDLE after landing')
        assert _modes(probe, events) == ['FLYING', 'LANDING', 'IDLE']
        probe.wait_for(lambda: not _commands(probe, cmd)[-1].armed, 5, 'disarmed commands')
        assert not probe.call(Trigger, '/controller/land', Trigger.Request()).success

        # arm service: true holds position, false = motors off at once
        assert probe.call(SetBool, '/controller/arm', SetBool.Request(data=True)).success
        probe.wait_for(lambda: _commands(probe, cmd)[-1].armed, 5, 'armed by service')
        assert probe.call(SetBool, '/controller/arm', SetBool.Request(data=False)).success
        probe.wait_for(lambda: not _commands(probe, cmd)[-1].armed, 5, 'disarmed by service')
        stamps = [seconds(m.header.stamp) for m in probe.messages(cmd)[-30:]]
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        assert 35.0 < rate < 65.0, rate                       # rate_hz = 50
    finally:
        _stop_cleanly(nodes, poses, probe)
    assert 'ignoring setpoint' in nodes[1].output()


def test_idle_controller_sleeps_and_wakes_on_arm(repo_root):
    """Motors off with nothing to fly for sleep_when_idle: no commands, no /clock, no
    estimate (the idle figure of bench/graph_cpu.py); ~/arm wakes it and it arms on the next
    fresh estimate."""
    probe = Probe('controller_sleep_test')
    nodes: list[NodeProcess] = []
    poses = None
    try:
        cmd = probe.record(topics.COMMAND, vehicle='cf1')
        diag = probe.record(topics.DIAGNOSTICS)
        nodes.append(NodeProcess('fma_estimator', 'mocap_estimator', 'vehicle:=cf1'))
        nodes.append(NodeProcess('fma_planner', 'controller', 'vehicle:=cf1',
                                 'sleep_when_idle:=0.5'))
        poses = PosePublisher(probe)

        def asleep() -> bool:
            return any(kv.key == 'asleep' and kv.value == 'true' for m in probe.messages(diag)
                       for s in m.status if s.name.startswith('controller') for kv in s.values)
        probe.wait_for(asleep, 20, 'the controller asleep on /diagnostics')
        time.sleep(0.2)
        n = len(probe.messages(cmd))
        time.sleep(0.6)
        assert len(probe.messages(cmd)) == n                  # asleep: no commands at all
        reply = probe.call(SetBool, '/controller/arm', SetBool.Request(data=True))
        assert reply.success and 'next fresh estimate' in reply.message, reply.message
        probe.wait_for(lambda: len(probe.messages(cmd)) > n and _commands(probe, cmd)[-1].armed,
                       5, 'armed commands after waking')
        assert probe.call(SetBool, '/controller/arm', SetBool.Request(data=False)).success
    finally:
        _stop_cleanly(nodes, poses, probe)
    assert 'asleep until a setpoint' in nodes[1].output() and 'awake' in nodes[1].output()
