"""Make the venv an ament prefix for the fma packages (what `colcon build` would install).

`pip install -e` installs no data files, so this writes, for every package under
``src/``: the ament index marker ``share/ament_index/resource_index/packages/<pkg>``,
``share/<pkg>/package.xml``, ``share/<pkg>/launch`` (and ``share/fma_sim/config``) as
links into the checkout and, where pip put a console script only into ``bin/``,
an executable ``lib/<pkg>/<exe>`` shim. With ``AMENT_PREFIX_PATH`` pointing at the
venv, ``ros2 run <pkg> <exe>`` (and ``fma nodes``) find every node.

Usage: python tools/ament_prefix.py [--prefix .venv]
"""
from __future__ import annotations

import argparse
import re
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def console_scripts(setup_py: Path) -> list[tuple[str, str]]:
    """(exe, 'module:function') pairs of the ``console_scripts`` list of a package's setup.py
    (other entry-point groups, e.g. ``fma.scenario_metrics``, are not executables)."""
    block = re.search(r"'console_scripts'\s*:\s*\[(.*?)\]", setup_py.read_text(), re.S)
    return re.findall(r"'([A-Za-z0-9_]+)\s*=\s*([A-Za-z0-9_.]+:[A-Za-z0-9_]+)'",
                      block.group(1) if block else '')


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--prefix', default=str(ROOT / '.venv'), help='venv / install prefix')
    prefix = Path(parser.parse_args().prefix).resolve()
    python = prefix / 'bin' / 'python'
    for pkg_dir in sorted((ROOT / 'src').iterdir()):
        if not (pkg_dir / 'package.xml').is_file():
            continue
        pkg = pkg_dir.name
        index = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages'
        index.mkdir(parents=True, exist_ok=True)
        (index / pkg).write_text('')
        share = prefix / 'share' / pkg
        share.mkdir(parents=True, exist_ok=True)
        shutil.copy2(pkg_dir / 'package.xml', share / 'package.xml')
        # what colcon installs from data_files: launch/ (and for fma_sim the config/ tree)
        links = {'launch': pkg_dir / 'launch'}
        if pkg == 'fma_sim':
            links['config'] = ROOT / 'config'
        for name, target in links.items():
            if target.is_dir() and not (share / name).exists():
                (share / name).symlink_to(target)
        lib = prefix / 'lib' / pkg
        lib.mkdir(parents=True, exist_ok=True)
        for exe, target in console_scripts(pkg_dir / 'setup.py'):
            path = lib / exe
            if not path.exists():
                module, func = target.split(':')
                path.write_text(f'#!{python}\nimport sys\nfrom {module} import {func}\n'
                                f'sys.exit({func}())\n')
                path.chmod(0o755)
    fma = prefix / 'bin' / 'fma'
    if not fma.exists():
        fma.symlink_to(prefix / 'lib' / 'fma_sim' / 'fma')
    print(f'ament prefix ready: {prefix}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
