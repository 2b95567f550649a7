"""`fma scenario run`: the shipped hover scenario on today's nodes: events at their sim times,
the fault window in the bag, a metrics summary JSON."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fma_msgs_py.conversions import msg_to_events
from fma_sim.bag import read_messages

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]
FMA = str(Path(sys.executable).parent / 'fma')


def test_hover_dropout_scenario_runs_and_summarises(repo_root, tmp_path):
    bag = tmp_path / 'run'
    r = subprocess.run([FMA, 'scenario', 'run', 'config/scenarios/hover_dropout_sample.yaml',
                        '-o', str(bag), '--quiet'], cwd=repo_root, capture_output=True,
                       text=True, timeout=280, env=dict(os.environ))
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-2000:]
    summary = json.loads((tmp_path / 'run-summary.json').read_text())
    assert summary['launch_exit'] in (0, 130)
    events = summary['events']
    assert [e['event'] for e in events] == ['setpoint cf1 [0.0, 0.0, 1.0]', 'fault mocap-dropout',
                                            'fault mocap-dropout end']
    assert all(e['ok'] for e in events)
    for e in events:     # on time (sim seconds; a loaded CPU makes the service calls slower)
        assert 0.0 <= e['applied_s'] - e['at'] < 0.25, e
    metrics = {(m['metric'], m['options'].get('from')): m['result'] for m in summary['metrics']}
    assert metrics[('hover_error', 3.0)]['rms_m'] < 0.1, metrics   # took off, hovers at 1 m
    # the fault's gap is the long one (a CPU-starved mocap may also miss a few frames)
    gap = max(metrics[('mocap_gaps', None)]['gaps'], key=lambda g: g['length_s'])
    # mocap stops between the start request and its reply, and comes back between the end
    # request and its reply (one 5 ms frame of slack each): exactly the window that was set
    start, end = events[1], events[2]
    # the requested window: the duration, to the client's scheduling on a loaded CPU
    assert end['requested_s'] - start['requested_s'] == pytest.approx(0.5, abs=0.05)
    assert start['requested_s'] - 0.006 <= gap['after_s'] <= start['applied_s']
    assert end['requested_s'] <= gap['after_s'] + gap['length_s'] <= end['applied_s'] + 0.006
    names = {(e.source, e.kind) for _, m in read_messages(bag, ['/fma/events'])['/fma/events']
             for e in msg_to_events(m)}
    assert {('scenario', 'mocap_dropout'), ('mocap', 'occluded')} <= names
