"""``fma experiment mpc-completeness``: P2 §3.3 (Fig. 2.5), how many feasible end states the
MPC's solver finds, beside the P1 motion primitive on the same end states.

1-D, from rest to x_f in [0, 3.5] m, v_f in [0, 5] m/s, a_f = 0 in T = 1 s (N = 50 steps of
20 ms), |a| <= 7 m/s^2, |j| <= 70 m/s^3; a ``--side`` x ``--side`` grid (100 x 100 = 10 000).
Ground truth: quadprog (exact active set) on the dense jerk form, cross-checked by an LP
feasibility test (scipy/HiGHS). Found: PIQP alone (no fallback), as the MPC runs it.
P1: the primitive (1.25) from rest to the same end state, checked exactly in continuous time
against the same limits, and by P1's own input test (f 5..20 m/s^2, omega 25 rad/s, 0.02 s).
Thesis: 5 278 of 10 000 feasible, 85.0 % of them found by the generated solver.

Writes ``mpc_completeness.json`` and ``mpc_completeness.png`` into ``--out``.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.interception_mpc import PiqpBackend, QuadprogBackend, condensed_axis
from fma_planner.core.interception_mpc.problem_sets import (PAPER_AXIS_LIMITS, PAPER_DT,
                                                            completeness_grid,
                                                            primitive_box_feasible, sweep)
from fma_sim.campaign import CampaignError, add_campaign_arguments, options_from_args

THESIS = {'end_states': 10000, 'feasible': 5278, 'found_fraction': 0.850}
STEPS = 50


def lp_feasible(ends: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Independent feasibility verdict: an LP (HiGHS) on the jerk form, zero objective."""
    from scipy.optimize import linprog

    lim = PAPER_AXIS_LIMITS
    axis = condensed_axis(STEPS, PAPER_DT, (True, True, True))
    a_ub = np.vstack([axis.cumulative, -axis.cumulative])
    b_ub = np.concatenate([np.full(STEPS, lim.acc_max), np.full(STEPS, -lim.acc_min)])
    out = np.empty(len(ends), dtype=bool)
    for i, e in enumerate(ends):
        r = linprog(np.zeros(STEPS), A_ub=a_ub, b_ub=b_ub, A_eq=axis.end_jerk, b_eq=e,
                    bounds=[(-lim.jerk_max, lim.jerk_max)] * STEPS, method='highs')
        out[i] = r.status == 0
    return out


def primitive_input_feasible(ends: NDArray[np.float64]) -> NDArray[np.bool_]:
    """P1's three-valued input test (§4.1) on the primitive along x at 1 m height."""
    from fma_planner.core.primitives import InputFeasibility, generate

    m = len(ends)
    p0 = np.tile([0.0, 0.0, 1.0], (m, 1))
    pos, vel, acc = p0.copy(), np.zeros((m, 3)), np.zeros((m, 3))
    pos[:, 0], vel[:, 0], acc[:, 0] = ends[:, 0], ends[:, 1], ends[:, 2]
    prim = generate(p0, np.zeros((m, 3)), np.zeros((m, 3)), np.full(m, 1.0), pos=pos, vel=vel,
                    acc=acc)
    codes = prim.input_feasibility(f_min=5.0, f_max=20.0, w_max=25.0, dt_min=0.02)
    return codes == InputFeasibility.FEASIBLE


def end_states_trial(trial) -> dict:
    """Campaign trial: end states ``[start, stop)`` of the ``side`` x ``side`` grid, each
    checked by quadprog, the LP, PIQP and the two primitive tests."""
    p = trial.params
    ends = completeness_grid(p['side'])[p['start']:p['stop']]
    n = np.full(len(ends), STEPS)
    truth = sweep(QuadprogBackend(), n, ends)
    found = sweep(PiqpBackend(fallback=False), n, ends)
    return {'feasible': truth.solved.tolist(), 'lp': lp_feasible(ends).tolist(),
            'found': found.solved.tolist(), 'found_status': [x.value for x in found.status],
            'primitive_box': primitive_box_feasible(ends, 1.0).tolist(),
            'primitive_p1': primitive_input_feasible(ends).tolist(),
            'timing': {'piqp_s': found.seconds.tolist()}}


