"""The in-process UWB closed loop (arena core + ranging + P6 estimator + flight manager):
a short hover on the estimate alone, and the drag force hook."""
from __future__ import annotations

import numpy as np

from fma_estimator.experiments.uwb_runs import HOVER, _loop, error_stats


def test_short_hover_on_the_uwb_estimate() -> None:
    loop = _loop('.', seed=11)
    loop.take_off(HOVER, settle=4.0)
    t0 = loop.time
    loop.run_for(5.0)
    tr = loop.trace.arrays()
    stats = error_stats(tr, t0)
    assert max(stats['std_mm'][:2]) <= 36.0 and stats['std_mm'][2] <= 53.0      # P6 hover numbers
    p = np.column_stack([tr['x'], tr['y'], tr['z']])[tr['t'] >= t0]
    assert np.abs(p - np.array(HOVER)).max() < 0.15
    assert loop.estimator.counters['range_accepted'] > 900 and not loop.problems


def _mean_body_x_accel(air_drag) -> tuple[float, float]:
    """Fly towards +x; mean accelerometer x and world speed x over 0.25 s of the motion."""
    loop = _loop('.', seed=12, air_drag=air_drag)
    loop.take_off((0.0, 0.0, 1.0), settle=1.0)
    loop.flight.set_setpoint(loop.time, np.array([1.5, 0.0, 1.0]), 0.0)
    loop.run_for(1.0)
    ax, vx = [], []
    for _ in range(200):
        loop.step()
        ax.append(loop.sim.imu('cf1').accel[0])
        vx.append(loop.sim.truth('cf1').velocity[0])
    return float(np.mean(ax)), float(np.mean(vx))


def test_air_drag_reaches_the_accelerometer() -> None:
    a_drag, v_drag = _mean_body_x_accel((-1.1e-4, -2.3e-4))
    a_free, v_free = _mean_body_x_accel(None)
    assert v_drag > 0.3 and v_free > 0.3
    # (6.7): kappa_perp theta_sum / m ~ -0.4 /s, so about -0.4 v m/s^2 in the body x axis
    assert a_drag < -0.25 * v_drag
    assert abs(a_free) < 0.02
