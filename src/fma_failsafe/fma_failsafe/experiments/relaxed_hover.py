"""``fma experiment relaxed-hover``: P3's hover-solution table and propeller-cut flights.

1. Hover solutions of the P3 quadrocopter (config/vehicles/hummingbird.yaml) for the five cases
   of P3 §5.2, beside the thesis's numbers (3.31)-(3.50), with relative errors.
2. MuJoCo flights (single process, :mod:`fma_failsafe.experiments.flight`): cut 1, 2 opposing
   and 3 propellers from a 2 m hover; and P3's Fig. 3.7 protocol (start at the relaxed hover,
   1 m horizontal offset). Altitude lost, time to settle within 0.3 m, position error over
   20 s. The three-propeller flights use motors of 10 N (one propeller has to carry 7.4 N; the
   real 3.8 N motors cannot, which is why P3 only simulates that case).

Writes ``relaxed_hover.json`` and ``relaxed_hover.png`` into the output directory.
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Callable

import numpy as np

from fma_failsafe.core.attitude_lqr import design_lqr, linearise
from fma_failsafe.core.hover_solution import solve_hover
from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.experiments.flight import FlightResult, fly_propeller_cut, strong_world
from fma_msgs_py.config import load_world

# P3 §5.2, (3.31)-(3.50): sign-flipped body-relative speeds, body rates, power, hover radius
THESIS = {
    'no failure': {'failed': (), 'speeds': (438, 438, 438, 438), 'omega': (0, 0, 0),
                   'power_w': 36.9, 'radius_mm': 0},
    'one lost (4)': {'failed': (4,), 'speeds': (585, 362, 585, 0), 'omega': (0.2, 4.3, 19.5),
                     'power_w': 46.8, 'radius_mm': 6},
    'two opposing (2, 4)': {'failed': (2, 4), 'speeds': (643, 0, 643, 0), 'omega': (0, 0, 24.5),
                            'power_w': 54.1, 'radius_mm': 0},
    'two adjacent (3, 4)': {'failed': (3, 4), 'speeds': (1067, 218, 0, 0),
                            'omega': (26.0, 0, 23.3), 'power_w': 129, 'radius_mm': 9},
    'three lost (2, 3, 4)': {'failed': (2, 3, 4), 'speeds': (1103, 0, 0, 0),
                             'omega': (28.0, -1.6, 24.5), 'power_w': 141, 'radius_mm': 8},
}
FLIGHTS = {'one lost (4)': (4,), 'two opposing (2, 4)': (2, 4), 'three lost (2, 3, 4)': (2, 3, 4)}
HOVER_POINT = (0.0, 0.0, 2.0)
STRONG_THRUST_MAX = 10.0


def hover_table(vehicle: Multicopter) -> list[dict]:
    """Our solution for every thesis case, with relative errors (speeds: per non-zero entry;
    rates: ||ours - thesis|| / ||thesis||). The adjacent case has two mirror solutions of equal
    power; it is compared with sorted speeds and |rates|."""
    rows = []
    for name, ref in THESIS.items():
        sol = solve_hover(vehicle, ref['failed'])
        design = design_lqr(linearise(vehicle, sol))
        speeds = sol.reported_speeds(vehicle.spins)
        omega = sol.omega.copy()
        ref_speeds, ref_omega = np.array(ref['speeds'], float), np.array(ref['omega'], float)
        cmp_speeds, cmp_omega = speeds, omega
        if name.startswith('two adjacent'):
            cmp_speeds = np.sort(np.abs(speeds))[::-1]
            ref_speeds = np.sort(ref_speeds)[::-1]
            cmp_omega, ref_omega = np.sort(np.abs(omega))[::-1], np.sort(np.abs(ref_omega))[::-1]
        nz = ref_speeds > 0
        speed_err = float(np.max(np.abs(cmp_speeds[nz] - ref_speeds[nz]) / ref_speeds[nz]))
        ref_norm = float(np.linalg.norm(ref_omega))
        omega_err = (float(np.linalg.norm(cmp_omega - ref_omega) / ref_norm) if ref_norm > 0
                     else float(np.linalg.norm(cmp_omega)))
        rows.append({
            'case': name, 'failed': list(ref['failed']),
            'thesis': {k: (list(v) if isinstance(v, tuple) else v) for k, v in ref.items()
                       if k != 'failed'},
            'ours': {'speeds': np.round(speeds, 1).tolist(), 'omega': np.round(omega, 3).tolist(),
                     'power_w': round(sol.power, 2), 'radius_mm': round(sol.hover_radius * 1e3, 2),
                     'forces_n': np.round(sol.forces, 3).tolist(),
                     'thrust_direction': np.round(sol.thrust_direction, 4).tolist()},
            'relative_error': {'speeds': round(speed_err, 4), 'omega': round(omega_err, 4),
                               'power': round(abs(sol.power - ref['power_w']) / ref['power_w'], 4)},
            'lqr': {'controllable_rank': design.controllable_rank,
                    'closed_loop_eigenvalues': [[round(e.real, 2), round(e.imag, 2)]
                                                for e in design.closed_loop_eigenvalues],
                    'stable': design.stable, 'rate_cost_added': design.weights_adjusted},
            'within_1_percent': bool(max(speed_err, omega_err) <= 0.01),
        })
    return rows


def _plot(flights: dict[str, dict[str, FlightResult]], path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    protocols = list(next(iter(flights.values())))
    fig, axes = plt.subplots(2, len(protocols), figsize=(6 * len(protocols), 7), squeeze=False,
                             sharex=True)
    for col, protocol in enumerate(protocols):
        for name, runs in flights.items():
            r = runs[protocol]
            t = r.t - r.cut_time
            keep = (t >= -0.5) & (t <= 20.0)
            err = np.linalg.norm(r.position - r.hover, axis=1)
            axes[0, col].plot(t[keep], err[keep], label=name)
            axes[1, col].plot(t[keep], r.position[keep, 2], label=name)
        axes[0, col].axhline(0.3, color='k', lw=0.8, ls='--')
        axes[0, col].set_title(protocol)
        axes[0, col].set_ylabel('position error (m)')
        axes[0, col].set_ylim(0, 2.0)
        axes[1, col].set_ylabel('height z (m)')
        axes[1, col].set_xlabel('time after the cut / start (s)')
        axes[0, col].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run_experiment(out_dir: str | Path, repo_root: str | Path = '.', duration: float = 20.0,
                   progress: Callable[[str], None] = print) -> dict:
    """Table + flights; writes JSON and PNG into ``out_dir`` and returns the JSON content."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    world = load_world(Path(repo_root) / 'config/worlds/single.yaml')
    vehicle = Multicopter.from_vehicle_model(world.vehicles[0].model, gravity=world.gravity)
    progress('hover solutions (P3 §5.2) ...')
    table = hover_table(vehicle)
    for row in table:
        progress(f"  {row['case']:22s} ours {row['ours']['speeds']} omega {row['ours']['omega']} "
                 f"{row['ours']['power_w']} W | thesis {row['thesis']['speeds']} "
                 f"{row['thesis']['omega']} {row['thesis']['power_w']} W | err speeds "
                 f"{row['relative_error']['speeds']:.2%} omega {row['relative_error']['omega']:.2%}")
    protocols = {'cut from hover': 'hover', 'start at relaxed hover, 1 m offset': 'relaxed'}
    flights: dict[str, dict[str, FlightResult]] = {}
    metrics: dict[str, dict[str, dict]] = {}
    for name, failed in FLIGHTS.items():
        w = strong_world(world, STRONG_THRUST_MAX) if len(failed) == 3 else world
        flights[name], metrics[name] = {}, {}
        for label, start in protocols.items():
            t0 = time.monotonic()
            r = fly_propeller_cut(w, failed, after=duration, start=start, hover=HOVER_POINT)
            m = r.metrics(window=duration)
            m['thrust_max_n'] = w.vehicles[0].model.thrust_max
            m['wall_s'] = round(time.monotonic() - t0, 1)
            flights[name][label], metrics[name][label] = r, m
            progress(f"flight {name}, {label}: altitude lost {m['altitude_lost_m']:.2f} m, "
                     f"settle {m['settle_time_s']} s, max error after settle "
                     f"{m['max_error_after_settle_m']:.3f} m, RMS (last 10 s) "
                     f"{m['rms_error_last_half_m']:.3f} m ({m['wall_s']} s wall)")
    _plot(flights, out / 'relaxed_hover.png')
    result = {'hover_solutions': table, 'flights': metrics,
              'hover_point': list(HOVER_POINT), 'duration_s': duration,
              'png': str(out / 'relaxed_hover.png')}
    (out / 'relaxed_hover.json').write_text(json.dumps(result, indent=2))
    progress(f"wrote {out / 'relaxed_hover.json'} and {out / 'relaxed_hover.png'}")
    return result


