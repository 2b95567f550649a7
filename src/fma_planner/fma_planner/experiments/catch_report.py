"""One throw's result (from either mode) and the report of a catch campaign (P1 §9).

A throw's result holds its outcome and statistics (the numbers of the report), ``timing``
(planning compute times: wall-clock measurements, the only numbers that differ between runs of
the same throws) and ``trace`` (ball, vehicle and thrust at 50 Hz, for the plot).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fma_sim.campaign import wilson_interval

THESIS_CYCLE_MS = 3.05          # P1 Fig. 1.7: 2 812 candidates in 3.05 ms
BUDGET_MS = 20.0                # 50 Hz
NET_OFFSET = 0.18               # m, net centre above the centre of mass (P1 §9)
EXCURSION_AFTER = 3.0           # s after the catch over which the stop's excursion is measured


def window(rows: list[tuple], t0: float, t1: float) -> list[tuple]:
    return [r for r in rows if t0 <= r[0] <= t1]


def net_ball_distance(vehicle: list[tuple], ball: list[tuple], offset: float = NET_OFFSET
                      ) -> float:
    """Closest approach of the ball to the net centre (p + R e3 offset) over the samples."""
    from scipy.spatial.transform import Rotation
    if not vehicle or not ball:
        return float('nan')
    tv = np.array([r[0] for r in vehicle])
    net = np.array([r[1] for r in vehicle]) + offset * Rotation.from_quat(
        np.array([r[2] for r in vehicle])).as_matrix()[:, :, 2]
    best = np.inf
    for t, p in ball:
        i = int(np.clip(np.searchsorted(tv, t), 0, len(tv) - 1))
        best = min(best, float(np.linalg.norm(net[i] - p)))
    return best


def excursion(vehicle: list[tuple], t_catch: float, after: float = EXCURSION_AFTER
              ) -> float | None:
    """Farthest the vehicle gets from where it caught within ``after`` s (the stop)."""
    rows = window(vehicle, t_catch, t_catch + after)
    if not rows:
        return None
    p = np.array([r[1] for r in rows])
    return round(float(np.linalg.norm(p - p[0], axis=1).max()), 3)


def _trace(rows: list[tuple], t0: float, t1: float, period: float = 0.02) -> list[list[float]]:
    """``[t - t0, values...]`` of the first row in each ``period`` of [t0, t1], 4 decimals."""
    out, last = [], -1
    for r in window(rows, t0, t1):
        slot = int((r[0] - t0) / period + 1e-6)
        if slot > last:
            last = slot
            out.append([round(float(r[0] - t0), 4),
                        *np.round(np.atleast_1d(np.asarray(r[1], dtype=float)), 4).tolist()])
    return out


def throw_result(throw: int, thrown: dict, event, t_end: float, vehicle: list[tuple],
                 ball: list[tuple], thrust: list[tuple], status: list[tuple]) -> dict:
    """One throw: ``thrown`` = {time, seed, position, velocity}; ``event`` = the arena's catch or
    ball_landed (kind, stamp, values) or None; rows (t, ...) of the vehicle truth (p, q, v), the
    ball truth (p), the commanded thrust and the catcher's per-cycle status dicts."""
    t0 = thrown['time']
    cycles_all = [s for _, s in window(status, t0, t_end)]
    cycles = [s for s in cycles_all if 'compute_ms' in s]
    veh = window(vehicle, t0, t_end)
    path = np.array([r[1] for r in veh]) if veh else np.zeros((0, 3))
    caught = event is not None and event.kind == 'catch'
    out = {
        'throw': throw, 'seed': thrown.get('seed'), 'outcome': event.kind if event else 'none',
        'caught': caught, 'launch_position': list(thrown['position']),
        'launch_velocity': list(thrown['velocity']),
        'time_to_outcome': None if event is None else round(event.stamp - t0, 4),
        'relative_speed': None if not caught else float(event.values.get('relative_speed', 'nan')),
        'distance_flown': round(float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), 3)
        if len(path) > 1 else 0.0,
        'closest_net_ball': round(net_ball_distance(veh, window(ball, t0, t_end)), 4),
        'stop_excursion': excursion(vehicle, t_end) if caught else None,
        'cycles': len(cycles),
        'cycle_outcomes': {k: sum(s['_'] == k for s in cycles_all) for k in
                           sorted({s['_'] for s in cycles_all})},
        'planned_cycles': sum(s['_'] == 'planned' for s in cycles),
        'no_feasible_cycles': sum(s['_'] == 'no_feasible_catch' for s in cycles),
    }
    if cycles:
        out |= {'candidates_evaluated': int(sum(int(s['evaluated']) for s in cycles)),
                'stop_primitives': int(sum(int(s['stop_primitives']) for s in cycles))}
    out['timing'] = {'compute_ms': [round(float(s['compute_ms']), 3) for s in cycles]}
    out['trace'] = {'vehicle': _trace([(r[0], r[1]) for r in vehicle], t0, t_end + 2.0),
                    'ball': _trace(ball, t0, t_end),
                    'thrust': _trace(thrust, t0, t_end + 2.0)}
    return out


