"""One ROS_DOMAIN_ID per worker process for trials that start node graphs.

A worker locks the first free id of the range (lock files under the temp directory, held for
the life of the process), so workers of one or several campaigns never share a DDS domain.
"""
from __future__ import annotations

import fcntl
import os
import tempfile
from pathlib import Path

DEFAULT_RANGE = (102, 232)      # above the 10..100 of the test suite
_held: list = []


def claim_domain(domains: tuple[int, int] | None) -> int:
    """Lock a free domain id of ``domains`` and set ROS_DOMAIN_ID (loopback discovery only)."""
    if _held:
        return int(os.environ['ROS_DOMAIN_ID'])
    lo, hi = domains or DEFAULT_RANGE
    lock_dir = Path(tempfile.gettempdir()) / 'fma_campaign_domains'
    lock_dir.mkdir(exist_ok=True)
    for domain in range(lo, hi + 1):
        handle = (lock_dir / f'{domain}.lock').open('w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        _held.append(handle)
        os.environ['ROS_DOMAIN_ID'] = str(domain)
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        os.environ.pop('ROS_LOCALHOST_ONLY', None)
        return domain
    raise RuntimeError(f'no free ROS domain id in {lo}-{hi} for another graph worker')


def own_domain() -> int:
    """The ROS domain of a benchmark or tool that starts graphs: ROS_DOMAIN_ID if the user set one,
    else a locked free id of the campaign range (never one of the test suite's 10..100).

    Either way discovery stays on loopback.
    """
    if os.environ.get('ROS_DOMAIN_ID', '').strip():
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        os.environ.pop('ROS_LOCALHOST_ONLY', None)
        return int(os.environ['ROS_DOMAIN_ID'])
    return claim_domain(None)
