"""The ball catcher (P1 §9) on the real node graph: arena, mocap, radio, estimator, controller
and catcher as separate processes (config/launch/catch.yaml).

1. A default throw (seeded) is caught: the arena reports `catch` by cf1, the catcher planned
   at 50 Hz with per-cycle status (candidates, survivors, compute time, catch time).
2. A ball thrown away from the vehicle: `no_feasible_catch` (status and event), no trajectory
   is sent, the vehicle holds its hover (within 0.1 m horizontally).
3. NaN and stale ball points are refused with a logged reason; the node keeps running.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, point_stamped, seconds, xyz
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]
FMA = str(Path(sys.executable).parent / 'fma')
NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'catcher']
HOME = np.array([0.0, 0.0, 1.5])


def fma(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([FMA, *args], capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ))


def test_catcher_catches_a_default_throw_and_refuses_bad_input(repo_root):
    with NodeGraph.from_launch_file('config/launch/catch.yaml', NODES, workdir=repo_root,
                                    ready_timeout=90) as graph:
        probe = Probe('catch_probe')
        try:
            truth = probe.record(topics.TRUTH_ODOM, body='cf1')
            status = probe.record(topics.CATCHER_STATUS, vehicle='cf1')
            traj = probe.record(topics.TRAJECTORY, vehicle='cf1')
            events = probe.record(topics.EVENTS)
            estimate = probe.record(topics.BALL_ESTIMATE, body='ball1')

            def hovering() -> bool:
                msgs = probe.messages(truth)
                if not msgs:
                    return False
                p, v = xyz(msgs[-1].pose.pose.position), xyz(msgs[-1].twist.twist.linear)
                return np.linalg.norm(p - HOME) < 0.1 and np.linalg.norm(v) < 0.2

            def catcher_events(kind: str):
                return [e for m in probe.messages(events) for e in msg_to_events(m)
                        if e.source == 'catcher' and e.kind == kind]

            # the catcher sends the vehicle to its home point on start
            probe.wait_for(hovering, 60, 'cf1 hovering at the catcher home')

            # 1. a default throw is caught
            r = fma('throw', '--vehicle', 'cf1', '--seed', '3', '--wait', '5')
            assert r.returncode == 0, r.stdout + r.stderr
            assert r.stdout.splitlines()[1].startswith('catch: cf1 caught ball1'), r.stdout
            cycles = [{kv.key: kv.value for kv in m.status[0].values} | {'_': m.status[0].message}
                      for m in probe.messages(status)]
            planned = [c for c in cycles if c['_'] == 'planned']
            assert len(planned) >= 10, {c['_'] for c in cycles}
            assert int(planned[0]['candidates']) == 20 * 49 * 10        # early: 20 times
            assert all(int(c['candidates']) % 490 == 0 for c in planned)   # later: fewer
            assert all(0 < int(c['survivors']) <= int(c['evaluated']) for c in planned)
            assert all(0.0 < float(c['catch_time']) < 2.0 for c in planned)
            assert np.median([float(c['compute_ms']) for c in planned]) < 20.0
            assert len(probe.messages(traj)) >= len(planned) - 2
            assert catcher_events('tracking') and catcher_events('committed')
            assert probe.messages(estimate)

            # 2. thrown away from the vehicle: no feasible catch, the vehicle keeps its hover
            probe.wait_for(hovering, 60, 'cf1 back at home after the catch')
            time.sleep(1.0)
            sent = len(probe.messages(traj))
            r = fma('throw', '--vehicle', 'cf1', '--position', '1.5', '0', '1.2', '--velocity',
                    '5', '0', '4', '--wait', '5')
            assert r.returncode == 0 and 'ball_landed' in r.stdout, r.stdout + r.stderr
            probe.wait_for(lambda: catcher_events('no_feasible_catch'), 5, 'no_feasible_catch')
            assert len(probe.messages(traj)) == sent           # nothing sent for this throw
            after = [m for m in probe.messages(status)][-100:]
            assert 'no_feasible_catch' in {m.status[0].message for m in after}
            thrown_at = max(e.stamp for m in probe.messages(events) for e in msg_to_events(m)
                            if e.source == 'arena' and e.kind == 'throw')
            flight = [xyz(m.pose.pose.position) for m in probe.messages(truth)
                      if seconds(m.header.stamp) > thrown_at]
            assert len(flight) > 100
            # held its hover (no chase: a plan would move it by metres). The caught ball of
            # throw 1 leaves the net (0.3 N less on the 0.5 kg vehicle, off-centre), which
            # lifts and tips it a little until the controller's integral catches up.
            start = flight[0]
            assert max(np.linalg.norm(p[:2] - start[:2]) for p in flight) < 0.1
            assert max(abs(p[2] - start[2]) for p in flight) < 0.25

            # 3. NaN and stale ball points: refused, logged, the node keeps cycling
            pub = probe.publisher(topics.MOCAP_POINT, body='ball1')
            probe.wait_for(lambda: pub.get_subscription_count() >= 1, 10,
                           'the catcher subscribing to the probe')
            for _ in range(5):                                # best effort: send a few
                now = seconds(probe.messages(truth)[-1].header.stamp)
                pub.publish(point_stamped(now, [float('nan'), 0.0, 1.0]))
                pub.publish(point_stamped(now - 5.0, [0.0, 0.0, 1.0]))
                time.sleep(0.05)
            n = len(probe.messages(status))
            probe.wait_for(lambda: 'ball point has a non-finite value' in graph.output()
                           and 'ball point is stale' in graph.output(), 10, 'the warnings')
            probe.wait_for(lambda: len(probe.messages(status)) > n + 20, 10,
                           'status cycles after the bad points')
            assert graph.proc.poll() is None
            assert 'Traceback' not in graph.output()
        finally:
            probe.close()