def run_experiment(out_dir: str | Path, side: int = 100, options=None, chunk: int = 500) -> dict:
    from fma_sim.campaign import CampaignOptions, make_trials, run_campaign
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    ends = completeness_grid(side)
    t0 = time.monotonic()
    trials = make_trials(0, [{'side': side, 'start': a, 'stop': min(a + chunk, len(ends))}
                             for a in range(0, len(ends), chunk)])
    rows = run_campaign('mpc completeness', trials, end_states_trial,
                        out / 'mpc_completeness.results.jsonl', options or CampaignOptions(),
                        {'side': side, 'chunk': chunk})
    col = lambda key: np.array([v for r in rows for v in r['result'][key]])   # noqa: E731
    feas, lp, got = col('feasible'), col('lp'), col('found')
    prim_box, prim_p1, status = col('primitive_box'), col('primitive_p1'), col('found_status')
    seconds = np.array([v for r in rows for v in r['result']['timing']['piqp_s']])
    result = {
        'problem': 'P2 3.3: rest -> (x_f in [0,3.5], v_f in [0,5], a_f=0), T=1 s, N=50, '
                   '|a|<=7, |j|<=70',
        'end_states': int(len(ends)),
        'thesis': THESIS,
        'feasible_quadprog': int(feas.sum()),
        'feasible_lp': int(lp.sum()),
        'quadprog_lp_agree': int(np.sum(feas == lp)),
        'found_piqp': int(np.sum(got & feas)),
        'found_fraction': round(float(np.sum(got & feas) / max(feas.sum(), 1)), 4),
        'piqp_false_positive': int(np.sum(got & ~feas)),
        'piqp_outcomes_on_feasible': {s: int(np.sum(status[feas] == s))
                                      for s in ('solved', 'infeasible', 'failed')},
        'p1_primitive_same_limits': int(prim_box.sum()),
        'p1_primitive_same_limits_fraction_of_feasible': round(float(prim_box.sum() / max(feas.sum(), 1)), 4),
        'p1_primitive_input_test': int(prim_p1.sum()),
        'p1_primitive_outside_mpc_set': int(np.sum(prim_box & ~feas)),
        'timing': {'piqp_mean_ms': round(float(1e3 * seconds.mean()), 4),
                   'piqp_max_ms': round(float(1e3 * seconds.max()), 4),
                   'wall_s': round(time.monotonic() - t0, 1)},
    }
    (out / 'mpc_completeness.json').write_text(json.dumps(result, indent=1))
    _plot(out / 'mpc_completeness.png', ends, side, feas, got, prim_box, prim_p1, result)
    return result


def _plot(path: Path, ends, side, feas, got, prim_box, prim_p1, r) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap

    cat = np.zeros(len(ends))
    cat[feas & ~got] = 1
    cat[feas & got] = 2
    grid = cat.reshape(side, side).T               # rows v_f, columns x_f
    ext = (0.0, 3.5, 0.0, 5.0)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5), gridspec_kw={'width_ratios': [1.3, 1]})
    ax.imshow(grid, origin='lower', extent=ext, aspect='auto', vmin=0, vmax=2,
              cmap=ListedColormap(['#eeeeee', '#d62728', '#9ecae1']))
    for mask, color, label in ((prim_box, 'k', 'P1 primitive, same |a|, |j| limits'),
                               (prim_p1, '#2ca02c', 'P1 primitive, P1 input test')):
        ax.contour(np.linspace(0, 3.5, side), np.linspace(0, 5, side),
                   mask.reshape(side, side).T.astype(float), levels=[0.5], colors=color,
                   linewidths=1.5)
        ax.plot([], [], color=color, label=label)
    ax.fill([], [], color='#9ecae1', label='feasible, found by PIQP')
    ax.fill([], [], color='#d62728', label='feasible, missed')
    ax.fill([], [], color='#eeeeee', label='infeasible (quadprog + LP)')
    ax.set_xlabel('end position x_f (m)')
    ax.set_ylabel('end velocity v_f (m/s)')
    ax.set_title('P2 completeness: rest -> (x_f, v_f, 0) in T = 1 s')
    ax.legend(loc='upper left', fontsize=8)
    names = ['feasible', 'found by MPC solver', 'P1 primitive\n(same limits)']
    ours = [r['feasible_quadprog'], r['found_piqp'], r['p1_primitive_same_limits']]
    scale = r['end_states'] / THESIS['end_states']
    bx.bar(names, ours, color=['#9ecae1', '#3182bd', 'k'], label='ours')
    bx.axhline(THESIS['feasible'] * scale, color='C1', ls='--', label='thesis: 5 278 feasible')
    bx.axhline(THESIS['feasible'] * THESIS['found_fraction'] * scale, color='C3', ls=':',
               label='thesis: 85.0 % of them found (FORCES)')
    for i, v in enumerate(ours):
        bx.text(i, v, str(v), ha='center', va='bottom')
    bx.set_ylabel(f'end states (of {r["end_states"]})')
    bx.set_title(f'found {100 * r["found_fraction"]:.1f} % of the feasible ones')
    bx.legend(fontsize=8, loc='lower right')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def register(subparsers) -> None:
    """``fma experiment mpc-completeness`` (registered by fma_sim.cli.experiment)."""
    p = subparsers.add_parser('mpc-completeness', help='P2 Fig. 2.5: feasible end states the '
                              'MPC solver finds, beside the P1 primitive',
                              description=__doc__.split('\n\n')[0] + ' JSON + PNG.')
    p.add_argument('--out', default='out/mpc_completeness',
                   help='output directory (default: out/mpc_completeness)')
    p.add_argument('--side', type=int, default=100,
                   help='grid points per axis (default: 100 -> 10 000 end states)')
    p.add_argument('--chunk', type=int, default=500,
                   help='end states per trial of the campaign (default 500)')
    add_campaign_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.side < 2 or args.chunk < 1:
        print(f'error: --side must be >= 2 and --chunk >= 1, got {args.side}, {args.chunk}')
        return 2
    try:
        r = run_experiment(args.out, args.side, options_from_args(args), args.chunk)
    except (CampaignError, ValueError) as exc:
        print(f'error: {exc}')
        return 2
    print(f"feasible {r['feasible_quadprog']} of {r['end_states']} (LP agrees on "
          f"{r['quadprog_lp_agree']}; thesis 5 278 of 10 000); PIQP found {r['found_piqp']} = "
          f"{100 * r['found_fraction']:.2f} % (thesis 85.0 %, goal >= 99 %); P1 primitive "
          f"within the same limits {r['p1_primitive_same_limits']}, P1 input test "
          f"{r['p1_primitive_input_test']}")
    print(f'wrote {Path(args.out) / "mpc_completeness.json"} and .png')
    return 0
