"""``fma experiment catch``: randomised throws at the hovering catcher in the live arena (P1 §9).

Starts ``config/launch/catch.yaml`` (arena, mocap, radio, estimator, controller, catcher: each
its own process, real time), waits until the vehicle hovers at the catcher's home point, then
throws N balls from the arena's default throw distribution (``fma_sim.core.throws``: launched
3-4 m away, aimed within 0.7 m of the net, 0.9-1.3 s to the aim point) with seeds S, S+1, ...
Each throw ends with the arena's ``catch`` or ``ball_landed`` event; the vehicle flies its
stopping primitive, the catcher sends it home, and the next throw waits until it hovers there.

Prints one line per throw and the catch rate; writes ``catch.json`` (per throw: outcome,
catch time, distance flown, planning statistics) and ``catch.png`` (one throw's ball and
vehicle paths, side and top view, like Fig. 1.7/1.9; its thrust against the 5-25 m/s^2
limits; the per-cycle compute times against the 20 ms budget and the thesis's 3.05 ms).
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

HOME = (0.0, 0.0, 1.5)
NODES = ['arena', 'mocap', 'radio', 'mocap_estimator', 'controller', 'catcher']
THESIS_CYCLE_MS = 3.05          # P1 Fig. 1.7: 2 812 candidates in 3.05 ms
BUDGET_MS = 20.0                # 50 Hz


class _Recorder:
    """Subscriptions of the experiment: events, catcher status, truths, commands."""

    def __init__(self, node, vehicle: str, ball: str) -> None:
        from fma_msgs_py import topics
        from fma_msgs_py.conversions import msg_to_events, seconds, xyz, xyzw
        self.events: list = []
        self.status: list[tuple[float, dict[str, str]]] = []
        self.vehicle: list[tuple] = []           # (t, p, q, v)
        self.ball: list[tuple] = []              # (t, p)
        self.thrust: list[tuple[float, float]] = []

        def on_status(msg):
            for s in msg.status:
                self.status.append((seconds(msg.header.stamp),
                                    {kv.key: kv.value for kv in s.values} | {'_': s.message}))

        def on_vehicle(msg):
            self.vehicle.append((seconds(msg.header.stamp), xyz(msg.pose.pose.position),
                                 xyzw(msg.pose.pose.orientation), xyz(msg.twist.twist.linear)))

        sub = lambda spec, cb, **kw: node.create_subscription(           # noqa: E731
            topics.message_class(spec.msg_type), spec.name(**kw) if kw else spec.pattern, cb,
            topics.qos_profile(spec.qos))
        sub(topics.EVENTS, lambda m: self.events.extend(msg_to_events(m)))
        sub(topics.CATCHER_STATUS, on_status, vehicle=vehicle)
        sub(topics.TRUTH_ODOM, on_vehicle, body=vehicle)
        sub(topics.TRUTH_ODOM, lambda m: self.ball.append(
            (seconds(m.header.stamp), xyz(m.pose.pose.position))), body=ball)
        sub(topics.COMMAND, lambda m: self.thrust.append(
            (seconds(m.header.stamp), float(m.axes[0]) if m.axes else float('nan'))),
            vehicle=vehicle)

    def outcome(self, ball: str, since: float):
        for e in self.events:
            if (e.source == 'arena' and e.kind in ('catch', 'ball_landed')
                    and e.values.get('ball') == ball and e.stamp >= since - 1e-6):
                return e
        return None

    def hovering(self, home: np.ndarray, tol: float = 0.1) -> bool:
        if not self.vehicle:
            return False
        _, p, _, v = self.vehicle[-1]
        return float(np.linalg.norm(p - home)) < tol and float(np.linalg.norm(v)) < 0.2


def _window(rows: list[tuple], t0: float, t1: float) -> list[tuple]:
    return [r for r in rows if t0 <= r[0] <= t1]


def _net_ball_distance(vehicle: list[tuple], ball: list[tuple], offset: float = 0.18) -> float:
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


def _excursion(vehicle: list[tuple], t_catch: float, after: float = 3.0) -> float | None:
    """Farthest the vehicle gets from where it caught within ``after`` s (the stop)."""
    rows = _window(vehicle, t_catch, t_catch + after)
    if not rows:
        return None
    p = np.array([r[1] for r in rows])
    return round(float(np.linalg.norm(p - p[0], axis=1).max()), 3)


def _throw_summary(rec: _Recorder, i: int, thrown: dict, event, t_end: float) -> dict:
    t0 = thrown['time']
    window = [s for _, s in _window(rec.status, t0, t_end)]
    cycles = [s for s in window if 'compute_ms' in s]
    veh = _window(rec.vehicle, t0, t_end)
    path = np.array([r[1] for r in veh]) if veh else np.zeros((0, 3))
    caught = event is not None and event.kind == 'catch'
    out = {
        'throw': i, 'seed': thrown.get('seed'), 'outcome': event.kind if event else 'none',
        'caught': caught, 'launch_position': thrown['position'],
        'launch_velocity': thrown['velocity'],
        'time_to_outcome': None if event is None else round(event.stamp - t0, 4),
        'relative_speed': None if not caught else float(event.values.get('relative_speed', 'nan')),
        'distance_flown': round(float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum()), 3)
        if len(path) > 1 else 0.0,
        'closest_net_ball': round(_net_ball_distance(veh, _window(rec.ball, t0, t_end)), 4),
        'stop_excursion': _excursion(rec.vehicle, t_end) if caught else None,
        'cycles': len(cycles),
        'cycle_outcomes': {k: sum(s['_'] == k for s in window) for k in
                           sorted({s['_'] for s in window})},
        'planned_cycles': sum(s['_'] == 'planned' for s in cycles),
        'no_feasible_cycles': sum(s['_'] == 'no_feasible_catch' for s in cycles),
    }
    if cycles:
        ms = np.array([float(s['compute_ms']) for s in cycles])
        out |= {'compute_ms_median': round(float(np.median(ms)), 3),
                'compute_ms_max': round(float(ms.max()), 3),
                'candidates_evaluated': int(sum(int(s['evaluated']) for s in cycles)),
                'stop_primitives': int(sum(int(s['stop_primitives']) for s in cycles))}
    return out


def _launch_with(launch: str, catcher_params: dict, output: Path) -> str:
    """A copy of the launch file (absolute paths) with extra catcher parameters last."""
    import yaml
    src = (Path.cwd() / launch).resolve()
    spec = yaml.safe_load(src.read_text())
    spec['params'] = [str((src.parent / p).resolve()) for p in spec.get('params', [])]
    extra = output / 'catcher_overrides.yaml'
    extra.write_text(yaml.safe_dump({'catcher': {'ros__parameters': catcher_params}}))
    spec['params'].append(str(extra.resolve()))
    out = output / 'launch.yaml'
    out.write_text(yaml.safe_dump(spec, sort_keys=False))
    return str(out.resolve())


def run_experiment(throws: int, seed: int, output: Path, launch: str, home=HOME,
                   throw_timeout: float = 6.0, settle_timeout: float = 30.0,
                   catcher_params: dict | None = None, progress=print) -> dict:
    from fma_sim.cli.param_client import GraphClient
    from fma_sim.cli.throw import request_throw, throw_settings
    from fma_sim.graph import NodeGraph

    home = np.asarray(home, dtype=float)
    output.mkdir(parents=True, exist_ok=True)
    if catcher_params:
        launch = _launch_with(launch, catcher_params, output)
    results: list[dict] = []
    outcomes: list[tuple] = []
    wall0 = time.monotonic()
    with NodeGraph.from_launch_file(launch, NODES, workdir=Path.cwd()) as graph, \
            GraphClient('fma_experiment_catch', service_timeout=20.0) as client:
        rec = _Recorder(client.node, 'cf1', 'ball1')
        if not client.wait_for_clock(timeout=30.0):
            raise RuntimeError('no /clock from the arena')
        sim0 = client.now()
        for i in range(throws):
            deadline = time.monotonic() + settle_timeout
            while not rec.hovering(home) and time.monotonic() < deadline:
                client.spin_for(0.1)
            if not rec.hovering(home):
                progress(f'throw {i + 1}: vehicle not hovering at home after {settle_timeout:g} s; '
                         f'throwing anyway')
            client.spin_for(0.3)
            thrown = request_throw(client, throw_settings('cf1', 'ball1', seed=seed + i))
            event = None
            end = thrown['time'] + throw_timeout
            while client.now() < end and event is None:
                client.spin_for(0.05)
                event = rec.outcome('ball1', thrown['time'])
            t_end = event.stamp if event is not None else client.now()
            client.spin_for(0.2)
            row = _throw_summary(rec, i + 1, thrown, event, t_end)
            results.append(row)
            outcomes.append((i + 1, thrown, event, t_end))
            rate = sum(r['caught'] for r in results) / len(results)
            progress(f'throw {i + 1}/{throws} seed {row["seed"]}: {row["outcome"]:<11} '
                     f't={row["time_to_outcome"]} s  flown {row["distance_flown"]:.2f} m  '
                     f'closest {row["closest_net_ball"]:.3f} m  cycles {row["cycles"]} '
                     f'(median {row.get("compute_ms_median", float("nan")):.2f} ms)  '
                     f'caught so far {100 * rate:.0f} %')
            client.spin_for(3.0)                   # the last stop, for its excursion
        sim_time = client.now() - sim0
        launch_log = graph.output()
    results = [_throw_summary(rec, *o) for o in outcomes]
    caught = sum(r['caught'] for r in results)
    cycles_ms = [float(s['compute_ms']) for _, s in rec.status if 'compute_ms' in s]
    ex = [r['stop_excursion'] for r in results if r['stop_excursion'] is not None]
    summary = {
        'throws': throws, 'seed': seed, 'caught': caught,
        'catch_rate': caught / throws if throws else float('nan'),
        'goal_catch_rate': 0.9,
        'planning_cycles': len(cycles_ms),
        'compute_ms_median': float(np.median(cycles_ms)) if cycles_ms else None,
        'compute_ms_p99': float(np.percentile(cycles_ms, 99)) if cycles_ms else None,
        'stop_excursion_m': {k: round(float(f(ex)), 3) for k, f in
                             (('median', np.median), ('max', np.max))} if ex else None,
        'wall_time_s': round(time.monotonic() - wall0, 1), 'sim_time_s': round(sim_time, 1),
        'throw_distribution': 'fma_sim.core.throws.ThrowDistribution() defaults',
        'catcher_params': catcher_params or {},
        'per_throw': results,
    }
    (output / 'catch.json').write_text(json.dumps(summary, indent=1))
    (output / 'launch.log').write_text(launch_log)
    plot(rec, results, summary, output / 'catch.png')
    return summary


def plot(rec: _Recorder, results: list[dict], summary: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    pick = next((r for r in results if r['caught']), results[0] if results else None)
    fig, ax = plt.subplots(2, 2, figsize=(12, 9))
    if pick is not None:
        t0 = next(e.stamp for e in rec.events if e.source == 'arena' and e.kind == 'throw'
                  and e.values.get('seed') == str(pick['seed']))
        t1 = t0 + (pick['time_to_outcome'] or 2.0) + 2.0
        ball = np.array([r[1] for r in _window(rec.ball, t0, t0 + (pick['time_to_outcome']
                                                                     or 2.0))])
        veh = np.array([r[1] for r in _window(rec.vehicle, t0, t1)])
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
        thrust = np.array(_window(rec.thrust, t0, t1))
        if thrust.size:
            ax[1, 0].plot(thrust[:, 0] - t0, thrust[:, 1], 'k-', label='commanded thrust')
        for f, name in ((5.0, 'f_min'), (25.0, 'f_max')):
            ax[1, 0].axhline(f, color='r', ls='--', lw=0.8, label=f'{name} = {f:g} m/s² (P1 §9)')
        ax[1, 0].set(xlabel='time since the throw (s)', ylabel='mass-normalised thrust (m/s²)',
                     title='thrust during the catch and the stop')
        ax[1, 0].legend(fontsize=8)
    ms = [float(s['compute_ms']) for _, s in rec.status if 'compute_ms' in s]
    if ms:
        top = max(50.0, float(np.percentile(ms, 99.5)))
        above = sum(m > top for m in ms)
        ax[1, 1].hist(np.minimum(ms, top), bins=50, range=(0.0, top), color='grey',
                      label=f'{len(ms)} cycles ({above} above {top:.0f} ms in the last bin)')
    ax[1, 1].axvline(BUDGET_MS, color='r', ls='--', label='50 Hz budget 20 ms')
    ax[1, 1].axvline(THESIS_CYCLE_MS, color='g', ls='--', label='thesis: 3.05 ms (2 812 cand.)')
    ax[1, 1].set(xlabel='compute time per planning cycle (ms)', ylabel='cycles',
                 title=f'{summary["caught"]}/{summary["throws"]} caught '
                 f'({100 * summary["catch_rate"]:.0f} %, goal 90 %)')
    ax[1, 1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def register(subparsers) -> None:
    """``fma experiment catch`` (registered by fma_sim.cli.experiment)."""
    p = subparsers.add_parser('catch', help='P1 §9: randomised throws at the ball catcher',
                              description='Throw N balls (default distribution, seeds S, S+1, '
                              '...) at the catcher in the live arena (every node its own '
                              'process, real time); prints the catch rate, writes JSON + PNG. '
                              'Run from the repository root.')
    p.add_argument('--throws', type=int, default=50, help='number of throws (default 50)')
    p.add_argument('--seed', type=int, default=0, help='seed of the first throw (default 0)')
    p.add_argument('--output', default='out/catch', help='output directory (default out/catch)')
    p.add_argument('--launch', default='config/launch/catch.yaml',
                   help='launch file (default config/launch/catch.yaml)')
    p.add_argument('--set', action='append', default=[], metavar='NAME=VALUE',
                   help='catcher parameter for this run, e.g. --set stop_max_distance=1.0 '
                   '(repeatable; YAML values)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.throws < 1 or args.seed < 0:
        print(f'error: --throws must be >= 1 and --seed >= 0, got {args.throws}, {args.seed}')
        return 2
    if not (Path.cwd() / args.launch).is_file():
        print(f'error: launch file {args.launch} not found (run from the repository root)')
        return 2
    import yaml
    params = {}
    for item in args.set:
        name, sep, value = item.partition('=')
        if not sep or not name:
            print(f'error: --set expects NAME=VALUE, got {item!r}')
            return 2
        params[name] = yaml.safe_load(value)
    summary = run_experiment(args.throws, args.seed, Path(args.output), args.launch,
                             catcher_params=params,
                             progress=lambda line: print(line, flush=True))
    print(f'caught {summary["caught"]} of {summary["throws"]} '
          f'({100 * summary["catch_rate"]:.1f} %); planning cycle median '
          f'{summary["compute_ms_median"]:.2f} ms, p99 {summary["compute_ms_p99"]:.2f} ms; '
          f'wall {summary["wall_time_s"]} s; {args.output}/catch.json, {args.output}/catch.png')
    return 0
