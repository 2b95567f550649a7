"""Record a live run with `fma record`, replay it with `fma replay`, re-record: the same topics,
counts and payload bytes. A recorder killed with SIGKILL leaves a bag `fma bag info` reads."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml

from fma_sim.bag.source import BagSource
from fma_sim.cli.ament import find_executable
from fma_sim.graph import NodeGraph

pytestmark = [pytest.mark.integration, pytest.mark.timeout(240)]
FMA = str(Path(sys.executable).parent / 'fma')
NOT_RECORDED = '^/(rosout|parameter_events|cf1/imu|clock)$'    # imu: 800 Hz, kept out for speed


def start_record(bag: Path, *extra: str) -> subprocess.Popen:
    proc = subprocess.Popen([FMA, 'record', '-o', str(bag), '--exclude', NOT_RECORDED, *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            env=dict(os.environ))
    for line in proc.stdout:
        if ' ready in ' in line:
            threading.Thread(target=proc.stdout.read, daemon=True).start()
            return proc
    raise AssertionError('fma record did not start')


def stop(proc: subprocess.Popen) -> None:
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)


def payloads(bag: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {}
    source = BagSource(bag, verify=True)
    assert source.recovery is None
    for topic in source.topics:
        out[topic] = []
    for topic, _, data in source.messages():
        out[topic].append(data)
    return out


def wait_for_messages(bag: Path, minimum: int, timeout: float = 30) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        meta = bag / 'metadata.yaml'
        if meta.is_file():
            info = yaml.safe_load(meta.read_text())['rosbag2_bagfile_information']
            if info['message_count'] >= minimum:
                return
        time.sleep(0.1)
    raise AssertionError(f'fewer than {minimum} messages recorded in {timeout:g} s')


def test_record_replay_rerecord_gives_the_same_bag(repo_root, tmp_path):
    first, second = tmp_path / 'live', tmp_path / 'again'
    with NodeGraph(['arena', 'mocap', 'radio', 'mocap_estimator'], workdir=repo_root,
                   overrides={'arena': {'start_delay': 0.0}}):
        rec = start_record(first)
        wait_for_messages(first, 3000)
        stop(rec)
    live = payloads(first)
    assert {'/cf1/truth/odom', '/mocap/cf1/pose', '/cf1/estimate/odom', '/fma/events',
            '/cf1/rotors', '/diagnostics'} <= set(live)
    rec = start_record(second)
    try:
        r = subprocess.run([FMA, 'replay', str(first), '--clock', '--rate', '0.5',
                            '--wait-for-subscribers', '20'], capture_output=True, text=True,
                           timeout=120, env=dict(os.environ))
        assert r.returncode == 0, r.stdout + r.stderr
        time.sleep(0.5)                     # the last messages are in flight to the recorder
    finally:
        stop(rec)
    again = payloads(second)
    assert set(again) == set(live)
    for topic in live:
        assert len(again[topic]) == len(live[topic]), topic
        assert again[topic] == live[topic], f'{topic}: payload bytes differ'


def test_recorder_killed_with_sigkill_leaves_a_readable_bag(repo_root, tmp_path):
    bag = tmp_path / 'killed'
    exe = find_executable('fma_sim', 'recorder').path
    with NodeGraph(['arena', 'mocap'], workdir=repo_root,
                   overrides={'arena': {'start_delay': 0.0}}):
        proc = subprocess.Popen([str(exe), '--ros-args', '-p', f'output:={bag}',
                                 '-p', 'use_sim_time:=true', '-p', 'exclude:=^/rosout$'],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                env=dict(os.environ))
        try:
            wait_for_messages(bag, 2000)
        finally:
            proc.kill()                                  # SIGKILL: no close, no index
            proc.wait(timeout=10)
    assert proc.returncode == -signal.SIGKILL
    r = subprocess.run([FMA, 'bag', 'info', str(bag)], capture_output=True, text=True,
                       timeout=60, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert 'WARNING: unfinished bag: recovered' in r.stdout and '0 of those lost' in r.stdout
    source = BagSource(bag)
    assert source.recovery.recovered >= source.recovery.checkpoint_count >= 2000
    assert source.topics['/mocap/cf1/pose'].count > 0
    r = subprocess.run([FMA, 'replay', str(bag), '--rate', '20'], capture_output=True,
                       text=True, timeout=120, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    assert f'replay done: {source.recovery.recovered} messages' in r.stdout
