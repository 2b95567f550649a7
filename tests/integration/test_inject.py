"""`fma inject` against real nodes: mocap stops for exactly the window, radio commands stop,
propellers fail and come back, bad arguments are refused, every fault is in the bag."""
from __future__ import annotations

import bisect
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Joy

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, seconds
from fma_sim.bag import read_messages
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = [pytest.mark.integration, pytest.mark.timeout(240)]
FMA = str(Path(sys.executable).parent / 'fma')


def fma(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([FMA, *args], capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ))


class SimStamps:
    """Sim time at which each message of a topic reached the probe (from the /clock record)."""

    def __init__(self, probe: Probe) -> None:
        self.probe = probe

    def of(self, topic: str) -> np.ndarray:
        with self.probe.lock:
            clock = [(w, seconds(m.clock)) for w, m in self.probe.records['/clock']]
            arrivals = [w for w, _ in self.probe.records[topic]]
        walls = [w for w, _ in clock]
        out = []
        for w in arrivals:
            i = bisect.bisect_right(walls, w) - 1
            if i >= 0:
                out.append(clock[i][1])
        return np.array(out)


def gaps(stamps: np.ndarray, longer_than: float) -> list[tuple[float, float]]:
    d = np.diff(stamps)
    return [(float(stamps[i]), float(d[i])) for i in np.nonzero(d > longer_than)[0]]


def start_recorder(bag: Path) -> subprocess.Popen:
    proc = subprocess.Popen([FMA, 'record', '-o', str(bag), '/mocap/cf1/pose', '/cf1/radio/cmd',
                             '/fma/events', '/clock'], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, env=dict(os.environ))
    for line in proc.stdout:
        if ' ready in ' in line:
            threading.Thread(target=proc.stdout.read, daemon=True).start()
            return proc
    raise AssertionError('fma record did not start')