def summarize(rows: list[dict], settings: dict) -> dict:
    """The campaign's report from its trial rows (in trial order)."""
    results = [r['result'] for r in rows]
    throws = len(results)
    caught = sum(r['caught'] for r in results)
    lo, hi = wilson_interval(caught, throws)
    times = [r['time_to_outcome'] for r in results if r['caught']]
    ex = [r['stop_excursion'] for r in results if r['stop_excursion'] is not None]
    ms = [m for r in results for m in r['timing']['compute_ms']]
    per_throw = [{k: v for k, v in r.items() if k not in ('timing', 'trace')} for r in results]
    return {
        'throws': throws, 'seed': settings['seed'], 'mode': settings['mode'], 'caught': caught,
        'catch_rate': caught / throws if throws else float('nan'),
        'catch_rate_95': [round(lo, 4), round(hi, 4)], 'catch_rate_interval': 'Wilson',
        'goal_catch_rate': 0.9,
        'catch_time_s': {'median': float(np.median(times)), 'min': float(np.min(times)),
                         'max': float(np.max(times))} if times else None,
        'planning_cycles': sum(r['cycles'] for r in results),
        'stop_excursion_m': {k: round(float(f(ex)), 3) for k, f in
                             (('median', np.median), ('max', np.max))} if ex else None,
        'throw_distribution': 'fma_sim.core.throws.ThrowDistribution() defaults',
        'catcher_params': settings.get('catcher_params', {}),
        'timing': {'compute_ms_median': float(np.median(ms)) if ms else None,
                   'compute_ms_p99': float(np.percentile(ms, 99)) if ms else None},
        'per_throw': per_throw,
    }


def running_line(rows: list[dict]) -> str:
    """The progress bar's summary: catches so far."""
    caught = sum(r['result']['caught'] for r in rows)
    return f'caught {caught}/{len(rows)} ({100 * caught / max(len(rows), 1):.0f} %)'


def plot(rows: list[dict], summary: dict, path: Path) -> None:
    """One caught throw's ball and vehicle paths (side, top; like Fig. 1.7/1.9), its thrust
    against the 5-25 m/s^2 limits, and the per-cycle compute times against the 20 ms budget."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    results = [r['result'] for r in rows]
    pick = next((r for r in results if r['caught']), results[0] if results else None)
    fig, ax = plt.subplots(2, 2, figsize=(12, 9))
    if pick is not None and pick['trace']['vehicle'] and pick['trace']['ball']:
        ball = np.array(pick['trace']['ball'])[:, 1:]
        veh = np.array(pick['trace']['vehicle'])[:, 1:]
        launch = np.asarray(pick['launch_position'])
        u = (veh[0, :2] - launch[:2]) / np.linalg.norm(veh[0, :2] - launch[:2])
        horiz = lambda q: (q[:, :2] - launch[:2]) @ u                    # noqa: E731
        ax[0, 0].plot(horiz(ball), ball[:, 2], 'r-', label='ball (truth)')
        ax[0, 0].plot(horiz(veh), veh[:, 2], 'b-', label='vehicle CoM (truth)')
        ax[0, 0].plot(horiz(veh[:1]), veh[:1, 2], 'bo', label='vehicle at the throw')
        ax[0, 0].axhline(0.0, color='k', lw=0.8)
        ax[0, 0].set(xlabel='distance from the launch point along the throw (m)',
                     ylabel='height (m)', title=f'throw {pick["throw"]} (seed {pick["seed"]}): '
                     f'{pick["outcome"]} after {pick["time_to_outcome"]} s, vehicle flew '
                     f'{pick["distance_flown"]} m\n(thesis Fig. 1.9: 2.93 m in 1.63 s); '
                     f'vehicle drawn to 2 s after the outcome')
        ax[0, 0].axis('equal')
        ax[0, 0].legend(fontsize=8)
        ax[0, 1].plot(ball[:, 0], ball[:, 1], 'r-', label='ball')
        ax[0, 1].plot(veh[:, 0], veh[:, 1], 'b-', label='vehicle')
        ax[0, 1].set(xlabel='x (m)', ylabel='y (m)', title='top view')
        ax[0, 1].axis('equal')
        ax[0, 1].legend(fontsize=8)
        thrust = np.array(pick['trace']['thrust'])
        if thrust.size:
            ax[1, 0].plot(thrust[:, 0], thrust[:, 1], 'k-', label='commanded thrust')
        for f, name in ((5.0, 'f_min'), (25.0, 'f_max')):
            ax[1, 0].axhline(f, color='r', ls='--', lw=0.8, label=f'{name} = {f:g} m/s² (P1 §9)')
        ax[1, 0].set(xlabel='time since the throw (s)', ylabel='mass-normalised thrust (m/s²)',
                     title='thrust during the catch and the stop')
        ax[1, 0].legend(fontsize=8)
    ms = [m for r in results for m in r['timing']['compute_ms']]
    if ms:
        top = max(50.0, float(np.percentile(ms, 99.5)))
        above = sum(m > top for m in ms)
        ax[1, 1].hist(np.minimum(ms, top), bins=50, range=(0.0, top), color='grey',
                      label=f'{len(ms)} cycles ({above} above {top:.0f} ms in the last bin)')
    ax[1, 1].axvline(BUDGET_MS, color='r', ls='--', label='50 Hz budget 20 ms')
    ax[1, 1].axvline(THESIS_CYCLE_MS, color='g', ls='--', label='thesis: 3.05 ms (2 812 cand.)')
    lo, hi = summary['catch_rate_95']
    ax[1, 1].set(xlabel='compute time per planning cycle (ms)', ylabel='cycles',
                 title=f'{summary["caught"]}/{summary["throws"]} caught '
                 f'({100 * summary["catch_rate"]:.0f} %, 95 % {100 * lo:.0f}-{100 * hi:.0f} %, '
                 f'goal 90 %; {summary["mode"]})')
    ax[1, 1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
