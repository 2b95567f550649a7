"""`fma inject` against real nodes: mocap stops for exactly the window (to the frame: the owner
times it), radio commands stop,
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
from sensor_msgs.msg import Joy

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, seconds
from fma_sim.bag import read_messages
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = [pytest.mark.integration, pytest.mark.timeout(240)]
FMA = str(Path(sys.executable).parent / 'fma')
FRAME = 0.005                    # 200 Hz mocap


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


def window_of(events, source: str, kind: str) -> tuple[float, float]:
    """The newest window ``fma inject`` scheduled (``phase: scheduled``): (from, until)."""
    e = [e for e in events if e.source == source and e.kind == kind
         and e.values.get('phase') == 'scheduled'][-1]
    return float(e.values['from']), float(e.values['until'])


def assert_exact_window(stamps: np.ndarray, start: float, until: float, owner_events) -> None:
    """No capture stamp inside [start, until); the frames right before and right at the end
    are there: the window lasted exactly (until - start) / 5 ms mocap frames. The owner
    announced its start and end stamped at the window's own times."""
    inside = stamps[(stamps >= start - 1e-9) & (stamps < until - 1e-9)]
    assert inside.size == 0, f'{inside.size} frames inside the window'
    before = stamps[stamps < start - 1e-9].max()
    after = stamps[stamps >= until - 1e-9].min()
    assert before == pytest.approx(start - FRAME, abs=1e-6), (before, start)
    assert after == pytest.approx(until, abs=1e-6), (after, until)
    lost = round((after - before) / FRAME) - 1
    assert lost == round((until - start) / FRAME)
    phases = {e.values['phase']: e.stamp for e in owner_events}
    assert phases['start'] == pytest.approx(start, abs=1e-9)
    assert phases['end'] == pytest.approx(until, abs=1e-9)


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
    # this test is the offboard controller, publishing at wall-clock rates: lockstep at <= 1x
    with NodeGraph(['arena', 'mocap', 'radio'], workdir=repo_root, rate=1.0,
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

            def capture_stamps() -> np.ndarray:
                return np.array([seconds(m.header.stamp) for m in probe.messages(poses)])

            def sim_now() -> float:
                return seconds(probe.messages('/clock')[-1].clock)

            def all_events():
                return [e for m in probe.messages(events) for e in msg_to_events(m)]

            def mocap_window(kind: str, body: str):
                return [e for e in all_events() if e.source == 'mocap' and e.kind == kind
                        and e.body == body]

            # mocap dropout of cf1: owner-timed, exactly 200 frames for 1.000 s
            r = fma('inject', 'mocap-dropout', '--vehicle', 'cf1', '--duration', '1.0',
                    '--start-in', '0.2')
            assert r.returncode == 0, r.stderr
            probe.wait_for(lambda: [e for e in all_events() if e.source == 'inject'], 10,
                           'the inject event')
            start, until = window_of(all_events(), 'inject', 'mocap_dropout')
            assert until - start == pytest.approx(1.0, abs=1e-9)
            probe.wait_for(lambda: capture_stamps()[-1] > until + 0.3 and
                           len(mocap_window('outage_window', 'cf1')) >= 2, 30,
                           'mocap back after the window')
            assert_exact_window(capture_stamps(), start, until,
                                mocap_window('outage_window', 'cf1'))

            # mocap outage: everything stops for the window (target '*')
            r = fma('inject', 'mocap-outage', '--duration', '0.5')
            assert r.returncode == 0, r.stderr
            probe.wait_for(lambda: len([e for e in all_events() if e.kind == 'mocap_outage'])
                           >= 1, 10, 'the inject event')
            start, until = window_of(all_events(), 'inject', 'mocap_outage')
            probe.wait_for(lambda: capture_stamps()[-1] > until + 0.3 and
                           len(mocap_window('outage_window', '')) >= 2, 30, 'mocap back')
            assert_exact_window(capture_stamps(), start, until, mocap_window('outage_window', ''))

            # radio command channel down: no command reaches the vehicle in the window
            sim = SimStamps(probe)
            t_before = seconds(probe.messages('/clock')[-1].clock)
            r = fma('inject', 'radio-dropout', '--channel', 'command', '--duration', '0.6')
            assert r.returncode == 0, r.stderr
            t_end = seconds(probe.messages('/clock')[-1].clock)
            probe.wait_for(lambda: sim.of(radio_cmd).size and sim.of(radio_cmd)[-1] > t_end + 0.3,
                           10, 'commands back')
            probe.wait_for(lambda: len([e for e in all_events() if e.source == 'radio'
                                        and e.kind == 'command_down_window']) >= 2, 10,
                           'the radio window')
            radio_gaps = [g for g in gaps(sim.of(radio_cmd), 0.2) if g[0] >= t_before]
            # the slots inside the window send nothing (20 ms slots; arrival times read
            # through /clock at 5 ms resolution)
            assert radio_gaps and max(g[1] for g in radio_gaps) == pytest.approx(0.62, abs=0.03)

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

            # a propeller window: the arena fails and restores it at the steps of its times
            r = fma('inject', 'propeller-failure', '--vehicle', 'cf1', '--props', '2',
                    '--duration', '0.5')
            assert r.returncode == 0, r.stderr
            probe.wait_for(lambda: len(arena_events()) >= 4, 10, 'propeller window events')
            start, until = window_of(all_events(), 'inject', 'propeller_failure')
            fail, back = arena_events()[-2:]
            assert (fail.values['failed'], back.values['failed']) == ('2', 'none')
            assert (fail.stamp, back.stamp) == (pytest.approx(start, abs=1e-9),
                                                pytest.approx(until, abs=1e-9))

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
    for expected in (('inject', 'mocap_dropout', 'scheduled'), ('mocap', 'outage_window', 'start'),
                     ('mocap', 'outage_window', 'end'), ('inject', 'mocap_outage', 'scheduled'),
                     ('inject', 'radio_dropout', 'scheduled'),
                     ('radio', 'command_down_window', 'end'),
                     ('inject', 'propeller_failure', 'start'), ('arena', 'propeller_failure', '')):
        assert expected in names, f'{expected} not in the bag: {names}'
