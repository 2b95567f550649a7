"""``fma nodes``: list every runnable node of the fma packages found in the ament prefixes."""
from __future__ import annotations

import argparse

from fma_sim.cli.ament import executables, module_of, packages, prefixes, summary_line

NOT_NODES = {'fma'}


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        'nodes', help='list the runnable nodes of the fma packages',
        description='List package, executable and the first docstring line of every node of '
        'the fma_* packages in the ament prefixes (AMENT_PREFIX_PATH, else this venv).')
    p.add_argument('--package', metavar='PKG', help='only this package')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    rows = []
    for pkg in packages(startswith='fma_'):
        if args.package and pkg != args.package:
            continue
        for exe in executables(pkg):
            if exe.name not in NOT_NODES:
                rows.append((pkg, exe.name, summary_line(module_of(exe))))
    if not rows:
        where = ', '.join(map(str, prefixes()))
        print(f'no fma nodes found in the ament prefixes ({where}); '
              f'run make venv (or tools/ament_prefix.py)')
        return 1
    w_pkg = max(len(r[0]) for r in rows + [('package', '', '')])
    w_exe = max(len(r[1]) for r in rows + [('', 'executable', '')])
    print(f'{"package":<{w_pkg}}  {"executable":<{w_exe}}  description')
    for pkg, exe, doc in rows:
        print(f'{pkg:<{w_pkg}}  {exe:<{w_exe}}  {doc}'.rstrip())
    return 0