def register(subparsers) -> None:
    """``fma experiment relaxed-hover`` (registered by fma_sim.cli.experiment)."""
    p = subparsers.add_parser('relaxed-hover', help='P3: hover solutions + propeller-cut flights',
                              description='P3 relaxed hover: hover-solution table beside the '
                              'thesis, MuJoCo flights cutting 1, 2 opposing and 3 propellers '
                              '(JSON + PNG). Run from the repository root.')
    p.add_argument('--out', default='out/relaxed_hover',
                   help='output directory (default: out/relaxed_hover)')
    p.add_argument('--duration', type=float, default=20.0,
                   help='seconds flown after the cut (default: 20)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not args.duration > 0:
        print(f'error: --duration must be > 0, got {args.duration:g}')
        return 2
    if not (Path.cwd() / 'config/worlds/single.yaml').is_file():
        print('error: run from the repository root (config/worlds/single.yaml not found)')
        return 2
    result = run_experiment(args.out, repo_root=Path.cwd(), duration=args.duration,
                            progress=lambda line: print(line, flush=True))
    table_ok = all(r['within_1_percent'] for r in result['hover_solutions']
                   if not r['case'].startswith('two adjacent'))
    holds = {name: runs['cut from hover']['holds_within_band']
             for name, runs in result['flights'].items()}
    print(f'hover table within 1 % of the thesis: {table_ok}; cut from hover holds 0.3 m: {holds}')
    return 0
