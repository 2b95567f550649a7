"""Lockstep sim time (docs/lockstep.md) on the real node graph.

* Determinism: the demo graph recorded twice in lockstep gives the same bag, topic by topic
  (count and payload bytes; wall time aside), also when the second run shares the machine with
  two busy loops.
* A node that hangs (SIGSTOP) stops the barrier only for ``lockstep_timeout``: the arena names
  it and ``fma launch`` stops the graph with exit 1; with ``--lockstep-drop-stalled`` a node
  killed mid-run is dropped from the barrier and the graph runs on to the end.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
import yaml

from fma_sim.bag.compare import compare

pytestmark = [pytest.mark.integration, pytest.mark.timeout(400)]
FMA = str(Path(sys.executable).parent / 'fma')


def _launch(root: Path, *args: str, **popen) -> subprocess.Popen:
    return subprocess.Popen([FMA, 'launch', *args], cwd=root, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, **popen)


def test_demo_is_bit_identical_in_lockstep_even_beside_busy_loops(repo_root, tmp_path):
    bags = []
    for run in range(2):
        busy = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
                for _ in range(2 if run else 0)]
        try:
            bag = tmp_path / f'run{run}'
            out = subprocess.run([FMA, 'launch', 'config/launch/demo.yaml', '--lockstep',
                                  '--record', str(bag), '--quiet'], cwd=repo_root,
                                 capture_output=True, text=True, timeout=300)
        finally:
            for p in busy:
                p.kill()
                p.wait()
        assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
        assert 'mission/done' in out.stdout + out.stderr
        bags.append(bag)
    verdicts = dict(compare(*bags))
    assert {'/cf1/truth/odom', '/cf1/imu', '/mocap/cf1/pose', '/cf1/estimate/odom', '/cf1/cmd',
            '/cf1/radio/cmd', '/fma/events', '/clock'} <= set(verdicts)
    differ = {t: v for t, v in verdicts.items() if v != 'same'}
    assert not differ, differ


def _graph_file(tmp_path: Path, root: Path, **arena: object) -> Path:
    launch = {'params': [str(root / 'config/params/sim.yaml'),
                         str(root / 'config/params/control.yaml')],
              'nodes': [{'package': 'fma_sim', 'executable': 'arena', 'parameters': arena},
                        {'package': 'fma_sim', 'executable': 'mocap'},
                        {'package': 'fma_sim', 'executable': 'radio'},
                        {'package': 'fma_estimator', 'executable': 'mocap_estimator'},
                        {'package': 'fma_planner', 'executable': 'controller'}]}
    path = tmp_path / 'graph.yaml'
    path.write_text(yaml.safe_dump(launch))
    return path


def _node_pid(launcher: subprocess.Popen, name: str) -> int:
    for child in psutil.Process(launcher.pid).children(recursive=True):
        if any(part.endswith(f'/{name}') for part in child.cmdline()[:3]):
            return child.pid
    raise AssertionError(f'no {name} process under the launcher')


def _wait_line(launcher: subprocess.Popen, text: str, timeout: float) -> list[str]:
    lines, deadline = [], time.monotonic() + timeout
    for line in launcher.stdout:
        lines.append(line)
        if text in line or time.monotonic() > deadline:
            break
    return lines


def test_a_hanging_node_is_named_and_the_graph_stops_with_exit_1(repo_root, tmp_path):
    path = _graph_file(tmp_path, repo_root, lockstep_timeout=2.0)
    launcher = _launch(repo_root, str(path), '--lockstep', '--duration', '600')
    try:
        lines = _wait_line(launcher, 'starting', 90)
        lines += _wait_line(launcher, 'asleep until', 60)    # sim time is running
        pid = _node_pid(launcher, 'mocap_estimator')
        os.kill(pid, signal.SIGSTOP)
        try:
            rest, _ = launcher.communicate(timeout=120)
        finally:
            os.kill(pid, signal.SIGCONT) if psutil.pid_exists(pid) else None
    finally:
        if launcher.poll() is None:
            launcher.kill()
    text = ''.join(lines) + rest
    assert launcher.returncode == 1, text[-3000:]
    assert 'lockstep stalled' in text and '/mocap_estimator' in text, text[-3000:]


def test_a_dead_node_is_dropped_from_the_barrier_on_request(repo_root, tmp_path):
    path = _graph_file(tmp_path, repo_root, lockstep_timeout=1.0)
    launcher = _launch(repo_root, str(path), '--lockstep', '--lockstep-drop-stalled',
                       '--duration', '20')
    try:
        lines = _wait_line(launcher, 'asleep until', 90)
        os.kill(_node_pid(launcher, 'mocap_estimator'), signal.SIGKILL)
        rest, _ = launcher.communicate(timeout=180)
    finally:
        if launcher.poll() is None:
            launcher.kill()
    text = ''.join(lines) + rest
    assert 'dropped from the barrier' in text, text[-3000:]
    assert '20 s of sim time done' in text, text[-3000:]
