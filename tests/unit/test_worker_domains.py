"""ROS domains of graph workers and benchmarks: locked, outside the test suite's range."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from fma_sim.campaign import worker_domains

_CHILD = ('import os; from fma_sim.campaign.worker_domains import own_domain; '
          'print(own_domain(), os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"])')


def _run_child(env: dict) -> tuple[int, str]:
    out = subprocess.run([sys.executable, '-c', _CHILD], env=env, capture_output=True,
                         text=True, check=True).stdout.split()
    return int(out[0]), out[1]


def test_own_domain_keeps_the_users_domain_and_loopback() -> None:
    env = dict(os.environ, ROS_DOMAIN_ID='42')
    env.pop('ROS_AUTOMATIC_DISCOVERY_RANGE', None)
    assert _run_child(env) == (42, 'LOCALHOST')


def test_own_domain_claims_a_locked_id_above_the_test_range() -> None:
    env = dict(os.environ)
    env.pop('ROS_DOMAIN_ID', None)
    domain, scope = _run_child(env)
    lo, hi = worker_domains.DEFAULT_RANGE
    assert lo <= domain <= hi and domain > 100 and scope == 'LOCALHOST'


def test_two_claims_in_one_process_get_the_same_id(monkeypatch: pytest.MonkeyPatch) -> None:
    held = list(worker_domains._held)
    try:
        monkeypatch.delenv('ROS_DOMAIN_ID', raising=False)
        monkeypatch.setattr(worker_domains, '_held', [])
        first = worker_domains.claim_domain((233, 240))
        assert worker_domains.claim_domain((233, 240)) == first
        assert 233 <= first <= 240
    finally:
        for handle in worker_domains._held:
            handle.close()
        worker_domains._held[:] = held
