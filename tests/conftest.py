"""Test isolation: every pytest worker gets its own DDS domain, localhost-only discovery
and its own ROS log directory, so parallel runs never cross-talk or leave loopback."""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
VENV_BIN = Path(sys.executable).parent


def _domain_for(worker_id: str) -> int:
    idx = 0 if worker_id == 'master' else int(worker_id.lstrip('gw'))
    base = int(os.environ.get('TEST_ROS_DOMAIN_BASE', str(20 + (os.getpid() % 40))))
    return base + idx   # stays <= 101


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
