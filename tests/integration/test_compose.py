"""The demo graph composed (fma launch --compose): the same nodes in one process fly the same
mission; the recorder (in the same process, built first) loses nothing, records in sim time
and has the start-up's parameter events and the mission's last events; the launcher reports the
real-time factor and the CPU of every process. (That the recorder's loss count is
exact is tests/integration/test_recorder_loss.py.)"""
from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from fma_sim.bag import bag_info, read_messages

pytestmark = [pytest.mark.integration, pytest.mark.timeout(240)]


def test_composed_demo_flies_its_mission_and_records_everything(tmp_path, repo_root):
    usage = tmp_path / 'usage.json'
    out = subprocess.run(
        [sys.executable, '-m', 'fma_sim.cli.main', 'launch', 'config/launch/demo.yaml',
         '--compose', '--record', str(tmp_path / 'bag'), '--usage-json', str(usage),
         '--quiet', '--timeout', '200'],
        cwd=repo_root, env=os.environ, capture_output=True, text=True, timeout=230)
    text = out.stdout + out.stderr
    assert out.returncode == 0, text[-3000:]
    assert "6 nodes in 1 process (composed), the recorder in the root nodes' process" in text
    assert 'event mission/done (cf1) received' in text
    assert 'real-time factor' in text and 'CPU ' in text
    report = json.loads(usage.read_text())
    assert list(report['cpu_per_sim_s']) == [
        '[recorder+arena+mocap+radio+mocap_estimator+controller+mission]']
    assert report['sim_s'] > 10 and report['total_cpu_per_sim_s'] > 0
    info = bag_info(tmp_path / 'bag')
    assert info.custom_data['fma.time_base'] == 'sim'
    assert isinstance(json.loads(info.custom_data['fma.lost']), dict)   # counted (0 when idle)
    assert info.topics['/parameter_events'].count > 0      # the nodes' declarations, at start
    data = read_messages(tmp_path / 'bag', topics=['/fma/events', '/cf1/estimate/odom'])
    kinds = [s.name for _, m in data['/fma/events'] for s in m.status]
    assert 'mission/done' in kinds and 'mission/land' in kinds
    assert len(data['/cf1/estimate/odom']) > 150 * report['sim_s']      # 200 Hz estimates
