"""`ros2 run` layout: colcon build installs every node under lib/<pkg>/ and registers every
package in the ament index; the venv prefix (tools/ament_prefix.py) provides the same."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = sorted(p.name for p in (ROOT / 'src').iterdir() if (p / 'package.xml').is_file())
VENV = Path(sys.executable).parent.parent


def declared_executables(pkg: str) -> list[str]:
    """The console_scripts of a package (other entry-point groups are not executables)."""
    text = (ROOT / 'src' / pkg / 'setup.py').read_text()
    block = re.search(r"'console_scripts'\s*:\s*\[(.*?)\]", text, re.S)
    return re.findall(r"'([a-z_]+)\s*=\s*[a-z_.]+:[a-z_]+'", block.group(1) if block else '')


def ament_packages(prefixes: list[Path]) -> dict[str, str]:
    code = ('import json, ament_index_python as a; '
            'print(json.dumps(a.get_packages_with_prefixes()))')
    env = dict(os.environ, AMENT_PREFIX_PATH=os.pathsep.join(map(str, prefixes)))
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True,
                         check=True)
    import json
    return json.loads(out.stdout)


def test_five_packages_with_format3_manifests():
    assert PACKAGES == ['fma_estimator', 'fma_failsafe', 'fma_msgs_py', 'fma_planner', 'fma_sim']
    for pkg in PACKAGES:
        manifest = (ROOT / 'src' / pkg / 'package.xml').read_text()
        assert '<package format="3">' in manifest and f'<name>{pkg}</name>' in manifest
        assert '<build_type>ament_python</build_type>' in manifest
        assert (ROOT / 'src' / pkg / 'resource' / pkg).is_file()
        assert f'$base/lib/{pkg}' in (ROOT / 'src' / pkg / 'setup.cfg').read_text()


@pytest.mark.integration
def test_colcon_build_installs_every_node(tmp_path):
    colcon = Path(sys.executable).parent / 'colcon'
    result = subprocess.run(
        [str(colcon), '--log-base', str(tmp_path / 'log'), 'build', '--base-paths',
         str(ROOT / 'src'), '--build-base', str(tmp_path / 'build'), '--install-base',
         str(tmp_path / 'install')], cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    install = tmp_path / 'install'
    for pkg in PACKAGES:
        for exe in declared_executables(pkg):
            path = install / pkg / 'lib' / pkg / exe
            assert path.is_file() and os.access(path, os.X_OK), path
        assert (install / pkg / 'share/ament_index/resource_index/packages' / pkg).is_file()
        assert (install / pkg / 'share' / pkg / 'package.xml').is_file()
    index = ament_packages([install / pkg for pkg in PACKAGES])
    assert set(PACKAGES) <= set(index)
    # an installed executable really runs from the colcon install (ros2 run would exec it)
    site = [str(p) for p in install.glob('*/lib/python3.*/site-packages')]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(site))
    out = subprocess.run([str(install / 'fma_sim/lib/fma_sim/fma'), '--help'], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and 'launch' in out.stdout
    # the ROS launch files and the config tree they name are installed in the package share
    share = install / 'fma_sim/share/fma_sim'
    launch_files = sorted(p.name for p in (share / 'launch').glob('*.launch.yaml'))
    assert launch_files == sorted(p.name for p in (ROOT / 'src/fma_sim/launch').glob('*.launch.yaml'))
    assert (share / 'config/params/sim.yaml').is_file()
    assert (share / 'config/worlds/single.yaml').is_file()
    colcon_test(tmp_path, install)


def _colcon(tmp_path: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    colcon = Path(sys.executable).parent / 'colcon'
    return subprocess.run(
        [str(colcon), '--log-base', str(tmp_path / 'log'), *args, '--base-paths',
         str(ROOT / 'src'), '--build-base', str(tmp_path / 'build'), '--install-base',
         str(tmp_path / 'install'), '--test-result-base', str(tmp_path / 'results')],
        cwd=tmp_path, capture_output=True, text=True, timeout=timeout)


def colcon_test(tmp_path: Path, install: Path) -> None:
    """`colcon test` runs each package's unit tests (src/<pkg>/setup.cfg: tests/unit, owned by
    the package); together they are exactly the unit suite, each test file in one package."""
    result = _colcon(tmp_path, 'test', '--packages-select', 'fma_msgs_py')
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    junit = (tmp_path / 'results/fma_msgs_py/pytest.xml').read_text()
    tests = int(re.search(r'<testsuite [^>]*tests="(\d+)"', junit).group(1))
    failures = re.search(r'<testsuite [^>]*failures="(\d+)"', junit).group(1)
    assert tests >= 10 and failures == '0', junit[:500]
    # every package, collection only (running them all is `make test`'s job)
    result = _colcon(tmp_path, 'test', '--pytest-args', '--collect-only', '-q')
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    counts = {}
    for pkg in PACKAGES:
        log = (tmp_path / 'log/latest_test' / pkg / 'stdout_stderr.log').read_text()
        counts[pkg] = int(re.search(r'(\d+) tests? collected', log).group(1))
    suite = subprocess.run([sys.executable, '-m', 'pytest', '--collect-only', '-q', '-p',
                            'no:cacheprovider', 'tests/unit'], cwd=ROOT, capture_output=True,
                           text=True, timeout=300)
    total = int(re.search(r'(\d+) tests? collected', suite.stdout).group(1))
    print(f'colcon test: {counts} = {sum(counts.values())} of {total} unit tests')
    assert all(n > 0 for n in counts.values()) and sum(counts.values()) == total


def test_venv_is_an_ament_prefix_for_every_package():
    index = ament_packages([VENV])
    for pkg in PACKAGES:
        assert index.get(pkg) == str(VENV), pkg
        for exe in declared_executables(pkg):
            path = VENV / 'lib' / pkg / exe
            assert path.is_file() and os.access(path, os.X_OK), path
