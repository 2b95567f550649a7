"""A thrown ball as a point mass with quadratic air drag, and its predicted flight (P1 §9).

The model (P1 §9 names it, without values)::

    p'' = g - k |v| v          k = rho c_d A / (2 m)  [1/m]

is integrated forward with classical RK4 from an estimated state until the ball falls below a
given height (the floor, or the lowest height a catch is allowed at). :class:`BallFlight`
holds the samples and interpolates them (cubic Hermite in position, linear in velocity).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

GRAVITY = (0.0, 0.0, -9.81)


@dataclass(frozen=True)
class BallModel:
    """Gravity (m/s^2, world) and the quadratic drag coefficient ``drag`` = k (1/m)."""

    drag: float = 0.02
    gravity: tuple[float, float, float] = GRAVITY

    def __post_init__(self) -> None:
        if not (math.isfinite(self.drag) and self.drag >= 0.0):
            raise ValueError(f'ball drag: must be finite and >= 0, got {self.drag}')
        if len(self.gravity) != 3 or not all(math.isfinite(g) for g in self.gravity):
            raise ValueError(f'ball gravity: expected 3 finite values, got {self.gravity}')

    def acceleration(self, velocity: ArrayLike) -> NDArray[np.float64]:
        """p'' for one velocity (3,) or a batch (N, 3)."""
        v = np.asarray(velocity, dtype=float)
        speed = np.linalg.norm(v, axis=-1, keepdims=True)
        return np.asarray(self.gravity) - self.drag * speed * v


@dataclass(frozen=True)
class BallFlight:
    """Predicted flight: absolute times (M,), positions and velocities (M, 3); the last
    sample is where the ball crosses ``end_height`` (or the horizon)."""

    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    reaches_end_height: bool

    @property
    def start(self) -> float:
        return float(self.times[0])

    @property
    def end(self) -> float:
        return float(self.times[-1])

    def state(self, t: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Position and velocity at absolute times ``t`` (K,) -> (K, 3) each, clipped to the
        predicted span."""
        tt = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), self.times[0], self.times[-1])
        if len(self.times) == 1:
            return (np.repeat(self.positions, len(tt), axis=0),
                    np.repeat(self.velocities, len(tt), axis=0))
        i = np.clip(np.searchsorted(self.times, tt, side='right') - 1, 0, len(self.times) - 2)
        h = (self.times[i + 1] - self.times[i])[:, None]
        s = (tt[:, None] - self.times[i][:, None]) / h
        p0, p1 = self.positions[i], self.positions[i + 1]
        v0, v1 = self.velocities[i], self.velocities[i + 1]
        s2, s3 = s * s, s * s * s
        pos = ((2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0
               + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * h * v1)
        vel = (1.0 - s) * v0 + s * v1
        return pos, vel


def _hermite(s: float, p0: float, m0: float, p1: float, m1: float) -> tuple[float, float]:
    """Cubic Hermite value and d/ds at s in [0, 1] (tangents m scaled by the step)."""
    s2, s3 = s * s, s * s * s
    value = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 \
        + (s3 - s2) * m1
    slope = (6 * s2 - 6 * s) * p0 + (3 * s2 - 4 * s + 1) * m0 + (-6 * s2 + 6 * s) * p1 \
        + (3 * s2 - 2 * s) * m1
    return value, slope


def predict_flight(model: BallModel, t0: float, position: ArrayLike, velocity: ArrayLike,
                   end_height: float, horizon: float = 4.0, dt: float = 0.01) -> BallFlight:
    """RK4 integration of :class:`BallModel` from (t0, p, v) until z < ``end_height`` (the
    crossing, on the step's cubic Hermite curve, is the last sample) or ``horizon`` seconds."""
    p = [float(x) for x in np.asarray(position, dtype=float)]
    v = [float(x) for x in np.asarray(velocity, dtype=float)]
    if not (all(map(math.isfinite, p)) and all(map(math.isfinite, v))):
        raise ValueError(f'ball state is not finite: p={p} v={v}')
    if not (dt > 0.0 and horizon > 0.0):
        raise ValueError(f'prediction dt and horizon must be > 0, got {dt}, {horizon}')
    gx, gy, gz = model.gravity
    k = model.drag

    def acc(vx: float, vy: float, vz: float) -> tuple[float, float, float]:
        s = k * math.sqrt(vx * vx + vy * vy + vz * vz)
        return gx - s * vx, gy - s * vy, gz - s * vz

    times, ps, vs = [t0], [tuple(p)], [tuple(v)]
    t = t0
    reached = p[2] < end_height
    steps = int(math.ceil(horizon / dt))
    for _ in range(steps if not reached else 0):
        px, py, pz = p
        vx, vy, vz = v
        a1 = acc(vx, vy, vz)
        h2 = 0.5 * dt
        v2 = (vx + h2 * a1[0], vy + h2 * a1[1], vz + h2 * a1[2])
        a2 = acc(*v2)
        v3 = (vx + h2 * a2[0], vy + h2 * a2[1], vz + h2 * a2[2])
        a3 = acc(*v3)
        v4 = (vx + dt * a3[0], vy + dt * a3[1], vz + dt * a3[2])
        a4 = acc(*v4)
        w = dt / 6.0
        p = [px + w * (vx + 2 * v2[0] + 2 * v3[0] + v4[0]),
             py + w * (vy + 2 * v2[1] + 2 * v3[1] + v4[1]),
             pz + w * (vz + 2 * v2[2] + 2 * v3[2] + v4[2])]
        v = [vx + w * (a1[0] + 2 * a2[0] + 2 * a3[0] + a4[0]),
             vy + w * (a1[1] + 2 * a2[1] + 2 * a3[1] + a4[1]),
             vz + w * (a1[2] + 2 * a2[2] + 2 * a3[2] + a4[2])]
        t += dt
        if p[2] < end_height:
            # the crossing on the cubic Hermite curve of the step (Newton from the secant)
            s = (pz - end_height) / (pz - p[2])
            for _ in range(4):
                z, dz = _hermite(s, pz, vz * dt, p[2], v[2] * dt)
                if dz != 0.0:
                    s = min(max(s - (z - end_height) / dz, 0.0), 1.0)
            xy = [_hermite(s, (px, py)[i], (vx, vy)[i] * dt, p[i], v[i] * dt)[0]
                  for i in range(2)]
            times.append(t - dt + s * dt)
            ps.append((xy[0], xy[1], end_height))
            vs.append((vx + s * (v[0] - vx), vy + s * (v[1] - vy), vz + s * (v[2] - vz)))
            reached = True
            break
        times.append(t)
        ps.append(tuple(p))
        vs.append(tuple(v))
    return BallFlight(np.array(times), np.array(ps), np.array(vs), reached)
