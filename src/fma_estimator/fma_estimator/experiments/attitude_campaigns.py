"""The P5 Monte Carlo studies as campaigns (:mod:`fma_sim.campaign`): the reset ensembles of
Fig. 5.1 / 5.2 in chunks of instances, the spinning-body NEES / NIS study one truth run per
trial. Each trial draws from its own seed (campaign seed + index), so the reports are the same
for any ``--workers`` / ``--ray``; :mod:`.consistency` runs them (``python -m
fma_estimator.experiments.consistency`` and ``fma experiment reset-ensemble | attitude-nees``).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from fma_sim.campaign import (CampaignOptions, Trial, add_campaign_arguments, make_trials,
                              run_campaign)


def campaign_options(args: argparse.Namespace) -> CampaignOptions:
    return CampaignOptions(workers=getattr(args, 'workers', 1), ray=getattr(args, 'ray', None),
                           resume=getattr(args, 'resume', False),
                           progress=False if args.quiet else None)


def results_path(args: argparse.Namespace, name: str) -> Path:
    """The JSON lines beside the PNG (or under out/ without one)."""
    if args.png:
        return Path(args.png).with_suffix('.results.jsonl')
    return Path('out') / f'consistency-{name}.results.jsonl'


# --- reset ensembles (P5 §4.2(2), §5.2(2)) ------------------------------------------------
def ensemble_chunk(trial: Trial) -> dict:
    """``params['instances']`` instances at ``params['rho']`` degrees, per-instance errors."""
    from fma_estimator.experiments import reset_validation as rv
    from fma_estimator.core.attitude.reset import UnscentedResetSettings
    p = trial.params
    e = rv.ensemble_errors(p['rho'], p['instances'], np.random.default_rng(trial.seed),
                           n_particles=p['particles'], method=p['method'],
                           nodes_per_axis=p['nodes'],
                           settings=UnscentedResetSettings(square_root=p['square_root']))
    return {k: {m: v.tolist() for m, v in getattr(e, k).items()}
            for k in ('eps_mu', 'eps_sigma', 'eps_sigma_exact')}


def reset_ensembles(args: argparse.Namespace):
    """One :class:`EnsembleErrors` per ``args.rho``, instances in chunks of ``args.chunk``."""
    from fma_estimator.experiments.reset_validation import EnsembleErrors
    chunks = [(rho, min(args.chunk, args.instances - start))
              for rho in args.rho for start in range(0, args.instances, args.chunk)]
    common = {'particles': args.particles, 'method': args.method, 'nodes': args.nodes,
              'square_root': args.square_root}
    trials = make_trials(args.seed, [{'rho': rho, 'instances': n, **common} for rho, n in chunks])
    rows = run_campaign('reset ensemble', trials, ensemble_chunk,
                        results_path(args, 'reset-ensemble'), campaign_options(args),
                        {'seed': args.seed, 'chunk': args.chunk})
    out = []
    for rho in args.rho:
        mine = [r['result'] for r in rows if r['params']['rho'] == rho]
        stack = {k: {m: np.concatenate([np.asarray(r[k][m], dtype=float) for r in mine])
                     for m in mine[0][k]} for k in ('eps_mu', 'eps_sigma', 'eps_sigma_exact')}
        out.append(EnsembleErrors(rho, stack['eps_mu'], stack['eps_sigma'],
                                  stack['eps_sigma_exact']))
    return out


# --- NEES / NIS on the spinning body (P5 §7) -------------------------------------------------
def nees_run(trial: Trial) -> dict:
    """One truth run, every filter of ``params['filters']`` on it."""
    from fma_estimator.experiments.spinning_body import SpinningScenario
    from fma_estimator.experiments.spinning_monte_carlo import run_once
    p = trial.params
    res = run_once(p['filters'], SpinningScenario(dt=p['dt'], steps=p['steps']),
                   np.random.default_rng(trial.seed))
    return {n: {'nees': a.tolist(), 'nis': b.tolist()} for n, (a, b) in res.items()}


def nees_runs(args: argparse.Namespace):
    from fma_estimator.experiments.spinning_monte_carlo import collect
    trials = make_trials(args.seed, [{'filters': list(args.filters), 'dt': args.dt,
                                      'steps': args.steps}] * args.runs)
    rows = run_campaign('monte carlo runs', trials, nees_run, results_path(args, 'filters'),
                        campaign_options(args), {'seed': args.seed})
    runs = [{n: (r['result'][n]['nees'], r['result'][n]['nis']) for n in args.filters}
            for r in rows]
    return collect(list(args.filters), runs)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The campaign options of both studies."""
    add_campaign_arguments(parser)
