"""Campaign reports are the same, number for number, for --workers 1, --workers 2 and --ray on
a local Ray cluster (``ray start --head`` on 127.0.0.1, two CPUs): the in-process catch
campaign and the P5 reset ensemble. Ray is the optional extra (requirements-ray.txt), which
``make test`` installs; without it (and outside CI) the Ray half is skipped."""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.timeout(600)
BIN = Path(sys.executable).parent


def _fma(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    r = subprocess.run([str(BIN / 'fma'), *args], capture_output=True, text=True, cwd=cwd,
                       timeout=timeout)
    assert r.returncode == 0, r.stdout + r.stderr
    return r


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


@pytest.fixture(scope='module')
def ray_cluster(tmp_path_factory):
    """A local Ray head (two worker CPUs) for this module; stopped by its own process."""
    if not os.environ.get('CI'):
        pytest.importorskip('ray', reason='pip install -r requirements-ray.txt (make test does)')
    port = _free_port()
    log = tmp_path_factory.mktemp('ray') / 'head.log'
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED='0')
    with log.open('w') as out:
        proc = subprocess.Popen([str(BIN / 'ray'), 'start', '--head', '--node-ip-address=127.0.0.1',
                                 f'--port={port}', '--num-cpus=2', '--include-dashboard=false',
                                 '--disable-usage-stats', '--block'],
                                stdout=out, stderr=subprocess.STDOUT, env=env)
    deadline = time.monotonic() + 120
    while 'Ray runtime started' not in log.read_text():
        assert proc.poll() is None and time.monotonic() < deadline, log.read_text()
        time.sleep(0.5)
    yield f'127.0.0.1:{port}'
    proc.terminate()
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()


def _catch(repo_root: Path, out: Path, *campaign: str) -> dict:
    _fma('experiment', 'catch', '--throws', '3', '--seed', '7', '--output', str(out), *campaign,
         cwd=repo_root)
    report = json.loads((out / 'catch.json').read_text())
    assert (out / 'catch.png').stat().st_size > 10_000
    assert len((out / 'catch.results.jsonl').read_text().splitlines()) == 1 + 3
    report.pop('timing')                    # compute times: wall-clock measurements
    return report


def _ensemble(repo_root: Path, png: Path, *campaign: str) -> dict:
    r = _fma('experiment', 'reset-ensemble', '--rho', '1', '--instances', '60', '--chunk', '15',
             '--png', str(png), *campaign, cwd=repo_root)
    report = json.loads(r.stdout)
    report.pop('png')
    return report


def test_catch_and_reset_ensemble_reports_do_not_depend_on_where_trials_run(
        repo_root, tmp_path, ray_cluster):
    one = _catch(repo_root, tmp_path / 'c1', '--workers', '1')
    assert one['throws'] == 3 and one['caught'] >= 2 and one['catch_rate_interval'] == 'Wilson'
    assert [t['seed'] for t in one['per_throw']] == [7, 8, 9]
    assert one == _catch(repo_root, tmp_path / 'c2', '--workers', '2')
    assert one == _catch(repo_root, tmp_path / 'cr', '--ray', ray_cluster)
    e1 = _ensemble(repo_root, tmp_path / 'e1.png', '--workers', '1')
    assert e1['ensembles'][0]['instances'] == 60
    assert e1 == _ensemble(repo_root, tmp_path / 'e2.png', '--workers', '2')
    assert e1 == _ensemble(repo_root, tmp_path / 'er.png', '--ray', ray_cluster)


def test_resume_of_a_finished_campaign_runs_nothing_and_reports_the_same(repo_root, tmp_path):
    first = _catch(repo_root, tmp_path / 'c', '--workers', '1')
    lines = (tmp_path / 'c' / 'catch.results.jsonl').read_text()
    again = _catch(repo_root, tmp_path / 'c', '--workers', '2', '--resume')
    assert again == first             # and no trial ran again: the results file is unchanged
    assert (tmp_path / 'c' / 'catch.results.jsonl').read_text() == lines
    bad = subprocess.run([str(BIN / 'fma'), 'experiment', 'catch', '--throws', '4', '--seed', '7',
                          '--output', str(tmp_path / 'c'), '--resume'], capture_output=True,
                         text=True, cwd=repo_root, timeout=120)
    assert bad.returncode == 2 and 'belongs to another campaign' in bad.stdout
    assert bad.stdout.count('\n') == 1 and 'Traceback' not in bad.stdout + bad.stderr
