"""The packages' layering, read from the source (ast, every import, also inside functions):

* ``fma_msgs_py`` at the bottom imports no other fma package;
* ``fma_sim`` (the simulated world and the tools) imports ``fma_msgs_py`` only;
* the flight software (``fma_estimator``, ``fma_planner``, ``fma_failsafe``, outside their
  ``experiments/``) imports ``fma_msgs_py`` only: never the simulator, never each other;
* only experiments import experiments; the CLI and the harness find them by entry points;
* every package's imports of fma packages are declared in its ``package.xml``, and those
  declarations form no cycle;
* no module imports itself back through others (no circular import, whether at import time or
  inside a function; imports under ``if TYPE_CHECKING:`` never run and do not count).
"""
from __future__ import annotations

import ast
import re
import xml.etree.ElementTree as ET
from collections import defaultdict
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BOTTOM = 'fma_msgs_py'
SIMULATOR = 'fma_sim'
FLIGHT = ('fma_estimator', 'fma_planner', 'fma_failsafe')
PACKAGES = (BOTTOM, SIMULATOR) + FLIGHT
# the one loop left: launch_file dispatches to ros_launch_file inside a function, which builds on
# launch_file's records (issue 16 owns both files; break it there by a leaf module of records)
KNOWN_CYCLES: list[list[str]] = []


def source_modules(root: Path = ROOT) -> dict[str, tuple[Path, bool]]:
    """``{module: (file, is_package)}`` of every module of the five packages."""
    out = {}
    for pkg in PACKAGES:
        base = root / 'src' / pkg
        for path in sorted((base / pkg).rglob('*.py')):
            parts = path.relative_to(base).with_suffix('').parts
            is_package = parts[-1] == '__init__'
            out['.'.join(parts[:-1] if is_package else parts)] = (path, is_package)
    return out


def _runtime_nodes(tree: ast.AST):
    """Every node of ``tree`` except those under ``if TYPE_CHECKING:`` (annotations only)."""
    todo = [tree]
    while todo:
        node = todo.pop()
        yield node
        if isinstance(node, ast.If) and getattr(node.test, 'id', None) == 'TYPE_CHECKING':
            todo.extend(node.orelse)
        else:
            todo.extend(ast.iter_child_nodes(node))


