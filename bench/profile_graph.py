"""Where a live node graph spends its CPU: py-spy on every node process at once.

Starts a launch file with ``fma launch`` (its own ROS domain), waits ``--settle`` wall seconds,
records every node process with ``py-spy record`` for ``--seconds``, and prints per node its
CPU share (psutil) and the Python call paths that took most of it (the first frames below the
executor loop, so "rclpy executor" vs "message conversion" vs the node's own work is plain).
``--native`` includes C/C++ frames (DDS, rclpy's C++ executor, numpy). Needs py-spy
(``pip install -r requirements-dev.txt``; as root, or with ptrace permitted).

Prints one JSON object; ``--flamegraph DIR`` also writes one py-spy SVG per node.

Usage: python bench/profile_graph.py [config/launch/hover.yaml] [--seconds 6] [--native]
"""
from __future__ import annotations

import argparse
import collections
import json
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import psutil

from fma_sim.campaign.worker_domains import own_domain

ROOT = Path(__file__).resolve().parent.parent
LOOP_FRAMES = ('run_nodes', 'run_node')     # the executor loop of every fma process


def _label(proc: psutil.Process) -> str:
    cmd = proc.cmdline()
    name = next((a.split(':=', 1)[1] for a in cmd if a.startswith('__node:=')), None)
    if '-m' in cmd and 'fma_msgs_py.container' in cmd:
        return cmd[cmd.index('--name') + 1]
    return name or (Path(cmd[1]).name if len(cmd) > 1 else proc.name())


def _top_paths(raw: Path, depth: int, top: int) -> tuple[int, list[tuple[str, float]]]:
    counts: collections.Counter[str] = collections.Counter()
    total = 0
    for line in raw.read_text().splitlines():
        stack, _, n = line.rpartition(' ')
        if not n.isdigit():
            continue
        total += int(n)
        frames = [f.split(' (')[0] for f in stack.split(';')]
        frames = [f for f in frames if not f.startswith('0x')]    # native frames without symbols
        loop = max((i for i, f in enumerate(frames) if f in LOOP_FRAMES), default=-1)
        below = frames[loop + 1:loop + 1 + depth] if loop >= 0 else frames[-depth:]
        counts[' > '.join(below) or '(executor, in C++)'] += int(n)
    return total, [(k, round(100.0 * v / max(total, 1), 1)) for k, v in counts.most_common(top)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('launch', nargs='?', default='config/launch/hover.yaml')
    ap.add_argument('--seconds', type=float, default=6.0, help='py-spy recording (wall s)')
    ap.add_argument('--settle', type=float, default=4.0, help='wall s after start-up first')
    ap.add_argument('--rate', type=int, default=250, help='py-spy samples per second')
    ap.add_argument('--depth', type=int, default=3, help='frames per call path')
    ap.add_argument('--top', type=int, default=8, help='call paths per node')
    ap.add_argument('--native', action='store_true', help='include C/C++ frames')
    ap.add_argument('--flamegraph', type=Path, metavar='DIR', help='also write SVGs here')
    ap.add_argument('--compose', action='store_true', help='fma launch --compose')
    ap.add_argument('--lockstep', action='store_true', help='fma launch --lockstep')
    args = ap.parse_args()
    pyspy = shutil.which('py-spy') or str(Path(sys.executable).parent / 'py-spy')
    if not Path(pyspy).exists():
        ap.error('py-spy not found: pip install -r requirements-dev.txt')
    own_domain()
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    cmd = [sys.executable, '-m', 'fma_sim.cli.main', 'launch', args.launch, '--quiet',
           '--duration', f'{args.settle + args.seconds + 30:g}']
    cmd += (['--lockstep'] if args.lockstep else []) + (['--compose'] if args.compose else [])
    launcher = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
    try:
        for line in launcher.stdout:
            print(line.rstrip(), file=sys.stderr)
            if 'ready in' in line:
                break
        # keep reading: a full pipe would block the launcher and, behind it, the nodes' logs
        threading.Thread(target=lambda: [None for _ in launcher.stdout], daemon=True).start()
        time.sleep(args.settle)
        procs = {_label(p): p for p in psutil.Process(launcher.pid).children(recursive=True)}
        out: dict = {'bench': 'profile_graph', 'launch': args.launch, 'seconds': args.seconds,
                     'native': args.native, 'nodes': {}}
        with tempfile.TemporaryDirectory() as tmp:
            spies, cpu0 = {}, {}
            for label, p in procs.items():
                cpu0[label] = sum(p.cpu_times()[:2])
                raw = Path(tmp) / f'{label}.txt'
                # py-spy reads native stacks only from a paused process: --native samples
                # block the node briefly (it runs slower: shares, not absolute times)
                spy = [pyspy, 'record', '-p', str(p.pid), '-d', f'{args.seconds:g}', '-r',
                       str(args.rate), '-f', 'raw', '-o', str(raw),
                       '--native' if args.native else '--nonblocking']
                spies[label] = (subprocess.Popen(spy, stdout=subprocess.DEVNULL,
                                                 stderr=subprocess.DEVNULL), raw)
                if args.flamegraph:
                    args.flamegraph.mkdir(parents=True, exist_ok=True)
                    svg = spy[:-5] + ['-o', str(args.flamegraph / f'{label}.svg'), spy[-1]]
                    spies[label + ' (svg)'] = (subprocess.Popen(svg, stdout=subprocess.DEVNULL,
                                                                stderr=subprocess.DEVNULL), None)
            t0 = time.monotonic()
            for spy, _ in spies.values():
                spy.wait(timeout=args.seconds + 60)
            wall = time.monotonic() - t0
            for label, p in procs.items():
                _, raw = spies[label]
                share = 100.0 * (sum(p.cpu_times()[:2]) - cpu0[label]) / wall
                samples, paths = _top_paths(raw, args.depth, args.top) if raw.exists() else (0, [])
                out['nodes'][label] = {'cpu_percent_of_core': round(share, 1),
                                       'samples': samples, 'top_paths_percent': paths}
    finally:
        launcher.terminate()
        try:
            launcher.wait(timeout=30)
        except subprocess.TimeoutExpired:
            launcher.kill()
    print(json.dumps(out, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
