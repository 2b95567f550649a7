"""Finding node executables in ament prefixes, as ``ros2 run`` does.

A prefix provides ``<pkg>/<exe>`` when it has the marker
``share/ament_index/resource_index/packages/<pkg>`` and an executable ``lib/<pkg>/<exe>``.
"""
from __future__ import annotations

import ast
import difflib
import importlib.metadata
import importlib.util
import os
import sys
from dataclasses import dataclass
from pathlib import Path

from fma_sim.cli.errors import CliError

MARKERS = Path('share/ament_index/resource_index/packages')


@dataclass(frozen=True)
class Executable:
    package: str
    name: str
    path: Path


def prefixes() -> list[Path]:
    """``AMENT_PREFIX_PATH`` entries, or the prefix of this Python's venv when it is unset."""
    env = os.environ.get('AMENT_PREFIX_PATH', '')
    found = [Path(p) for p in env.split(os.pathsep) if p]
    return found or [Path(sys.prefix)]


def packages(prefix_list: list[Path] | None = None, startswith: str = '') -> list[str]:
    """Packages with an ament index marker in any prefix (sorted, unique)."""
    names = set()
    for prefix in prefix_list or prefixes():
        index = prefix / MARKERS
        if index.is_dir():
            names.update(p.name for p in index.iterdir() if p.name.startswith(startswith))
    return sorted(names)


def executables(package: str, prefix_list: list[Path] | None = None) -> list[Executable]:
    """Executables of one package, first prefix wins for duplicates."""
    found: dict[str, Executable] = {}
    for prefix in prefix_list or prefixes():
        lib = prefix / 'lib' / package
        if not (prefix / MARKERS / package).exists() or not lib.is_dir():
            continue
        for path in sorted(lib.iterdir()):
            if path.is_file() and os.access(path, os.X_OK) and path.name not in found:
                found[path.name] = Executable(package, path.name, path)
    return sorted(found.values(), key=lambda e: e.name)


def find_executable(package: str, name: str, prefix_list: list[Path] | None = None) -> Executable:
    """Resolve ``package``/``name``; :class:`CliError` lists what exists instead."""
    prefix_list = prefix_list or prefixes()
    where = os.pathsep.join(map(str, prefix_list))
    known = packages(prefix_list)
    if package not in known:
        close = difflib.get_close_matches(package, known, n=3)
        fma = [p for p in known if p.startswith('fma_')]
        hint = f'did you mean {", ".join(close)}? ' if close else ''
        raise CliError(f'unknown package {package!r}: {hint}fma packages: '
                       f'{", ".join(fma) or "none"} (ament prefixes: {where})')
    exes = executables(package, prefix_list)
    for exe in exes:
        if exe.name == name:
            return exe
    raise CliError(f'package {package} has no executable {name!r} '
                   f'(it has: {", ".join(e.name for e in exes) or "none"}; ament prefixes: {where})')


def module_of(exe: Executable) -> str | None:
    """Module of a console script (from the installed entry points), if any."""
    dist_name = exe.package.replace('_', '-')
    for ep in importlib.metadata.entry_points(group='console_scripts', name=exe.name):
        dist = getattr(ep, 'dist', None)
        if dist is None or dist.name.replace('_', '-') == dist_name:
            return ep.module
    return None


def summary_line(module: str | None) -> str:
    """First docstring line of a module, read from its source without importing it."""
    if not module:
        return ''
    try:
        spec = importlib.util.find_spec(module)
    except (ImportError, ValueError):
        return ''
    if spec is None or not spec.origin or not spec.origin.endswith('.py'):
        return ''
    try:
        doc = ast.get_docstring(ast.parse(Path(spec.origin).read_text()))
    except (OSError, SyntaxError):
        return ''
    return doc.strip().splitlines()[0] if doc else ''
