"""Fleet scaling on the live graph: real-time factor and CPU per sim second for N vehicles.

For each N it runs ``fma launch config/launch/fleet.yaml --world config/worlds/fleetN.yaml``
(N = 1: ``single.yaml``): arena, mocap, radio and per vehicle mocap_estimator, controller,
mission (take-off, hover, a 0.5 m square). After ``--warmup`` sim seconds it samples, with
psutil, the user + system CPU time of every node process and the sim time (from ``/clock``)
and wall time; again ``--window`` sim seconds later. Printed as one JSON object:

* ``rtf``: sim seconds / wall seconds over the window (1.0 = real time);
* ``cpu_per_sim_s``: CPU seconds per sim second, in total and per node kind (summed over the
  vehicles), plus ``per_vehicle`` (the per-vehicle nodes of one vehicle);
* ``cores_busy``: CPU seconds per wall second (2.0 = both cores of the CI machine).

Usage: python bench/fleet_cpu.py [--vehicles 1 2 4 8 16] [--warmup 3] [--window 10]
                                [--png out/fleet_cpu.png]   (the scaling curve)
Run it on a quiet machine (the numbers are only as good as the CPU the graph gets).
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil

from fma_sim.campaign.worker_domains import own_domain

ROOT = Path(__file__).resolve().parent.parent
PER_VEHICLE = ('mocap_estimator', 'controller', 'mission')


def _world(n: int) -> Path:
    return ROOT / 'config/worlds' / ('single.yaml' if n == 1 else f'fleet{n}.yaml')


def _node_kind(proc: psutil.Process) -> str | None:
    try:
        cmd = proc.cmdline()
    except psutil.Error:
        return None
    for part in cmd:
        if '/lib/fma_' in part:
            return Path(part).name
    return None


def _cpu(procs: dict[int, tuple[str, psutil.Process]]) -> dict[int, float]:
    out = {}
    for pid, (_, p) in procs.items():
        try:
            t = p.cpu_times()
            out[pid] = t.user + t.system
        except psutil.Error:
            pass
    return out


def measure(n: int, warmup: float, window: float, ready_timeout: float) -> dict:
    from fma_sim.cli.param_client import GraphClient

    fma = Path(sys.executable).parent / 'fma'
    launch = subprocess.Popen(
        [str(fma), 'launch', str(ROOT / 'config/launch/fleet.yaml'), '--world', str(_world(n)),
         '--duration', str(warmup + window + 1.0), '--quiet'], cwd=ROOT,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=dict(os.environ))
    ready = threading.Event()
    lines: list[str] = []

    def pump() -> None:
        for line in launch.stderr:
            lines.append(line)
            if line.startswith('[fma launch] all ') and ' ready in ' in line:
                ready.set()
    threading.Thread(target=pump, daemon=True).start()
    try:
        if not ready.wait(ready_timeout):
            raise RuntimeError(f'{n} vehicles: graph not ready in {ready_timeout:g} s:\n'
                               + ''.join(lines[-15:]))
        procs = {}
        for p in psutil.Process(launch.pid).children(recursive=True):
            kind = _node_kind(p)
            if kind:
                procs[p.pid] = (kind, p)
        with GraphClient('fleet_cpu_bench') as client:
            if not client.wait_for_clock(timeout=30.0):
                raise RuntimeError('no /clock')
            client.sleep_until(warmup)
            cpu0, sim0, wall0 = _cpu(procs), client.now(), time.monotonic()
            client.sleep_until(warmup + window)
            cpu1, sim1, wall1 = _cpu(procs), client.now(), time.monotonic()
    finally:
        launch.wait(timeout=120)
    sim, wall = sim1 - sim0, wall1 - wall0
    by_kind: dict[str, float] = {}
    for pid, (kind, _) in procs.items():
        if pid in cpu0 and pid in cpu1:
            by_kind[kind] = by_kind.get(kind, 0.0) + (cpu1[pid] - cpu0[pid]) / sim
    total = sum(by_kind.values())
    return {'vehicles': n, 'processes': len(procs), 'sim_s': round(sim, 3),
            'wall_s': round(wall, 3), 'rtf': round(sim / wall, 3),
            'cpu_per_sim_s': {'total': round(total, 3),
                              **{k: round(v, 3) for k, v in sorted(by_kind.items())},
                              'per_vehicle': round(sum(by_kind.get(k, 0.0) for k in PER_VEHICLE)
                                                   / n, 3)},
            'cores_busy': round(total * sim / wall, 3), 'launch_exit': launch.returncode}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--vehicles', type=int, nargs='+', default=[1, 2, 4, 8, 16],
                    choices=[1, 2, 4, 8, 16])
    ap.add_argument('--warmup', type=float, default=3.0, help='sim s before the window')
    ap.add_argument('--window', type=float, default=10.0, help='sim s measured')
    ap.add_argument('--ready-timeout', type=float, default=300.0, help='wall s')
    ap.add_argument('--png', type=Path, help='plot RTF and CPU per sim second against N')
    args = ap.parse_args()
    own_domain()
    results = []
    for n in args.vehicles:
        print(f'fleet_cpu: {n} vehicle(s) ...', file=sys.stderr, flush=True)
        results.append(measure(n, args.warmup, args.window, args.ready_timeout))
        print(f'fleet_cpu: {n}: rtf {results[-1]["rtf"]}, '
              f'{results[-1]["cpu_per_sim_s"]["total"]} CPU s per sim s', file=sys.stderr)
    print(json.dumps({'bench': 'fleet_cpu', 'mode': 'live', 'cpu_count': psutil.cpu_count(),
                      'results': results}, indent=2))
    if args.png:
        plot(results, args.png)
        print(f'plot: {args.png}', file=sys.stderr)
    return 0


def plot(results: list[dict], path: Path) -> None:
    """Real-time factor and CPU seconds per sim second against the number of vehicles."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    n = [r['vehicles'] for r in results]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.plot(n, [r['rtf'] for r in results], 'o-')
    a.axhline(0.98, color='grey', ls='--', label='goal 0.98')
    a.set(xlabel='vehicles', ylabel='real-time factor', xscale='log', title='live graph')
    a.set_xticks(n, [str(x) for x in n])
    a.legend()
    b.plot(n, [r['cpu_per_sim_s']['total'] for r in results], 'o-', label='whole graph')
    b.plot(n, [r['cpu_per_sim_s']['per_vehicle'] * r['vehicles'] for r in results], 's-',
           label='per-vehicle nodes')
    b.axhline(psutil.cpu_count(), color='grey', ls='--', label=f'{psutil.cpu_count()} cores')
    b.set(xlabel='vehicles', ylabel='CPU s per sim s', xscale='log', yscale='log',
          title='CPU per sim second')
    b.set_xticks(n, [str(x) for x in n])
    b.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)


if __name__ == '__main__':
    raise SystemExit(main())
