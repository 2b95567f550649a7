"""``fma experiment <name>``: the experiments that reproduce the thesis's results.

One module per experiment under ``<pkg>/experiments/``, each exposing ``register(subparsers)``
(adds its parser and sets ``func``) and ``run(args) -> int``. Add new ones to EXPERIMENTS.
"""
from __future__ import annotations

import argparse
import importlib

EXPERIMENTS = {
    'attitude-nees': 'fma_estimator.experiments.attitude_campaigns',   # + reset-ensemble
    'blind-hover': 'fma_failsafe.experiments.blind_hover',
    'catch': 'fma_planner.experiments.catch',
    'mpc-completeness': 'fma_planner.experiments.mpc_completeness',
    'relaxed-hover': 'fma_failsafe.experiments.relaxed_hover',
    'uwb': 'fma_estimator.experiments.uwb',
}


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('experiment', help='run an experiment of the thesis (PNG + JSON)',
                              description='Run an experiment that reproduces a result of the '
                              "thesis. 'fma experiment <name> --help' lists its options.")
    sub = p.add_subparsers(title='experiments', metavar='<name>')
    for module in dict.fromkeys(EXPERIMENTS.values()):
        importlib.import_module(module).register(sub)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])
