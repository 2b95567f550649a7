"""Motion primitive throughput (P1 §8) on one core. Prints one JSON object.

Distribution of P1 §8 (``rest``): start at rest at the origin, end position uniform in a 4 m
box centred at the origin, end velocity in [-2, 2] m/s and acceleration in [-2, 2] m/s^2 per
axis, T uniform in [0.2, 10] s; f in [5, 25] m/s^2, w_max 20 rad/s, dt_min 0.02 s; position
constraint: the 6 faces of the 4 m box. ``moving``: the same ends from random non-rest starts
(position in the inner 2 m box, velocity and acceleration in [-2, 2] per axis).

Rates are primitives per second of process CPU time (``rate_per_cpu_s``: one thread, so
one core, and robust against other processes on a shared machine) and of wall time
(``rate_per_wall_s``), through the public batch API (``generate``,
``input_feasibility``, ``plane_feasible`` x 6 or ``box_feasible``), in batches of ``--batch``
(the catcher's cycle is ~10^4), with the input arrays drawn outside the timed region. The
first call of every compiled kernel (numba compile or cache load) is reported separately and
excluded from the rates; ``cold_compile_s`` compiles from scratch in a child process with an
empty cache directory.

Usage: python bench/primitives.py [--count 2000000] [--numpy-count 200000] [--batch 100000]
                                  [--seed 1] [--skip-cold] [--pin]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
LIMITS = dict(f_min=5.0, f_max=25.0, w_max=20.0, dt_min=0.02)
LOWER, UPPER = np.full(3, -2.0), np.full(3, 2.0)
FACES = [(np.eye(3)[k] * s * 2.0, -np.eye(3)[k] * s) for k in range(3) for s in (-1.0, 1.0)]


def draw(rng: np.random.Generator, n: int, moving: bool) -> tuple:
    if moving:
        p0, v0, a0 = rng.uniform(-1, 1, (n, 3)), rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3))
    else:
        p0 = v0 = a0 = np.zeros(3)
    return (p0, v0, a0, rng.uniform(0.2, 10.0, n), rng.uniform(-2, 2, (n, 3)),
            rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3)))


def run(count: int, batch: int, seed: int, moving: bool, backend: str) -> dict:
    from fma_planner.core.primitives import InputFeasibility, generate

    rng = np.random.default_rng(seed)
    keys = ('generate', 'input', 'planes6', 'box', 'box_feasible_only', 'input_breadth')
    wall = dict.fromkeys(keys, 0.0)
    cpu = dict.fromkeys(keys, 0.0)
    counts = dict(depth=np.zeros(3), breadth=np.zeros(3), box=0, box_of_feasible=0)
    done = 0
    while done < count:
        n = min(batch, count - done)
        args = draw(rng, n, moving)
        stamps = [(time.perf_counter(), time.process_time())]
        P = generate(*args, backend=backend)
        stamps.append((time.perf_counter(), time.process_time()))
        codes = P.input_feasibility(**LIMITS, backend=backend)
        stamps.append((time.perf_counter(), time.process_time()))
        inside = np.ones(n, dtype=bool)
        for point, normal in FACES:
            inside &= P.plane_feasible(point, normal, backend=backend)
        stamps.append((time.perf_counter(), time.process_time()))
        box = P.box_feasible(LOWER, UPPER, backend=backend)
        stamps.append((time.perf_counter(), time.process_time()))
        feasible = codes == InputFeasibility.FEASIBLE
        box_f = P.box_feasible(LOWER, UPPER, where=feasible, backend=backend)
        stamps.append((time.perf_counter(), time.process_time()))
        breadth = P.input_feasibility(**LIMITS, order='breadth', backend=backend)
        stamps.append((time.perf_counter(), time.process_time()))
        for m, key in enumerate(keys):
            wall[key] += stamps[m + 1][0] - stamps[m][0]
            cpu[key] += stamps[m + 1][1] - stamps[m][1]
        if not np.array_equal(inside, box):
            raise RuntimeError('box helper and six planes disagree')
        counts['depth'] += np.bincount(codes, minlength=3)
        counts['breadth'] += np.bincount(breadth, minlength=3)
        counts['box'] += int(box.sum())
        counts['box_of_feasible'] += int(box_f.sum())
        done += n
        print(f'  {backend} {"moving" if moving else "rest"}: {done}/{count}', file=sys.stderr)

    def rates(clock: dict) -> dict:
        def rate(*stages: str) -> int:
            return round(count / max(sum(clock[k] for k in stages), 1e-9))
        return {'generate': rate('generate'),
                'generate_input': rate('generate', 'input'),
                'generate_input_6planes': rate('generate', 'input', 'planes6'),
                'generate_input_box': rate('generate', 'input', 'box'),
                'generate_input_box_on_feasible': rate('generate', 'input', 'box_feasible_only'),
                'input_breadth_alone': rate('input_breadth')}

    def split(c: np.ndarray) -> dict:
        return {name: round(100.0 * c[v] / count, 3)
                for name, v in (('feasible', 0), ('indeterminable', 1), ('infeasible', 2))}

    n_feasible = counts['depth'][0]
    return {
        'primitives': count, 'batch': batch,
        'rate_per_cpu_s': rates(cpu),
        'rate_per_wall_s': rates(wall),
        'cpu_seconds': {k: round(v, 4) for k, v in cpu.items()},
        'wall_seconds': {k: round(v, 4) for k, v in wall.items()},
        'split_percent_depth_first': split(counts['depth']),
        'split_percent_breadth_first': split(counts['breadth']),
        'inside_box_percent': round(100.0 * counts['box'] / count, 3),
        'inside_box_percent_of_input_feasible': round(100.0 * counts['box_of_feasible']
                                                      / max(n_feasible, 1), 3),
    }


def first_calls() -> dict:
    """Time the first call of every kernel (compile, or load from the cache)."""
    from fma_planner.core.primitives import generate, jit

    cache_dir = os.environ.get('NUMBA_CACHE_DIR') or str(Path(jit.__file__).parent
                                                         / '__pycache__')
    cached = sorted(Path(cache_dir).glob('*.nbi')) if Path(cache_dir).exists() else []
    out = {'numba': jit.HAVE_NUMBA, 'cache_enabled': jit.CACHE, 'cache_dir': cache_dir,
           'cache_index_files_before': len(cached)}
    if not jit.HAVE_NUMBA:
        return out
    import numba
    out['numba_version'] = numba.__version__
    args = draw(np.random.default_rng(0), 10, False)
    t0 = time.perf_counter()
    P = generate(*args, backend='numba')
    t1 = time.perf_counter()
    P.input_feasibility(**LIMITS, backend='numba')
    t2 = time.perf_counter()
    P.plane_feasible(*FACES[0], backend='numba')
    t3 = time.perf_counter()
    P.box_feasible(LOWER, UPPER, backend='numba')
    t4 = time.perf_counter()
    out['first_call_s'] = {'generate': round(t1 - t0, 3), 'input': round(t2 - t1, 3),
                           'plane': round(t3 - t2, 3), 'box': round(t4 - t3, 3),
                           'total': round(t4 - t0, 3)}
    return out


def cold_compile() -> dict:
    """First calls in a child process with an empty numba cache directory."""
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=tmp)
        env['PYTHONPATH'] = str(ROOT / 'bench') + os.pathsep + env.get('PYTHONPATH', '')
        code = 'import json, primitives; print(json.dumps(primitives.first_calls()))'
        child = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True,
                               text=True, timeout=600)
        if child.returncode != 0:
            return {'error': child.stderr.strip().splitlines()[-1:]}
        result = json.loads(child.stdout.strip().splitlines()[-1])
        return {'first_call_s': result.get('first_call_s'),
                'cache_index_files_before': result.get('cache_index_files_before')}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--count', type=int, default=2_000_000, help='primitives per numba run')
    ap.add_argument('--numpy-count', type=int, default=200_000,
                    help='primitives for the plain-numpy run (0 to skip)')
    ap.add_argument('--batch', type=int, default=100_000, help='primitives per API call')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--skip-cold', action='store_true', help='no cold-compile child process')
    ap.add_argument('--pin', action='store_true',
                    help='pin to one CPU (on a shared machine this can cost more than it helps)')
    a = ap.parse_args()
    if a.count <= 0 or a.batch <= 0 or a.numpy_count < 0:
        ap.error('--count and --batch must be > 0, --numpy-count >= 0')
    result: dict = {'machine': {'cpus': os.cpu_count(), 'load_average': os.getloadavg()}}
    if a.pin and hasattr(os, 'sched_setaffinity'):
        cpu = max(os.sched_getaffinity(0))
        os.sched_setaffinity(0, {cpu})
        result['machine']['pinned_cpu'] = cpu
    result['compile'] = first_calls()
    if not a.skip_cold and result['compile']['numba']:
        print('  cold compile in a child process ...', file=sys.stderr)
        result['compile']['cold'] = cold_compile()
    result['limits'] = LIMITS
    from fma_planner.core.primitives import jit
    if jit.HAVE_NUMBA:
        result['numba'] = {'rest': run(a.count, a.batch, a.seed, False, 'numba'),
                           'moving': run(a.count, a.batch, a.seed + 1, True, 'numba')}
    if a.numpy_count:
        result['numpy'] = {'rest': run(a.numpy_count, a.batch, a.seed, False, 'numpy'),
                           'moving': run(a.numpy_count, a.batch, a.seed + 1, True, 'numpy')}
    result['paper'] = {'split_percent': {'feasible': 91.6, 'indeterminable': 2.0,
                                         'infeasible': 6.4},
                       'cpp_rate_per_s': {'generate_input_6planes': 950_000,
                                          'generate_input': 1_300_000}}
    print(json.dumps(result, indent=1))


if __name__ == '__main__':
    main()
