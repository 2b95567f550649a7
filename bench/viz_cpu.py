"""CPU cost of the viz node on the live graph. Prints one JSON object.

Starts the demo graph (arena, mocap, radio, estimator, controller, mission: take-off,
hover, waypoints) with the viz node at its default settings (20 Hz scene updates), a
Foxglove client subscribed to every scene channel (decoding nothing: a viewer's load on
the server), and measures with psutil over ``--seconds`` of wall time:

* ``viz_cpu_percent_of_one_core``: user + system CPU time of the viz process / wall time;
* ``graph_cpu_percent`` with and without the viz node (the whole graph, every process),
  so ``graph_delta_percent`` also counts what the extra DDS subscriber costs the publishers;
* frames and bytes the client received.

Usage: python bench/viz_cpu.py [--seconds 15] [--rate-hz 30] [--skip-baseline]
Wrap in ``flock /tmp/fma_heavy.lock`` on a shared machine.
"""
from __future__ import annotations

import argparse
import json
import socket
import sys
import threading
import time
from pathlib import Path

import psutil
import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'src' / 'fma_sim'))

from fma_sim.graph import NodeGraph  # noqa: E402
from fma_sim.viz.scene_builder import EVENTS, LAYERS, TRANSFORMS  # noqa: E402
from fma_sim.viz.ws_client import FoxgloveClient  # noqa: E402

PACKAGES = {'arena': 'fma_sim', 'mocap': 'fma_sim', 'radio': 'fma_sim',
            'mocap_estimator': 'fma_estimator', 'controller': 'fma_planner',
            'mission': 'fma_planner', 'viz': 'fma_sim'}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _launch(path: Path, with_viz: bool, port: int, rate_hz: float | None) -> list[str]:
    nodes = [n for n in PACKAGES if with_viz or n != 'viz']
    entries = []
    for n in nodes:
        e = {'package': PACKAGES[n], 'executable': n}
        if n == 'viz':
            e['args'] = ['-p', f'viz:port:={port}']
            if rate_hz is not None:
                e['args'] += ['-p', f'viz:rate_hz:={rate_hz}']
        entries.append(e)
    path.write_text(yaml.safe_dump({
        'params': [str(ROOT / 'config/params/sim.yaml'), str(ROOT / 'config/params/control.yaml')],
        'nodes': entries}))
    return nodes


def _cpu(procs: list[psutil.Process]) -> float:
    total = 0.0
    for p in procs:
        try:
            t = p.cpu_times()
            total += t.user + t.system
        except psutil.NoSuchProcess:
            pass
    return total


def _node_processes(graph: NodeGraph) -> dict[str, psutil.Process]:
    found = {}
    for child in psutil.Process(graph.proc.pid).children(recursive=True):
        try:
            cmd = child.cmdline()
        except psutil.Error:
            continue
        for arg in cmd[:3]:
            name = Path(arg).name
            if name in PACKAGES and Path(arg).parent.name in ('fma_sim', 'fma_estimator',
                                                               'fma_planner', 'bin'):
                found[name] = child
    return found


def run(with_viz: bool, seconds: float, rate_hz: float | None, tmp: Path) -> dict:
    port = _free_port()
    launch = tmp / f'viz_cpu_{int(with_viz)}.yaml'
    nodes = _launch(launch, with_viz, port, rate_hz)
    out: dict = {}
    with NodeGraph.from_launch_file(launch, nodes, ready_timeout=120, workdir=ROOT) as graph:
        procs = _node_processes(graph)
        missing = sorted(set(nodes) - set(procs))
        if missing:
            raise RuntimeError(f'cannot find the processes of {missing}')
        received = {'messages': 0, 'bytes': 0, 'frames': 0}
        stop = threading.Event()
        client_thread = None
        if with_viz:
            client = FoxgloveClient(f'ws://127.0.0.1:{port}')
            client.subscribe([*LAYERS, TRANSFORMS, EVENTS, '/viz/cf1/status'], timeout=30)

            def watch() -> None:
                while not stop.is_set():
                    for m in client.messages(0.5, decode_payload=False):
                        received['messages'] += 1
                        received['bytes'] += m.size
                        received['frames'] += m.topic == '/viz/vehicles'
            client_thread = threading.Thread(target=watch, daemon=True)
            client_thread.start()
        time.sleep(3.0)                     # take-off under way, discovery settled
        print(f'measuring {"with" if with_viz else "without"} viz for {seconds:g} s ...',
              file=sys.stderr, flush=True)
        all_procs = list(procs.values())
        c0, v0, w0 = _cpu(all_procs), _cpu([procs['viz']]) if with_viz else 0.0, time.monotonic()
        r0 = dict(received)
        time.sleep(seconds)
        c1, v1, w1 = _cpu(all_procs), _cpu([procs['viz']]) if with_viz else 0.0, time.monotonic()
        wall = w1 - w0
        out['graph_cpu_percent'] = round(100 * (c1 - c0) / wall, 1)
        if with_viz:
            out['viz_cpu_percent_of_one_core'] = round(100 * (v1 - v0) / wall, 2)
            out['client_frames_per_s'] = round((received['frames'] - r0['frames']) / wall, 1)
            out['client_kib_per_s'] = round((received['bytes'] - r0['bytes']) / wall / 1024, 1)
            stop.set()
            client_thread.join(timeout=2)
            client.close()
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seconds', type=float, default=15.0, help='measurement window (wall s)')
    ap.add_argument('--rate-hz', type=float, default=None,
                    help='viz rate_hz (default: the node default, 20)')
    ap.add_argument('--skip-baseline', action='store_true', help='no run without the viz node')
    args = ap.parse_args()
    import tempfile
    tmp = Path(tempfile.mkdtemp(prefix='viz_cpu_'))
    result = {'seconds': args.seconds, 'rate_hz': args.rate_hz or 20.0, 'cores': psutil.cpu_count()}
    with_viz = run(True, args.seconds, args.rate_hz, tmp)
    result.update(with_viz)
    if not args.skip_baseline:
        base = run(False, args.seconds, None, tmp)
        result['graph_cpu_percent_without_viz'] = base['graph_cpu_percent']
        result['graph_delta_percent'] = round(with_viz['graph_cpu_percent']
                                              - base['graph_cpu_percent'], 1)
    result['target_percent_of_one_core'] = 10.0
    result['met'] = result['viz_cpu_percent_of_one_core'] <= 10.0
    print(json.dumps(result, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
