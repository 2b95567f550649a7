"""``fma experiment <name>``: the experiments that reproduce the thesis's results.

One module per experiment under ``<pkg>/experiments/``, each exposing ``register(subparsers)``
(adds its parser and sets ``func``) and ``run(args) -> int``. The packages that own them
register the modules in the entry-point group ``fma.experiments`` (their ``setup.py``), so this
command knows no package above ``fma_sim``: the experiments depend on the simulator, never the
other way round.
"""
from __future__ import annotations

import argparse
import importlib
from importlib.metadata import entry_points

ENTRY_POINT_GROUP = 'fma.experiments'


def experiment_modules() -> dict[str, str]:
    """``{name: module}`` of the installed experiments, sorted by name."""
    return {ep.name: ep.value for ep in sorted(entry_points(group=ENTRY_POINT_GROUP),
                                               key=lambda ep: ep.name)}


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('experiment', help='run an experiment of the thesis (PNG + JSON)',
                              description='Run an experiment that reproduces a result of the '
                              "thesis. 'fma experiment <name> --help' lists its options.")
    sub = p.add_subparsers(title='experiments', metavar='<name>')
    for module in dict.fromkeys(experiment_modules().values()):
        importlib.import_module(module).register(sub)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])