def test_inject_faults_change_what_the_graph_sees_and_land_in_the_bag(repo_root, tmp_path):
    bag = tmp_path / 'bag'
    with NodeGraph(['arena', 'mocap', 'radio'], workdir=repo_root,
                   overrides={'arena': {'start_delay': 0.0}}):
        recorder = start_recorder(bag)
        probe = Probe('inject_probe')
        stop = threading.Event()
        try:
            poses = probe.record(topics.MOCAP_POSE, vehicle='cf1')
            radio_cmd = probe.record(topics.RADIO_COMMAND, vehicle='cf1')
            events = probe.record(topics.EVENTS)
            probe.record(topics.CLOCK)
            cmd = probe.publisher(topics.COMMAND, vehicle='cf1')

            def commands() -> None:          # an offboard controller at ~100 Hz
                while not stop.is_set():
                    cmd.publish(Joy(axes=[0.0, 0.0, 0.0, 0.0], buttons=[0, 0]))
                    time.sleep(0.01)
            threading.Thread(target=commands, daemon=True).start()
            probe.wait_for(lambda: len(probe.messages(poses)) > 100 and
                           len(probe.messages(radio_cmd)) > 20, 30, 'mocap poses and commands')

            # mocap dropout of cf1: capture stamps stop for exactly the window
            r = fma('inject', 'mocap-dropout', '--vehicle', 'cf1', '--duration', '1.0',
                    '--start-in', '0.2')
            assert r.returncode == 0, r.stderr
            probe.wait_for(lambda: seconds(probe.messages(poses)[-1].header.stamp) >
                           seconds(probe.messages('/clock')[-1].clock) - 0.1 and
                           len(gaps(np.array([seconds(m.header.stamp) for m in
                                              probe.messages(poses)]), 0.1)) == 1, 10,
                           'mocap back after the dropout')
            stamps = np.array([seconds(m.header.stamp) for m in probe.messages(poses)])
            (gap_start, gap), = gaps(stamps, 0.1)
            assert gap - 0.005 == pytest.approx(1.0, abs=0.015)     # window, to 3 frames
            inject = [e for m in probe.messages(events) for e in msg_to_events(m)
                      if e.source == 'inject' and e.kind == 'mocap_dropout']
            assert [e.values['phase'] for e in inject] == ['start', 'end']
            assert inject[1].stamp - inject[0].stamp == pytest.approx(1.0, abs=0.01)
            assert gap_start == pytest.approx(inject[0].stamp, abs=0.015)

            # mocap outage: everything stops for the window
            r = fma('inject', 'mocap-outage', '--duration', '0.5')
            assert r.returncode == 0, r.stderr
            probe.wait_for(lambda: len(gaps(np.array([seconds(m.header.stamp) for m in
                                                      probe.messages(poses)]), 0.1)) == 2
                           and seconds(probe.messages(poses)[-1].header.stamp) > gap_start + 1.5,
                           10, 'mocap back after the outage')
            stamps = np.array([seconds(m.header.stamp) for m in probe.messages(poses)])
            assert gaps(stamps, 0.1)[1][1] - 0.005 == pytest.approx(0.5, abs=0.015)

            # radio command channel down: no command reaches the vehicle in the window
            sim = SimStamps(probe)
            t_before = seconds(probe.messages('/clock')[-1].clock)
            r = fma('inject', 'radio-dropout', '--channel', 'command', '--duration', '0.6')
            assert r.returncode == 0, r.stderr
            t_end = seconds(probe.messages('/clock')[-1].clock)
            probe.wait_for(lambda: sim.of(radio_cmd).size and sim.of(radio_cmd)[-1] > t_end + 0.3,
                           10, 'commands back')
            radio_gaps = [g for g in gaps(sim.of(radio_cmd), 0.2) if g[0] >= t_before]
            assert len(radio_gaps) == 1 and radio_gaps[0][1] == pytest.approx(0.6, abs=0.06)

            # propeller failure and restore, through the arena's parameter
            r = fma('inject', 'propeller-failure', '--vehicle', 'cf1', '--props', '1', '3')
            assert r.returncode == 0, r.stderr
            r = fma('inject', 'propeller-restore', '--vehicle', 'cf1')
            assert r.returncode == 0, r.stderr

            def arena_events():
                return [e for m in probe.messages(events) for e in msg_to_events(m)
                        if e.source == 'arena' and e.kind == 'propeller_failure']
            probe.wait_for(lambda: len(arena_events()) >= 2, 10, 'propeller events')
            assert [e.values['failed'] for e in arena_events()[-2:]] == ['1,3', 'none']

            # refused before anything changes, with the known names
            r = fma('inject', 'mocap-dropout', '--vehicle', 'cf9', '--duration', '1')
            assert r.returncode == 2 and "unknown vehicle 'cf9' (mocap tracks: cf1)" in r.stderr
            r = fma('inject', 'propeller-failure', '--vehicle', 'cf9', '--props', '1')
            assert r.returncode == 2 and 'the arena has: cf1' in r.stderr
            r = fma('inject', 'radio-loss', '--probability', '1.5')
            assert r.returncode == 2 and 'probability must be in [0, 1]' in r.stderr
            assert 'Traceback' not in r.stderr
        finally:
            stop.set()
            probe.close()
            recorder.send_signal(signal.SIGINT)
            recorder.wait(timeout=30)
    data = read_messages(bag, ['/fma/events'])
    names = [(e.source, e.kind, e.values.get('phase', '')) for _, m in data['/fma/events']
             for e in msg_to_events(m)]
    for expected in (('inject', 'mocap_dropout', 'start'), ('inject', 'mocap_dropout', 'end'),
                     ('inject', 'mocap_outage', 'start'), ('inject', 'radio_dropout', 'end'),
                     ('inject', 'propeller_failure', 'start'), ('arena', 'propeller_failure', ''),
                     ('mocap', 'occluded', ''), ('mocap', 'outage', ''),
                     ('radio', 'command_down', '')):
        assert expected in names, f'{expected} not in the bag: {names}'