def _imported_names(tree: ast.AST, module: str, is_package: bool):
    """(name, line) of every import of ``tree`` that runs, relative ones made absolute;
    ``from a import b`` gives ``a.b`` (a module or a name in ``a``) and literal
    ``importlib.import_module('x')`` calls count too."""
    for node in _runtime_nodes(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                anchor = module if is_package else module.rpartition('.')[0]
                for _ in range(node.level - 1):
                    anchor = anchor.rpartition('.')[0]
                base = f'{anchor}.{base}' if base else anchor
            for alias in node.names:
                yield f'{base}.{alias.name}', node.lineno
        elif (isinstance(node, ast.Call) and getattr(node.func, 'attr', None) == 'import_module'
              and node.args and isinstance(node.args[0], ast.Constant)
              and isinstance(node.args[0].value, str)):
            yield node.args[0].value, node.lineno


def import_graph(modules: dict[str, tuple[Path, bool]]) -> dict[str, dict[str, int]]:
    """``{module: {imported module: line}}`` over the fma modules (a name in a module resolves to
    that module; a module's own parent packages are left out: Python imports them anyway)."""
    graph: dict[str, dict[str, int]] = defaultdict(dict)
    for module, (path, is_package) in modules.items():
        tree = ast.parse(path.read_text(), str(path))
        for name, line in _imported_names(tree, module, is_package):
            target = name
            while target and target not in modules:
                target = target.rpartition('.')[0]
            if target and target.split('.')[0] in PACKAGES and target != module \
                    and not module.startswith(target + '.'):
                graph[module].setdefault(target, line)
    return graph


def is_experiment(module: str) -> bool:
    """``<pkg>.experiments`` and below."""
    return module.split('.')[1:2] == ['experiments']


def allowed_packages(module: str) -> set[str] | None:
    """The fma packages ``module`` may import (None: any, as the package.xml declares)."""
    pkg = module.split('.')[0]
    if pkg == BOTTOM:
        return {BOTTOM}
    if pkg == SIMULATOR:
        return {BOTTOM, SIMULATOR}
    return None if is_experiment(module) else {BOTTOM, pkg}


def wrong_way_edges(graph: dict[str, dict[str, int]], paths: dict[str, Path]) -> list[str]:
    """One line per import against the layers (module docstring)."""
    out = []
    for module, targets in sorted(graph.items()):
        allowed = allowed_packages(module)
        for target, line in sorted(targets.items()):
            where = f'{paths[module].relative_to(ROOT)}:{line}: {module} imports {target}'
            if allowed is not None and target.split('.')[0] not in allowed:
                out.append(f'{where} (only {", ".join(sorted(allowed))} allowed)')
            elif is_experiment(target) and not is_experiment(module):
                out.append(f'{where} (experiments are found by entry points, not imported)')
    return out


def declared_dependencies(root: Path = ROOT) -> dict[str, set[str]]:
    """The fma packages each ``package.xml`` depends on."""
    out = {}
    for pkg in PACKAGES:
        manifest = ET.parse(root / 'src' / pkg / 'package.xml').getroot()
        out[pkg] = {e.text.strip() for e in manifest if e.tag.endswith('depend')
                    and e.text and e.text.strip() in PACKAGES}
    return out


def cycles(graph: dict[str, set[str]] | dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []
    for root in sorted(graph):
        if root in index:
            continue
        work = [(root, iter(sorted(graph.get(root, ()))))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        w = stack.pop()
                        on_stack.discard(w)
                        component.append(w)
                        if w == node:
                            break
                    if len(component) > 1:
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(graph.get(child, ())))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return found


@pytest.fixture(scope='module')
def source():
    modules = source_modules()
    return import_graph(modules), {m: p for m, (p, _) in modules.items()}


def test_no_import_against_the_layers(source):
    graph, paths = source
    assert len(paths) > 200 and sum(map(len, graph.values())) > 500     # the walk saw the tree
    assert wrong_way_edges(graph, paths) == []


def test_package_xml_declares_every_package_imported_and_no_cycle(source):
    graph, _ = source
    declared = declared_dependencies()
    used: dict[str, set[str]] = defaultdict(set)
    for module, targets in graph.items():
        used[module.split('.')[0]] |= {t.split('.')[0] for t in targets}
    for pkg in PACKAGES:
        missing = used[pkg] - declared[pkg] - {pkg}
        assert not missing, f'src/{pkg}/package.xml: imports {sorted(missing)} without <exec_depend>'
    assert cycles(declared) == []
    assert declared[BOTTOM] == set() and declared[SIMULATOR] == {BOTTOM}


def test_no_circular_import(source):
    graph, _ = source
    assert cycles(graph) == KNOWN_CYCLES


def test_entry_points_name_modules_of_their_layer():
    """Console scripts are nodes or the CLI, experiments are experiments, and every module an
    entry point names exists."""
    modules = source_modules()
    groups = defaultdict(list)
    for pkg in PACKAGES:
        text = (ROOT / 'src' / pkg / 'setup.py').read_text()
        for group, body in re.findall(r"'([\w.]+)': \[(.*?)\]", text, flags=re.S):
            for name, target in re.findall(r"'([\w-]+)=([\w.:]+)'", body):
                groups[group].append((pkg, name, target.split(':')[0]))
    assert {'console_scripts', 'fma.experiments', 'fma_sim.closed_loop_parts'} <= set(groups)
    for group, rows in groups.items():
        for pkg, name, module in rows:
            assert module in modules and module.startswith(pkg + '.'), (group, name, module)
            if group == 'fma.experiments':
                assert is_experiment(module), (name, module)


def test_the_checks_catch_a_wrong_way_edge_and_a_cycle():
    """The rules themselves: a flight node importing the simulator, the simulator importing an
    experiment and a two-module loop are all reported."""
    paths = {m: ROOT / 'src' / m.split('.')[0] / (m.replace('.', '/') + '.py') for m in (
        'fma_estimator.nodes.uwb_ekf', 'fma_sim.core.uwb_ranging', 'fma_sim.cli.experiment',
        'fma_planner.experiments.catch', 'fma_failsafe.experiments.propeller_cut_flight')}
    graph = {'fma_estimator.nodes.uwb_ekf': {'fma_sim.core.uwb_ranging': 3},
             'fma_sim.cli.experiment': {'fma_planner.experiments.catch': 5},
             'fma_failsafe.experiments.propeller_cut_flight': {'fma_sim.core.uwb_ranging': 7}}
    problems = wrong_way_edges(graph, paths)
    assert len(problems) == 2 and 'uwb_ekf.py:3' in problems[0] and 'experiment.py:5' in problems[1]
    assert cycles({'a': {'b'}, 'b': {'c'}, 'c': {'a'}, 'd': {'a'}}) == [['a', 'b', 'c']]
    assert cycles({'a': {'b'}, 'b': set()}) == []
