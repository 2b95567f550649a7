"""The project's fault campaign (bench/fault_campaign.py), one fault of every kind, against the
blind-hover graph: no node crashes, no bad parameter accepted, the bad messages are refused
(counted on /diagnostics) and the vehicle stays in the air and near its hover point."""
from __future__ import annotations

import sys

import pytest

pytestmark = pytest.mark.integration


def test_one_fault_of_every_kind(repo_root, tmp_path):
    sys.path.insert(0, str(repo_root / 'bench'))
    import fault_campaign

    n = len(fault_campaign.KINDS)
    r = fault_campaign.run(n, 0.15, tmp_path / 'bag')
    print(r)
    assert r['faults'] == n and r['node_crashes'] == 0 and r['graph_alive_at_end']
    assert r['bad_parameters_accepted'] == [] and r['bad_parameters_unanswered'] == 0
    assert r['bad_messages']['controller']['counted'] >= 1
    assert r['unintended_floor_contacts'] == 0
    assert r['max_distance_from_hover_m'] < 1.0
