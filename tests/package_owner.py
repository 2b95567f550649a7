"""Which ROS package a unit test file belongs to (what ``colcon test`` of that package runs).

The owner is the first fma package other than ``fma_msgs_py`` that the file imports, in source
order; a file importing only ``fma_msgs_py`` belongs to it. Every file has exactly one owner.
"""
from __future__ import annotations

import ast
from pathlib import Path

PACKAGES = ('fma_msgs_py', 'fma_sim', 'fma_estimator', 'fma_planner', 'fma_failsafe')
FALLBACK = 'fma_sim'     # a test importing no fma package at all (the project's tooling)


def imported_packages(path: Path) -> list[str]:
    """fma packages imported by a Python file, in source order (first import of each)."""
    found: list[str] = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        for name in names:
            top = name.split('.')[0]
            if top in PACKAGES and top not in found:
                found.append(top)
    return found


def owning_package(path: Path) -> str:
    found = imported_packages(path)
    others = [p for p in found if p != 'fma_msgs_py']
    return others[0] if others else (found[0] if found else FALLBACK)
