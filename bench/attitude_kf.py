"""Speed of the attitude Kalman filters (P5) on a 9-state problem. Prints one JSON object.

The filter is EKF-A with the 9-state IMU model of ``core/attitude/inertial_model.py``
(position, velocity, attitude error; gyro + accelerometer input at 1 kHz) and the scalar
range measurement of ``core/uwb/mm_range.py`` (a UWB-like range to one of five
anchors) -- the structure of the P6 estimator.

* ``predict_us``: one EKF-A prediction incl. the first-order prediction reset (Steps 1-2);
* ``scalar_update_us``: one scalar range update incl. the first-order measurement reset
  (Steps 3-4);
* the same with the other resets, the scalar update without its reset (several updates
  sharing one reset), and UKF-A for comparison.

Goals (issue 5): ``predict_us <= 30``, ``scalar_update_us <= 40``.

Usage: python bench/attitude_kf.py [--iterations 20000] [--repeats 5]
"""
from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from fma_estimator.core.attitude import EKFA, UKFA
from fma_estimator.core.attitude.inertial_model import InertialProcess
from fma_estimator.core.attitude.rotations import exp_rotvec
from fma_estimator.core.uwb.mm_range import RangeModel

ANCHORS = [(-4.0, -3.0, 0.0), (4.0, -3.0, 0.0), (0.0, 4.0, 0.0), (-4.0, 3.0, 1.7), (4.0, 3.0, 1.7)]
DT = 0.001


def _setup(kind: str, reset_mode: str):
    process = InertialProcess(gyro_var=0.01, accel_var=9.0, dt=DT)
    ranges = [RangeModel(9, a, 0.25 ** 2) for a in ANCHORS]
    x0 = np.r_[0.1, 0.2, 1.0, 0.05, -0.02, 0.0, 0.0, 0.0, 0.0]
    P0 = np.diag([0.01] * 3 + [0.04] * 3 + [1e-3] * 3)
    cls = EKFA if kind == 'ekf' else UKFA
    f = cls(x0, P0, exp_rotvec([0.1, -0.2, 0.3]), reset_mode=reset_mode)
    rng = np.random.default_rng(0)
    inputs = [(np.array([0.3, -0.2, 1.0]) + 0.1 * rng.standard_normal(3),
               np.array([0.1, -0.1, 9.81]) + 0.5 * rng.standard_normal(3), DT) for _ in range(64)]
    truth = np.array([0.1, 0.2, 1.0])
    zs = [float(np.linalg.norm(truth - np.array(a))) + 0.05 * rng.standard_normal() for a in ANCHORS]
    return f, process, ranges, inputs, zs


def _time(fn, n: int, repeats: int) -> float:
    """Best-of-``repeats`` microseconds per call of ``fn(i)``."""
    best = float('inf')
    for _ in range(repeats):
        t0 = time.perf_counter()
        for i in range(n):
            fn(i)
        best = min(best, (time.perf_counter() - t0) / n * 1e6)
    return best


def bench(kind: str, reset_mode: str, n: int, repeats: int) -> dict:
    f, process, ranges, inputs, zs = _setup(kind, reset_mode)
    if kind == 'ekf':
        predict = lambda i: f.predict(process, inputs[i & 63])                     # noqa: E731
        update = lambda i: f.update(ranges[i % 5], zs[i % 5])                      # noqa: E731
        update_nr = lambda i: f.update(ranges[i % 5], zs[i % 5], reset=False)      # noqa: E731
    else:
        predict = lambda i: f.predict(process, inputs[i & 63])                     # noqa: E731
        update = lambda i: f.update(ranges[i % 5], zs[i % 5])                      # noqa: E731
        update_nr = None
    out = {'predict_us': _time(predict, n, repeats), 'scalar_update_us': _time(update, n, repeats)}
    if update_nr is not None:
        out['scalar_update_without_reset_us'] = _time(update_nr, n, repeats)
    assert np.all(np.isfinite(f.P)) and np.all(np.isfinite(f.x))
    return {k: round(v, 2) for k, v in out.items()}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--iterations', type=int, default=20000, help='calls per timing (default 20000)')
    p.add_argument('--repeats', type=int, default=5, help='timings per number, best is kept (default 5)')
    a = p.parse_args()
    n_slow = max(200, a.iterations // 20)
    ekf = bench('ekf', 'first_order', a.iterations, a.repeats)
    result = {
        'states': 9,
        'predict_us': ekf['predict_us'],
        'scalar_update_us': ekf['scalar_update_us'],
        'goal': {'predict_us': 30.0, 'scalar_update_us': 40.0},
        'meets_goal': ekf['predict_us'] <= 30.0 and ekf['scalar_update_us'] <= 40.0,
        'ekf_first_order': ekf,
        'ekf_none': bench('ekf', 'none', a.iterations, a.repeats),
        'ekf_unscented': bench('ekf', 'unscented', n_slow, a.repeats),
        'ukf_unscented': bench('ukf', 'unscented', n_slow, a.repeats),
        'ukf_first_order': bench('ukf', 'first_order', n_slow, a.repeats),
        'python': platform.python_version(), 'numpy': np.__version__,
    }
    print(json.dumps(result, indent=1))


if __name__ == '__main__':
    main()
