"""`fma launch` with real node processes: recording, duration, dying nodes, SIGINT, no orphans."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from fma_sim.bag import bag_info, read_messages

FMA = [sys.executable, '-m', 'fma_sim.cli.main']
pytestmark = pytest.mark.timeout(120)


class Launch:
    """An `fma launch` process whose output is collected by threads."""

    def __init__(self, args: list[str], cwd: Path) -> None:
        self.proc = subprocess.Popen(FMA + ['launch'] + args, cwd=cwd, env=os.environ,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.out: list[str] = []
        self.err: list[str] = []
        self.threads = [threading.Thread(target=self._pump, args=(s, b), daemon=True)
                        for s, b in ((self.proc.stdout, self.out), (self.proc.stderr, self.err))]
        for t in self.threads:
            t.start()

    @staticmethod
    def _pump(stream, buf: list[str]) -> None:
        for line in stream:
            buf.append(line.rstrip('\n'))

    def wait_for(self, text: str, timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(text in line for line in self.out + self.err):
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError(f'{text!r} not seen; stderr:\n' + '\n'.join(self.err[-40:]))

    def wait(self, timeout: float = 60.0) -> int:
        rc = self.proc.wait(timeout=timeout)
        for t in self.threads:
            t.join(2)
        return rc

    def descendants(self) -> list[psutil.Process]:
        try:
            return psutil.Process(self.proc.pid).children(recursive=True)
        except psutil.NoSuchProcess:
            return []

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()

    @property
    def stderr(self) -> str:
        return '\n'.join(self.err)


@pytest.fixture
def launches():
    started: list[Launch] = []
    pids: list[int] = []
    yield started, pids
    for launch in started:
        pids += [p.pid for p in launch.descendants()]
        launch.stop()
    for pid in pids:                       # never leave a node behind, even on failure
        try:
            os.killpg(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def write_launch(tmp_path: Path, body: str, params: str | None = None) -> Path:
    (tmp_path / 'p.yaml').write_text(params or '/**:\n  ros__parameters:\n'
                                               '    discovery_period: 0.2\n')
    f = tmp_path / 'two.yaml'
    f.write_text(body)
    return f


TWO_RECORDERS = """params: [p.yaml]
nodes:
  - {package: fma_sim, executable: recorder, name: rec_a, args: ['-p', 'output:=bag_a']}
  - {package: fma_sim, executable: recorder, name: rec_b,
     args: ['-p', 'output:=bag_b', '-p', "topics:=['/rosout']"]}
