"""The project's fault campaign (``fma campaign faults``), one fault of every kind, against the
blind-hover graph: no node crashes, no bad parameter accepted, every fault window taken, the
bad messages refused (counted on /diagnostics, the radio's too)."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.integration, pytest.mark.timeout(300)]
FMA = str(Path(sys.executable).parent / 'fma')


def test_one_fault_of_every_kind(repo_root, tmp_path):
    from fma_sim.fault_campaign import KINDS

    n = len(KINDS)
    r = subprocess.run([FMA, 'campaign', 'faults', '--faults', str(n), '--output',
                        str(tmp_path / 'bag'), '--json', str(tmp_path / 'faults.json')],
                       cwd=repo_root, capture_output=True, text=True, timeout=280)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert r.stdout.startswith(f'faults: {n} over ') and 'node crashes: 0;' in r.stdout
    assert f'faults {n}/{n}' in r.stderr                                # progress
    f = json.loads((tmp_path / 'faults.json').read_text())
    assert f['faults'] == n and f['node_crashes'] == 0 and f['graph_alive_at_end']
    assert f['bad_parameters_accepted'] == [] and f['bad_parameters_unanswered'] == 0
    assert f['fault_windows_refused'] == []
    assert f['bad_messages']['controller']['counted'] >= 1
    assert f['bad_messages']['radio']['counted'] >= 1
    assert f['watchdog_switch_latency_cycles']['radio_dropouts'] == 1
    # floor contacts and the distance from the hover point are reported, not asserted: on a
    # loaded machine the graph's own timing (not the faults) decides them


def test_campaign_arguments_are_checked_before_any_node(repo_root, tmp_path):
    for args, text in ((['--faults', '0'], '--faults must be >= 1'),
                       (['--spacing', '0'], '--spacing must be > 0'),
                       (['--launch', 'nowhere.yaml'], 'nowhere.yaml not found')):
        r = subprocess.run([FMA, 'campaign', 'faults', *args], cwd=repo_root,
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and text in r.stderr and 'Traceback' not in r.stderr, r.stderr
    h = subprocess.run([FMA, 'campaign', 'faults', '--help'], capture_output=True, text=True)
    assert h.returncode == 0 and 'watchdog' in h.stdout
