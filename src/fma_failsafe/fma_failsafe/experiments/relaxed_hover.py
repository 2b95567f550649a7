"""``fma experiment relaxed-hover``: P3's hover-solution table and propeller-cut flights.

1. Hover solutions of the P3 quadrocopter (config/vehicles/hummingbird.yaml) for the five cases
   of P3 §5.2, beside the thesis's numbers (3.31)-(3.50), with relative errors.
2. MuJoCo flights (single process, :mod:`fma_failsafe.experiments.propeller_cut_flight`): cut 1, 2 opposing
   and 3 propellers from a 2 m hover; and P3's Fig. 3.7 protocol (start at the relaxed hover,
   1 m horizontal offset). Altitude lost, time to settle within 0.3 m, position error over
   20 s. The three-propeller flights use motors of 10 N (one propeller has to carry 7.4 N; the
   real 3.8 N motors cannot, which is why P3 only simulates that case); their cut from a level
   hover starts at 7 m (``HIGH_HOVER_POINT``) to leave room for the fall.
3. Entry from a level hover with one propeller left (:mod:`fma_failsafe.experiments.spin_up_study`):
   yaw-rate bound, LQR region of attraction, search over thrust profiles.

``--profile fma_lab`` flies part 2 in the realistic arena and prints it beside P3 §5.4's real
flight with one propeller lost (a steady vertical offset of about -0.8 m, spin about n of
15.8 rad/s against 19.9 in P3's simulation). Writes ``relaxed_hover.json``,
``relaxed_hover.png`` and ``relaxed_hover_entry.png``.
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
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner
from fma_failsafe.experiments.spin_up_study import entry_study, yaw_rate_bound
from fma_failsafe.experiments.propeller_cut_flight import FlightResult, fly_propeller_cut, strong_world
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
HIGH_HOVER_POINT = (0.0, 0.0, 7.0)          # three lost, cut from a level hover: room to fall
HIGH_CUT_TIME = 9.0                         # s: the take-off to 7 m is over (6 s reach ~5 m)
STRONG_THRUST_MAX = 10.0
# P3 §5.4, single failure, real flight (Fig. 3.8): vertical offset below the setpoint (sign
# from the text: the thrust axis tilts further from gravity, the feed-forward thrust is too
# low), spin rate about n in flight and in P3's simulation
THESIS_FLIGHT = {'vertical_offset_m': -0.8, 'spin_rate_flight': 15.8, 'spin_rate_simulation': 19.9}
P3_FLIGHT = ('one lost (4)', 'start at relaxed hover, 1 m offset, P3 plain loop (no integral)')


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


def p3_flight(world, duration: float, profile: str | None) -> dict:
    """P3 §5.4's one-propeller flight (Fig. 3.8: relaxed hover, 1 m offset, P3's position loop
    without our integral action): our steady vertical offset and spin rate beside it."""
    from fma_failsafe.core.position_loop import PositionLoopParams
    flight = fly_propeller_cut(world, FLIGHTS[P3_FLIGHT[0]], after=duration, start='relaxed',
                               hover=HOVER_POINT, position=PositionLoopParams(integral_gain=0.0),
                               profile=profile)
    m = flight.metrics(window=duration)
    return {'flight': list(P3_FLIGHT), 'vertical_offset_m': m['mean_offset_last_half_m'][2],
            'spin_rate': round(float(np.linalg.norm(m['mean_rates_last_half'])), 2),
            'thesis': THESIS_FLIGHT}


def _plot(flights: dict[str, dict[str, FlightResult]], path: Path, profile: str = 'ideal') -> None:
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
        hover_z = next(iter(flights.values()))[protocol].hover[2]
        axes[1, col].axhline(hover_z + THESIS_FLIGHT['vertical_offset_m'], color='r', lw=0.8,
                             ls=':', label='P3 §5.4 real flight, one lost: offset -0.8 m')
        axes[0, col].set_title(f'{protocol} [profile {profile}]')
        axes[0, col].set_ylabel('position error (m)')
        axes[0, col].set_ylim(0, 2.0)
        axes[1, col].set_ylabel('height z (m)')
        axes[1, col].set_xlabel('time after the cut / start (s)')
        axes[0, col].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


_ARRAYS = ('hover', 't', 'position', 'rates', 'forces')


def flight_trial(trial) -> dict:
    """Campaign trial: one propeller-cut flight (``fly_propeller_cut``) and its metrics."""
    import dataclasses
    p = trial.params
    world = load_world(p['world'])
    w = strong_world(world, STRONG_THRUST_MAX) if p['strong'] else world
    t0 = time.monotonic()
    r = fly_propeller_cut(w, tuple(p['failed']), after=p['duration'], start=p['start'],
                          hover=tuple(p['hover']), cut_time=p['cut_time'],
                          profile=p.get('profile'))
    m = r.metrics(window=p['duration'])
    m['thrust_max_n'] = w.vehicles[0].model.thrust_max
    m['hover_height_m'] = p['hover'][2]
    m['wall_s'] = round(time.monotonic() - t0, 1)
    return {'metrics': m, 'flight': dataclasses.asdict(r)}


def run_experiment(out_dir: str | Path, repo_root: str | Path = '.', duration: float = 20.0,
                   progress: Callable[[str], None] = print, entry: bool = True,
                   entry_grid: tuple[int, int, int] | None = (61, 81, 41),
                   options=None, profile: str | None = None) -> dict:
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
    specs = []
    for name, failed in FLIGHTS.items():
        for label, start in protocols.items():
            high = len(failed) == 3 and start == 'hover'
            specs.append({'name': name, 'label': label, 'failed': list(failed), 'start': start,
                          'strong': len(failed) == 3, 'duration': duration,
                          'world': str((Path(repo_root) / 'config/worlds/single.yaml').resolve()),
                          'hover': list(HIGH_HOVER_POINT if high else HOVER_POINT),
                          'cut_time': HIGH_CUT_TIME if high else 6.0}
                         | ({'profile': profile} if profile else {}))
    from fma_sim.campaign import CampaignOptions, make_trials, run_campaign
    rows = run_campaign('relaxed-hover flights', make_trials(0, specs), flight_trial,
                        out / 'relaxed_hover.results.jsonl', options or CampaignOptions(),
                        {'duration': duration})
    flights: dict[str, dict[str, FlightResult]] = {}
    metrics: dict[str, dict[str, dict]] = {}
    for row in rows:
        name, label, m = row['params']['name'], row['params']['label'], row['result']['metrics']
        f = row['result']['flight']
        flights.setdefault(name, {})[label] = FlightResult(
            **{k: np.asarray(v) if k in _ARRAYS else v for k, v in f.items()})
        metrics.setdefault(name, {})[label] = m
        progress(f"flight {name}, {label}: altitude lost {m['altitude_lost_m']:.2f} m, "
                 f"settle {m['settle_time_s']} s, max error after settle "
                 f"{m['max_error_after_settle_m']:.3f} m, RMS (last 10 s) "
                 f"{m['rms_error_last_half_m']:.3f} m ({m['wall_s']} s wall)")
    _plot(flights, out / 'relaxed_hover.png', profile or 'ideal')
    p3 = p3_flight(world, duration, profile)
    progress(f"P3 §5.4 one lost, 1 m offset [profile {profile or 'ideal'}]: vertical offset "
             f"{p3['vertical_offset_m']:+.2f} m, spin {p3['spin_rate']:.1f} rad/s | thesis real "
             f"flight {THESIS_FLIGHT['vertical_offset_m']:+.1f} m, "
             f"{THESIS_FLIGHT['spin_rate_flight']} rad/s (P3 simulation "
             f"{THESIS_FLIGHT['spin_rate_simulation']})")
    result = {'hover_solutions': table, 'flights': metrics, 'profile': profile or 'ideal',
              'p3_real_flight': p3,
              'hover_point': list(HOVER_POINT), 'duration_s': duration,
              'png': str(out / 'relaxed_hover.png')}
    if entry:
        result['three_lost_entry'] = _entry(world, out, flights, progress, entry_grid)
    (out / 'relaxed_hover.json').write_text(json.dumps(result, indent=2))
    progress(f"wrote {out / 'relaxed_hover.json'} and {out / 'relaxed_hover.png'}")
    return result


def _entry(world, out: Path, flights: dict[str, dict[str, FlightResult]],
           progress: Callable[[str], None], grid: tuple[int, int, int] | None) -> dict:
    """Part 3: can the three-lost relaxed hover be entered from a level hover?"""
    model = strong_world(world, STRONG_THRUST_MAX).vehicles[0].model
    vehicle = Multicopter.from_vehicle_model(model, gravity=world.gravity)
    design = RelaxedHoverPlanner(vehicle).design(FLIGHTS['three lost (2, 3, 4)'])
    progress(f'entry from a level hover, three lost, {model.thrust_max:g} N motor ...')
    study = entry_study(vehicle, design, model.motor_time_constant, progress=progress, grid=grid)
    cut = flights['three lost (2, 3, 4)']['cut from hover']
    study['png'] = str(out / 'relaxed_hover_entry.png')
    _plot_entry(study, vehicle, design, cut, Path(study['png']))
    verdict = 'possible' if study['entry_possible'] else 'not found: no profile recovers'
    progress(f"  entry from a level hover: {verdict}; largest yaw rate "
             f"{study['largest_yaw_rate_found']:.1f} rad/s, LQR needs >= "
             f"{study['lqr_box_monte_carlo']['smallest_yaw_rate_recovered']:.1f}")
    return study


def _plot_entry(study: dict, vehicle: Multicopter, design, cut: FlightResult,
                path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(17, 4.8))
    rows = study['search']
    t = np.linspace(0.0, max(r['horizon_s'] for r in rows), 100)
    r_bar = study['hover_rates'][2]
    ax = axes[0]
    ax.plot(t, yaw_rate_bound(vehicle, design, t), 'k-', label='bound, any thrust profile')
    ax.plot([r['horizon_s'] for r in rows], [r['max_yaw_rate'] for r in rows], 'o-',
            label='largest found (profile search)')
    ax.axhline(r_bar, color='g', ls='--', label=f'relaxed hover r = {r_bar:.1f} (P3: 24.5)')
    ax.axhline(study['lqr_box_monte_carlo']['smallest_yaw_rate_recovered'], color='r', ls=':',
               label='smallest r the LQR recovers from')
    ax.set_xlabel('time after detection / horizon (s)')
    ax.set_ylabel('yaw rate r (rad/s)')
    ax.set_title('three lost: yaw rate reachable from a level hover')
    ax.legend(fontsize=7)
    roa = study['lqr_region_of_attraction']
    ax = axes[1]
    im = ax.imshow(np.array(roa['fraction_recovered']), origin='lower', aspect='auto',
                   vmin=0, vmax=1, cmap='viridis')
    ax.set_xticks(range(len(roa['tilts_deg'])), [f'{v:g}' for v in roa['tilts_deg']])
    ax.set_yticks(range(len(roa['rate_scales'])), [f'{v:g}' for v in roa['rate_scales']])
    ax.set_xlabel('tilt of n from vertical at hand-over (deg)')
    ax.set_ylabel('rates / relaxed-hover rates')
    ax.set_title('LQR region of attraction (fraction recovered)')
    fig.colorbar(im, ax=ax)
    ax = axes[2]
    tc = cut.t - cut.cut_time
    keep = (tc >= -0.5) & (tc <= 3.0)
    ax.plot(tc[keep], cut.position[keep, 2], label='height z (m)')
    ax.plot(tc[keep], cut.rates[keep, 2], label='yaw rate r (rad/s)')
    ax.axhline(r_bar, color='g', ls='--', lw=0.8, label='relaxed hover r')
    ax.axhline(0.0, color='k', lw=0.8)
    ax.set_xlabel('time after the cut (s)')
    ax.set_ylabel('z (m) / r (rad/s)')
    ax.set_title(f'MuJoCo: cut of 2, 3, 4 from a level hover at {cut.hover[2]:g} m')
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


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
    p.add_argument('--no-entry-study', dest='entry', action='store_false',
                   help='skip part 3, the search for an entry into the three-lost relaxed '
                   'hover from a level hover (about 3 min)')
    p.add_argument('--entry-grid', default='61,81,41', metavar='P,Q,R',
                   help="grid of the reachable-set estimate in part 3 (default 61,81,41; "
                   "'none' skips it; finer grids are slower and tighter)")
    p.add_argument('--profile', default=None,
                   help="realism profile of the flights: 'ideal' or 'fma_lab' (config/profiles/);"
                        " default: the world's (ideal)")
    from fma_sim.campaign import add_campaign_arguments
    add_campaign_arguments(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not args.duration > 0:
        print(f'error: --duration must be > 0, got {args.duration:g}')
        return 2
    if not (Path.cwd() / 'config/worlds/single.yaml').is_file():
        print('error: run from the repository root (config/worlds/single.yaml not found)')
        return 2
    grid_arg = getattr(args, 'entry_grid', '61,81,41')
    grid = None
    if grid_arg.lower() != 'none':
        try:
            grid = tuple(int(v) for v in grid_arg.split(','))
        except ValueError:
            grid = ()
        if len(grid) != 3 or min(grid) < 5:
            print(f"error: --entry-grid must be three integers >= 5 like 61,81,41 or 'none', "
                  f"got {grid_arg!r}")
            return 2
    from fma_sim.campaign import CampaignError, options_from_args
    try:
        if getattr(args, 'profile', None):
            from fma_sim.core.profile import load_profile
            load_profile(args.profile)                  # a bad name fails before any flight
        result = run_experiment(args.out, repo_root=Path.cwd(), duration=args.duration,
                                progress=lambda line: print(line, flush=True),
                                entry=getattr(args, 'entry', True), entry_grid=grid,
                                options=options_from_args(args) if hasattr(args, 'workers')
                                else None, profile=getattr(args, 'profile', None))
    except (CampaignError, ValueError) as exc:
        print(f'error: {exc}')
        return 2
    table_ok = all(r['within_1_percent'] for r in result['hover_solutions']
                   if not r['case'].startswith('two adjacent'))
    holds = {name: runs['cut from hover']['holds_within_band']
             for name, runs in result['flights'].items()}
    print(f'hover table within 1 % of the thesis: {table_ok}; cut from hover holds 0.3 m: {holds}')
    if 'three_lost_entry' in result:
        print(f"three lost, entry from a level hover found: "
              f"{result['three_lost_entry']['entry_possible']}")
    return 0
