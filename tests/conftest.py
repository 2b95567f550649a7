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


def pytest_addoption(parser) -> None:
    parser.addini('fma_package', 'colcon test: collect only the unit tests of this ROS package '
                  '(src/<pkg>/setup.cfg sets it; see tests/package_owner.py)', default='')


def pytest_configure(config) -> None:
    """Under ``colcon test`` (run in ``src/<pkg>``), work from the repository root as
    ``make test`` does: tests name project files (``config/...``) relative to it."""
    if config.getini('fma_package'):
        os.chdir(ROOT)


def pytest_ignore_collect(collection_path: Path, config) -> bool | None:
    """Under ``colcon test`` of one package, skip the test files another package owns."""
    package = config.getini('fma_package')
    if package and collection_path.suffix == '.py' and collection_path.name.startswith('test_'):
        from package_owner import owning_package
        return owning_package(collection_path) != package or None
    return None


def pytest_collection_modifyitems(config, items) -> None:
    """Integration tests (real node graphs) all run on one xdist worker, one after another
    (`--dist loadgroup`): two graphs at once on a 2-core machine starve each other's
    processes, which shows up as sim-time jitter, while the unit tests fill the other worker."""
    for item in items:
        if 'integration' in item.path.parts:
            item.add_marker(pytest.mark.xdist_group('node_graphs'))
