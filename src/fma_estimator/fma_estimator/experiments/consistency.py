"""Consistency toolkit of the attitude filters (P5): ``python -m fma_estimator.experiments.consistency``.

Subcommands (each prints one JSON object on stdout, progress on stderr, and writes a PNG):

* ``reset-example``: the single example of P5 §4.2 / §5.2 (5.43)-(5.44): predicted
  covariances of the three resets, their errors (5.51) against the exact truth (dense
  Gauss-Hermite sampling) and against a large plain Monte Carlo (``--samples``, 1e9 like
  the paper if you have the minute).
* ``reset-ensemble``: the ensembles of Fig. 5.1 / 5.2 (``--rho``, ``--instances``,
  ``--particles``; ``--method particles`` draws every particle, ``wishart`` draws the sample
  statistics in sampling-equivalent form, see :mod:`.reset_validation`).
* ``filters``: Monte Carlo NEES / NIS of EKF-A (resets none / first_order / unscented),
  UKF-A and the MEKF on a spinning rigid body with direction measurements, against the 95 %
  chi-square band.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from fma_estimator.experiments import reset_validation as rv
from fma_estimator.core.attitude.reset import UnscentedResetSettings
from fma_estimator.core.attitude.sigma_points import SQUARE_ROOTS
from fma_estimator.experiments.consistency_stats import summarize
from fma_estimator.experiments.spinning_body import SpinningScenario
from fma_estimator.experiments.spinning_monte_carlo import FILTERS
from fma_estimator.experiments import attitude_campaigns as campaigns


class Progress:
    """A one-line progress report on stderr (rate limited)."""

    def __init__(self, label: str, quiet: bool = False) -> None:
        self.label, self.quiet, self.t0, self.last = label, quiet, time.monotonic(), 0.0

    def __call__(self, done: int, total: int) -> None:
        now = time.monotonic()
        if self.quiet or (now - self.last < 0.5 and done < total):
            return
        self.last = now
        el = now - self.t0
        eta = el / done * (total - done) if done else float('nan')
        sys.stderr.write(f'\r{self.label}: {done}/{total} ({100.0 * done / total:5.1f} %, '
                         f'{el:6.1f} s, eta {eta:6.1f} s)')
        if done >= total:
            sys.stderr.write('\n')
        sys.stderr.flush()


def _figure():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def cmd_reset_example(args: argparse.Namespace) -> dict:
    mu, sig = rv.single_example()
    rng = np.random.default_rng(args.seed)
    out: dict = {'mu_pre': mu.tolist(), 'sigma_pre': sig.tolist(), 'samples': args.samples, 'modes': {}}
    truth, mc = {}, {}
    for mode in rv.ALL_MODES:
        p = rv.predict_reset(mode, mu, sig)
        key = tuple(np.round(p.g, 15))
        if key not in truth:
            truth[key] = rv.exact_post_moments(mu, sig, p.g)
            mc[key] = rv.monte_carlo_post_moments(mu, sig, p.g, args.samples, rng,
                                                  progress=Progress(f'monte carlo ({mode.value})', args.quiet))
        (t_mean, t_cov), (m_mean, m_cov) = truth[key], mc[key]
        out['modes'][mode.value] = {
            'predicted_cov_x100': np.round(p.cov * 100, 5).tolist(), 'procedure_1_passes': p.passes,
            'eps_sigma_vs_exact': rv.covariance_error(t_cov, p.cov, sig),
            'eps_sigma_vs_monte_carlo': rv.covariance_error(m_cov, p.cov, sig),
            'eps_mu_vs_monte_carlo': rv.mean_error(m_mean, p.mean, mu)}
    t_mean, t_cov = next(iter(truth.values()))
    m_mean, m_cov = next(iter(mc.values()))
    out['exact_cov_x100'] = np.round(t_cov * 100, 6).tolist()
    out['monte_carlo_cov_x100'] = np.round(m_cov * 100, 6).tolist()
    out['monte_carlo_mean'] = m_mean.tolist()
    out['monte_carlo_eps_sigma_vs_exact'] = rv.covariance_error(m_cov, t_cov, sig)
    out['paper'] = {'first_order': 9.9e-3, 'none': 104e-3, 'unscented': 3.6e-5}
    plt = _figure()
    fig, ax = plt.subplots(figsize=(6, 4))
    names = list(out['modes'])
    ax.bar(np.arange(3) - 0.2, [max(out['modes'][n]['eps_sigma_vs_exact'], 1e-17) for n in names], 0.4,
           label='vs exact (dense sampling)')
    ax.bar(np.arange(3) + 0.2, [out['modes'][n]['eps_sigma_vs_monte_carlo'] for n in names], 0.4,
           label=f'vs Monte Carlo ({args.samples:.0e} samples)')
    ax.scatter(np.arange(3), [out['paper'][n] for n in names], color='k', marker='_', s=400, zorder=3,
               label='paper')
    ax.set_yscale('log')
    ax.set_xticks(np.arange(3), names)
    ax.set_ylabel('covariance error eps_Sigma (5.51)')
    ax.set_title('P5 reset example (5.43)-(5.44)')
    ax.legend(fontsize=8)
    _save(fig, args.png, out)
    return out


def cmd_reset_ensemble(args: argparse.Namespace) -> dict:
    out: dict = {'method': args.method, 'particles': args.particles, 'square_root': args.square_root,
                 'ensembles': []}
    plt = _figure()
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for i, (rho, e) in enumerate(zip(args.rho, campaigns.reset_ensembles(args))):
        out['ensembles'].append(e.summary())
        colour = f'C{i}'
        for ax, mode, style in ((axes[0], 'first_order', '-'), (axes[0], 'none', ':'),
                                (axes[1], 'unscented', '-'), (axes[1], 'first_order', ':')):
            v = np.sort(e.eps_sigma[mode])
            ax.plot(v, np.linspace(0, 1, v.size), style, color=colour, label=f'{mode} rho={rho:g}')
        r = np.sort(e.eps_sigma['none'] / e.eps_sigma['first_order'])
        axes[2].plot(r, 1 - np.linspace(0, 1, r.size), color=colour, label=f'rho={rho:g}')
    out['paper_rho_1'] = {'first_order_p95': 0.005, 'none_p95': 0.039, 'p_ratio_ge_5': 0.86, 'p_ratio_ge_20': 0.20}
    axes[0].set_title('eps_Sigma: first order (solid), unchanged (dotted)')
    axes[1].set_title('eps_Sigma: unscented (solid), first order (dotted)')
    axes[2].set_title('P(ratio unchanged / first order >= r)')
    from matplotlib.ticker import NullFormatter
    for ax in axes:
        ax.set_xscale('log')
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel('fraction of instances')
    _save(fig, args.png, out)
    return out


def cmd_filters(args: argparse.Namespace) -> dict:
    sc = SpinningScenario(dt=args.dt, steps=args.steps)
    res = campaigns.nees_runs(args)
    scenario = {'dt': sc.dt, 'steps': sc.steps, 'rate_mean': sc.rate_mean, 'sigmas': list(sc.sigmas),
                'attitude_sd0': sc.attitude_sd0, 'rate_sd0': sc.rate_sd0}
    out: dict = {'scenario': scenario, 'runs': args.runs, 'skip': args.skip, 'filters': {}}
    plt = _figure()
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 7), sharex=False)
    t = np.arange(1, sc.steps + 1) * sc.dt
    for name, r in res.items():
        s = summarize(r.nees, 6, skip=args.skip)
        n = summarize(r.nis, 3, skip=args.skip * len(sc.sigmas))
        out['filters'][name] = {'nees': s.as_dict(), 'nis': n.as_dict()}
        a1.plot(t, s.anees, label=f'{name} (mean {s.mean_anees:.2f})')
        a2.plot(np.arange(n.anees.size), n.anees, label=name, lw=0.8)
    lo, hi = s.band
    a1.axhspan(lo, hi, color='g', alpha=0.15, label='95 % band')
    a1.set_yscale('log')
    a1.set_xlabel('time (s)')
    a1.set_ylabel(f'ANEES over {args.runs} runs (6 states)')
    a1.legend(fontsize=7)
    a2.axhspan(*n.band, color='g', alpha=0.15)
    a2.set_xlabel('measurement update')
    a2.set_ylabel('ANIS (3-vector)')
    _save(fig, args.png, out)
    return out


def _save(fig, path: str | None, out: dict) -> None:
    if path:
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        out['png'] = str(path)


def add_reset_ensemble_arguments(n: argparse.ArgumentParser) -> None:
    n.add_argument('--rho', type=float, nargs='+', default=[1.0, 5.0, 10.0], help='magnitudes in degrees')
    n.add_argument('--instances', type=int, default=2000, help='instances per ensemble (paper: 1e4)')
    n.add_argument('--particles', type=int, default=1_000_000, help='particles per instance (paper: 1e6)')
    n.add_argument('--method', choices=('wishart', 'particles'), default='wishart',
                   help='draw the sample statistics (wishart, fast) or every particle')
    n.add_argument('--square-root', choices=SQUARE_ROOTS, default=UnscentedResetSettings().square_root,
                   help='sqrt(n Sigma) of the unscented reset sigma points (5.58)')
    n.add_argument('--nodes', type=int, default=8, help='Gauss-Hermite nodes per axis for the exact truth')
    n.add_argument('--chunk', type=int, default=200, help='instances per trial of the campaign (default 200)')
    n.add_argument('--png', default='out/consistency-reset-ensemble.png', help='plot file ("" = none)')
    campaigns.add_arguments(n)


def add_filters_arguments(f: argparse.ArgumentParser) -> None:
    f.add_argument('--runs', type=int, default=50, help='Monte Carlo runs (default 50)')
    f.add_argument('--steps', type=int, default=150, help='time steps per run (default 150)')
    f.add_argument('--dt', type=float, default=0.02, help='time step in s (default 0.02)')
    f.add_argument('--skip', type=int, default=10, help='initial steps left out of the averages')
    f.add_argument('--filters', nargs='+', default=list(FILTERS), choices=FILTERS, help='filters to run')
    f.add_argument('--png', default='out/consistency-filters.png', help='plot file ("" = none)')
    campaigns.add_arguments(f)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='python -m fma_estimator.experiments.consistency',
                                description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest='command', required=True)
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument('--seed', type=int, default=0, help='random seed (default 0)')
    common.add_argument('--quiet', action='store_true', help='no progress on stderr')
    e = sub.add_parser('reset-example', parents=[common], help='the single reset example (5.43)-(5.44)')
    e.add_argument('--samples', type=int, default=100_000_000, help='Monte Carlo samples (default 1e8)')
    e.add_argument('--png', default='out/consistency-reset-example.png', help='plot file ("" = none)')
    n = sub.add_parser('reset-ensemble', parents=[common], help='the ensembles of Fig. 5.1 / 5.2')
    add_reset_ensemble_arguments(n)
    f = sub.add_parser('filters', parents=[common], help='NEES/NIS Monte Carlo on a spinning body')
    add_filters_arguments(f)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return main_with(args.command, args)


def main_with(command: str, args: argparse.Namespace) -> int:
    """Check ``args`` of ``command``, run it, print its JSON (one-line errors, exit 2)."""
    from fma_sim.campaign import CampaignError
    for name in ('samples', 'instances', 'particles', 'runs', 'steps'):
        value = getattr(args, name, None)
        if value is not None and value < 2:
            print(f'error: --{name} must be at least 2', file=sys.stderr)
            return 2
    if getattr(args, 'chunk', 1) < 1 or getattr(args, 'workers', 1) < 1:
        print('error: --chunk and --workers must be at least 1', file=sys.stderr)
        return 2
    if command == 'filters' and not 0 <= args.skip < args.steps:
        print('error: --skip must be smaller than --steps', file=sys.stderr)
        return 2
    handler = {'reset-example': cmd_reset_example, 'reset-ensemble': cmd_reset_ensemble,
               'filters': cmd_filters}[command]
    try:
        print(json.dumps(handler(args), indent=1))
    except CampaignError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return 2
    return 0


# --- fma experiment reset-ensemble | attitude-nees -----------------------------------------
def register(subparsers) -> None:
    """``fma experiment reset-ensemble`` and ``attitude-nees`` (same options as
    ``python -m fma_estimator.experiments.consistency reset-ensemble | filters``)."""
    for name, command, add, help_text in (
            ('reset-ensemble', 'reset-ensemble', add_reset_ensemble_arguments,
             'P5 Fig. 5.1/5.2: the attitude reset ensembles'),
            ('attitude-nees', 'filters', add_filters_arguments,
             'P5 §7: NEES/NIS Monte Carlo of the attitude filters on a spinning body')):
        p = subparsers.add_parser(name, help=help_text, description=help_text +
                                  ' (JSON on stdout, PNG, results JSON lines beside it)')
        p.add_argument('--seed', type=int, default=0, help='random seed (default 0)')
        p.add_argument('--quiet', action='store_true', help='no progress on stderr')
        add(p)
        p.set_defaults(func=lambda args, command=command: main_with(command, args))


if __name__ == '__main__':
    sys.exit(main())
