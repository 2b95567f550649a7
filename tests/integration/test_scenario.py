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
    assert [e['event'] for e in events] == ['setpoint cf1 [0.0, 0.0, 1.0]', 'fault mocap-dropout']
    assert all(e['ok'] for e in events)
    setpoint, fault = events
    assert setpoint['applied_s'] >= setpoint['at']     # client-timed: late on a loaded CPU
    # the fault is a window its owner times: handed over ahead of its start, in one call
    assert fault['window_s'] == [5.0, 5.5] and fault['applied_s'] < 5.0 and 'late_s' not in fault
    metrics = {(m['metric'], m['options'].get('from')): m['result'] for m in summary['metrics']}
    assert metrics[('hover_error', 3.0)]['rms_m'] < 0.1, metrics   # took off, hovers at 1 m
    # the fault's gap is the long one (a CPU-starved mocap may also miss a few frames): from
    # the frame before 5.0 s to the frame at 5.5 s, i.e. exactly 100 lost frames of 5 ms
    gap = max(metrics[('mocap_gaps', None)]['gaps'], key=lambda g: g['length_s'])
    assert gap['after_s'] == pytest.approx(4.995, abs=1e-6), gap
    assert gap['length_s'] == pytest.approx(0.505, abs=1e-6), gap
    names = {(e.source, e.kind) for _, m in read_messages(bag, ['/fma/events'])['/fma/events']
             for e in msg_to_events(m)}
    assert {('scenario', 'mocap_dropout'), ('mocap', 'outage_window')} <= names
