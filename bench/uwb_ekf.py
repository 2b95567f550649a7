"""Speed of the P6 UWB + IMU estimator (``fma_estimator.core.uwb``). Prints one JSON object.

* ``imu_step_us``: one IMU sample through :meth:`UwbEstimator.imu`: input checks, the EKF-A
  prediction with the P6 process model and the prediction reset (Steps 1-2), and the
  accelerometer drag update of (6.18) (three scalar updates, one reset) when the drag
  coefficients are non-zero (``imu_step_with_drag_accelerometer_us``);
* ``range_update_us``: one range through :meth:`UwbEstimator.range`: checks, the gated
  scalar update and the measurement reset (Steps 3-4);
* the same for ``reset_mode: none``.

Goals (issue 6): ``imu_step_us <= 30``, ``range_update_us <= 40``. Inputs are recorded from
a short hover of the in-process closed loop, so the filter runs on realistic numbers.

Usage: python bench/uwb_ekf.py [--iterations 20000] [--repeats 5]
"""
from __future__ import annotations

import argparse
import json
import platform
import time

import numpy as np

from fma_estimator.core.uwb import EstimatorSettings, UwbEstimator, VehicleParams
from fma_msgs_py.anchors import load_anchors
from fma_sim.core.uwb_ranging import RangingSettings, TwoWayRanging

ANCHORS = 'config/uwb/p6_default.yaml'
DT = 1.0 / 800.0


def _inputs(n: int, rng: np.random.Generator):
    """Hover-like IMU samples and ranges of a vehicle near (0, 0, 1) m."""
    anchors = load_anchors(ANCHORS)
    ranging = TwoWayRanging(anchors, RangingSettings(), rng)
    gyro = 0.01 * rng.standard_normal((n, 3))
    accel = np.array([0.0, 0.0, 9.81]) + 0.05 * rng.standard_normal((n, 3))
    ranges = []
    for i in range(n):
        p = np.array([0.0, 0.0, 1.0]) + 0.01 * rng.standard_normal(3)
        s = ranging.exchange(i * 0.005, p)
        ranges.append((s.anchor_id, s.range, s.variance))
    return anchors, gyro, accel, ranges


def _estimator(anchors, reset_mode: str, drag: bool) -> UwbEstimator:
    v = VehicleParams(mass=0.5) if drag else VehicleParams(mass=0.5, kappa_perp=0.0, kappa_par=0.0)
    est = UwbEstimator(EstimatorSettings(vehicle=v, reset_mode=reset_mode, initial_position=(0.0, 0.0, 1.0)),
                       {a.id: a.position for a in anchors})
    est.rotors(0.0, [HOVER_SPEED] * 4)
    est.imu(0.0, [0.0, 0.0, 0.0], [0.0, 0.0, 9.81])
    return est


HOVER_SPEED = 437.4          # rad/s: kappa 4 w^2 / m = g for the 0.5 kg vehicle


def bench(reset_mode: str, n: int, repeats: int, drag: bool = False) -> dict:
    """Best-of-``repeats`` mean microseconds per IMU step and per range update, measured call
    by call in a 800 Hz IMU / 200 Hz range interleaving (as in flight, so no range is gated)."""
    rng = np.random.default_rng(0)
    anchors, gyro, accel, ranges = _inputs(256, rng)
    best_imu = best_range = float('inf')
    gated = 0.0
    clock = time.perf_counter
    speeds = (HOVER_SPEED,) * 4
    for _ in range(repeats):
        est = _estimator(anchors, reset_mode, drag)
        t_imu = t_range = 0.0
        n_range = 0
        t = 0.0
        for i in range(n):
            t += DT
            if i % 4 == 0:
                est.rotors(t, speeds)
            t0 = clock()
            est.imu(t, gyro[i & 255], accel[i & 255])
            t1 = clock()
            t_imu += t1 - t0
            if i % 4 == 0:
                a, r, v = ranges[(i // 4) & 255]
                t0 = clock()
                est.range(t, a, r, v)
                t_range += clock() - t0
                n_range += 1
        best_imu = min(best_imu, t_imu / n * 1e6)
        best_range = min(best_range, t_range / n_range * 1e6)
        assert np.all(np.isfinite(est.ekf.P)) and np.all(np.isfinite(est.ekf.x))
        c = est.counters
        assert c['range_accepted'] + c['range_gated'] == c['ranges'], c   # every range reached the update
        gated = c['range_gated'] / max(c['ranges'], 1)
    return {'imu_step_us': round(best_imu, 2), 'range_update_us': round(best_range, 2),
            'ranges_gated_fraction': round(gated, 4)}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--iterations', type=int, default=20000, help='calls per timing (default 20000)')
    p.add_argument('--repeats', type=int, default=5, help='timings per number, best is kept (default 5)')
    a = p.parse_args()
    first = bench('first_order', a.iterations, a.repeats)
    drag = bench('first_order', a.iterations, a.repeats, drag=True)
    result = {
        'states': 9,
        'imu_step_us': first['imu_step_us'],
        'range_update_us': first['range_update_us'],
        'imu_step_with_drag_accelerometer_us': drag['imu_step_us'],
        'goal': {'imu_step_us': 30.0, 'range_update_us': 40.0},
        'meets_goal': first['imu_step_us'] <= 30.0 and first['range_update_us'] <= 40.0,
        'first_order': first,
        'none': bench('none', a.iterations, a.repeats),
        'python': platform.python_version(), 'numpy': np.__version__,
    }
    print(json.dumps(result, indent=1))


if __name__ == '__main__':
    main()