"""


def alive(pids: list[int]) -> list[int]:
    out = []
    for pid in pids:
        try:
            if psutil.Process(pid).status() != psutil.STATUS_ZOMBIE:
                out.append(pid)
        except psutil.NoSuchProcess:
            pass
    return out


def test_two_recorders_record_and_stop_after_the_duration(tmp_path, launches):
    f = write_launch(tmp_path, TWO_RECORDERS)
    launch = Launch([str(f), '--duration', '1.5', '--record', 'main_bag'], tmp_path)
    launches[0].append(launch)
    launch.wait_for('all 3 ready')
    children = [p.pid for p in launch.descendants()]
    assert len(children) == 3
    t0 = time.monotonic()
    assert launch.wait() == 0, launch.stderr
    assert time.monotonic() - t0 >= 1.0
    assert '1.5 s done (wall time, no /clock)' in launch.stderr
    assert '3 nodes down after' in launch.stderr and 'shutdown clean' in launch.stderr
    assert any(line.startswith('[rec_a] rec_a ready') for line in launch.out)
    assert any(line.startswith('[recorder] bag main_bag') for line in launch.out)
    assert not alive(children)
    for name in ('bag_a', 'bag_b', 'main_bag'):
        info = bag_info(tmp_path / name)
        assert info.version == 9 and '/rosout' in info.topics
        logs = read_messages(tmp_path / name, ['/rosout'])['/rosout']
        assert logs, name
    # rec_b records only /rosout; the others record every topic (rosout of all three nodes)
    assert set(bag_info(tmp_path / 'bag_b').topics) == {'/rosout'}
    names = {m.name for _, m in read_messages(tmp_path / 'main_bag', ['/rosout'])['/rosout']}
    assert {'rec_a', 'rec_b'} <= names


def test_node_rejecting_its_params_is_reported_and_the_others_stop(tmp_path, launches):
    (tmp_path / 'bad.yaml').write_text('rec_b:\n  ros__parameters:\n    discovery_period: fast\n')
    body = TWO_RECORDERS.replace('name: rec_b,', 'name: rec_b, params: [bad.yaml],')
    assert 'bad.yaml' in body
    f = write_launch(tmp_path, body)
    launch = Launch([str(f)], tmp_path)
    launches[0].append(launch)
    assert launch.wait() == 2, launch.stderr
    err = launch.stderr
    assert "node 'rec_b' (fma_sim/recorder" in err and 'died: exit code 2' in err
    assert 'discovery_period' in err                       # its last stderr lines
    assert 'shutdown clean' in err       # rec_a got SIGINT and exited 0
    assert bag_info(tmp_path / 'bag_a').version == 9
    assert 'Traceback' not in err


def test_killed_node_is_reported_and_the_launcher_exits_non_zero(tmp_path, launches):
    f = write_launch(tmp_path, TWO_RECORDERS)
    launch = Launch([str(f), '--quiet'], tmp_path)
    launches[0].append(launch)
    launch.wait_for('all 2 ready')
    victim = next(p for p in launch.descendants() if 'rec_b' in ' '.join(p.cmdline()))
    others = [p.pid for p in launch.descendants() if p.pid != victim.pid]
    victim.send_signal(signal.SIGKILL)
    assert launch.wait() == 1, launch.stderr
    err = launch.stderr
    assert "node 'rec_b' (fma_sim/recorder" in err and 'died: signal SIGKILL' in err
    assert 'shutting down the other nodes' in err
    assert not alive(others)
    assert bag_info(tmp_path / 'bag_a').version == 9        # the survivor closed its bag
    assert not any(line.startswith('[rec_a]') for line in launch.out)     # --quiet


def test_sigint_shuts_everything_down_cleanly_without_orphans(tmp_path, launches):
    f = write_launch(tmp_path, TWO_RECORDERS + 'record: {output: rec_bag, topics: [/rosout]}\n')
    launch = Launch([str(f)], tmp_path)
    launches[0].append(launch)
    launch.wait_for('all 3 ready')
    tree = launch.descendants()
    assert len(tree) == 3
    launch.proc.send_signal(signal.SIGINT)
    assert launch.wait(30) == 128 + signal.SIGINT, launch.stderr
    assert 'SIGINT received: shutting down' in launch.stderr
    assert '3 nodes down after' in launch.stderr and 'shutdown clean' in launch.stderr
    assert not alive([p.pid for p in tree])
    assert set(bag_info(tmp_path / 'rec_bag').topics) == {'/rosout'}


def test_stop_on_event_ends_the_launch(tmp_path, launches):
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

    from fma_msgs_py.topics import EVENTS, qos_profile

    f = write_launch(tmp_path, TWO_RECORDERS + 'stop_on_event: mission/done\ntimeout: 60\n')
    launch = Launch([str(f), '--quiet'], tmp_path)
    launches[0].append(launch)
    launch.wait_for('all 2 ready')
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        node = rclpy.create_node('event_source', context=context)
        pub = node.create_publisher(DiagnosticArray, EVENTS.name(), qos_profile(EVENTS.qos))
        deadline = time.monotonic() + 20          # the launcher's monitor and rec_a
        while pub.get_subscription_count() < 2:
            assert time.monotonic() < deadline, 'nobody subscribed to /fma/events'
            time.sleep(0.05)
        pub.publish(DiagnosticArray(status=[DiagnosticStatus(name='mission/hover',
                                                             hardware_id='cf1')]))
        pub.publish(DiagnosticArray(status=[DiagnosticStatus(name='mission/done',
                                                             hardware_id='cf1')]))
        assert launch.wait(40) == 0, launch.stderr     # transient local: arrives once matched
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert 'event mission/done (cf1) received' in launch.stderr
    events = read_messages(tmp_path / 'bag_a', ['/fma/events'])['/fma/events']
    assert [m.status[0].name for _, m in events] == ['mission/hover', 'mission/done']


def test_timeout_gives_up_with_exit_1(tmp_path, launches):
    f = write_launch(tmp_path, TWO_RECORDERS + 'stop_on_event: mission/done\n')
    launch = Launch([str(f), '--quiet', '--timeout', '2'], tmp_path)
    launches[0].append(launch)
    assert launch.wait() == 1, launch.stderr
    assert 'timeout: 2 s wall time waiting for mission/done' in launch.stderr
