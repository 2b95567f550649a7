"""The viz node refuses unusable settings with one clear line and exit status 2."""
from __future__ import annotations

import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.integration
VIZ = Path(sys.executable).parent.parent / 'lib' / 'fma_sim' / 'viz'


def _run(repo_root, *params: str) -> subprocess.CompletedProcess:
    args = [sys.executable, str(VIZ), '--ros-args']
    for p in params:
        args += ['-p', p]
    return subprocess.run(args, capture_output=True, text=True, timeout=60, cwd=repo_root)


@pytest.mark.timeout(120)
def test_port_in_use_missing_world_and_bad_rate_are_refused(repo_root):
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        busy = _run(repo_root, f'port:={s.getsockname()[1]}')
    assert busy.returncode == 2 and 'cannot serve Foxglove' in busy.stderr
    assert 'Address already in use' in busy.stderr
    missing = _run(repo_root, 'world_file:=config/worlds/nope.yaml')
    assert missing.returncode == 2 and "world_file 'config/worlds/nope.yaml' not found" in missing.stderr
    rate = _run(repo_root, 'rate_hz:=0.0')
    assert rate.returncode == 2 and 'rate_hz' in rate.stderr
    for r in (busy, missing, rate):
        assert 'Traceback' not in r.stderr
