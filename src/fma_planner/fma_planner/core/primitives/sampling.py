"""Sample a primitive into the controller's reference format
(:class:`fma_msgs_py.records.Trajectory`): positions, velocities and accelerations at a fixed
rate from t = 0 to T, the end point always included."""
from __future__ import annotations

import math

import numpy as np

from fma_msgs_py.records import Trajectory, TrajectoryPoint
from fma_planner.core.primitives.primitive import Primitives


def to_trajectory(primitives: Primitives, index: int = 0, rate_hz: float = 50.0,
                  start: float = 0.0, yaw: float = 0.0) -> Trajectory:
    """Primitive ``index`` of the batch as a Trajectory starting at sim time ``start``."""
    if not 0 <= index < len(primitives):
        raise ValueError(f'index: {index} is outside the batch of {len(primitives)}')
    if not (math.isfinite(rate_hz) and rate_hz > 0.0):
        raise ValueError(f'rate_hz: must be finite and > 0, got {rate_hz}')
    one = primitives[index]
    T = float(one.T[0])
    times = np.arange(0.0, T, 1.0 / rate_hz)
    if T - times[-1] < 1e-9:
        times = times[:-1]
    times = np.append(times, T)
    p, v, a = one.position(times)[0], one.velocity(times)[0], one.acceleration(times)[0]
    points = tuple(TrajectoryPoint(time=float(t), position=tuple(map(float, p[m])),
                                   velocity=tuple(map(float, v[m])),
                                   acceleration=tuple(map(float, a[m])), yaw=float(yaw))
                   for m, t in enumerate(times))
    return Trajectory(start=float(start), points=points)
