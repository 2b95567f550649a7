"""Test isolation: every pytest worker gets its own DDS domain, localhost-only discovery
and its own ROS log directory, so parallel runs never cross-talk or leave loopback."""
from __future__ import annotations

import fcntl
import os
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.executable).parent


_held_locks: list = []


def _domain_for(worker_id: str) -> int:
    """A DDS domain no other test process on this machine is using.

    With ``TEST_ROS_DOMAIN_BASE`` set, worker N takes base + N. Otherwise each worker takes
    the first domain in 10..100 whose lock file it can lock (held for the whole session), so
    several pytest runs on one machine never share a domain.
    """
    idx = 0 if worker_id == 'master' else int(worker_id.lstrip('gw'))
    if 'TEST_ROS_DOMAIN_BASE' in os.environ:
        return int(os.environ['TEST_ROS_DOMAIN_BASE']) + idx     # keep it <= 101
    lock_dir = Path(tempfile.gettempdir()) / 'fma_test_domains'
    lock_dir.mkdir(exist_ok=True)
    start = (os.getpid() + idx * 7) % 91
    for k in range(91):
        domain = 10 + (start + k) % 91
        handle = (lock_dir / f'{domain}.lock').open('w')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        _held_locks.append(handle)
        return domain
    raise RuntimeError('no free ROS domain in 10..100 (too many concurrent test runs)')


@pytest.fixture(scope='session', autouse=True)
def ros_isolation(worker_id: str):
    os.environ['ROS_DOMAIN_ID'] = str(_domain_for(worker_id))
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_LOCALHOST_ONLY', None)
    os.environ['ROS_LOG_DIR'] = tempfile.mkdtemp(prefix=f'fma_ros_log_{worker_id}_')
    os.environ['PYTHONUNBUFFERED'] = '1'
    os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(ROOT / 'config' / 'fastdds_test_profile.xml')
    os.environ['PATH'] = f'{VENV_BIN}{os.pathsep}{os.environ.get("PATH", "")}'
    os.environ['AMENT_PREFIX_PATH'] = str(VENV_BIN.parent)
    yield


@pytest.fixture
def repo_root() -> Path:
    return ROOT


def pytest_collection_modifyitems(config, items) -> None:
    """Integration tests (real node graphs) all run on one xdist worker, one after another
    (`--dist loadgroup`): two graphs at once on a 2-core machine starve each other's
    processes, which shows up as sim-time jitter, while the unit tests fill the other worker."""
    for item in items:
        if 'integration' in item.path.parts:
            item.add_marker(pytest.mark.xdist_group('node_graphs'))
