"""Feasible references for the tracking controller: shaped setpoints and sampled trajectories.

Setpoints (position + yaw) may jump; :class:`ReferenceShaper` turns them into a reference the
vehicle can follow without saturating: speed <= ``max_speed``, acceleration <= ``max_accel``
(3-D norms), yaw rate <= ``max_yaw_rate``. Per step ``dt`` the reference velocity is steered
towards the braking-curve velocity along the line to the target::

    v_goal = u * min(max_speed, sqrt(2 max_accel d), k d)      (d distance, u unit direction)
    a = clip_norm((v_goal - v) / dt, max_accel),  v += a dt,  p += v dt

``sqrt(2 a d)`` is the speed from which a constant deceleration ``max_accel`` stops exactly at
the target; the linear term ``k d`` (``k = final_gain``) replaces it close to the target, where
the square root is infinitely steep and would chatter at a discrete rate.

Trajectories (:class:`fma_msgs_py.records.Trajectory`) are sampled by linear interpolation of
position, velocity, acceleration and yaw between points; before the first point the first point
is held, after the last point its position and yaw are held at rest.

:class:`ReferenceGenerator` switches between the two: whichever arrived last is followed; a
setpoint that replaces a trajectory starts shaping from the reference in use, so the reference
stays continuous.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param
from fma_msgs_py.records import Trajectory
from fma_planner.core.tracking_controller import Reference


def wrap_angle(a: float) -> float:
    """Angle in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class ShaperLimits:
    max_speed: float = param(1.0, 'speed limit of shaped setpoints (m/s)', minimum=0.01)
    max_accel: float = param(2.0, 'acceleration limit of shaped setpoints (m/s^2)', minimum=0.01)
    max_yaw_rate: float = param(1.5, 'yaw rate limit of shaped setpoints (rad/s)', minimum=0.01)
    final_gain: float = 4.0         # 1/s, linear approach close to the target

    def __post_init__(self) -> None:
        for name in ('max_speed', 'max_accel', 'max_yaw_rate', 'final_gain'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'reference shaper {name} must be > 0, got {value}')


class ReferenceShaper:
    """Rate- and acceleration-limited path from the current reference to a setpoint."""

    def __init__(self, limits: ShaperLimits | None = None) -> None:
        self.limits = limits or ShaperLimits()
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.acceleration = np.zeros(3)
        self.yaw = 0.0
        self.yaw_rate = 0.0
        self.target = np.zeros(3)
        self.target_yaw = 0.0

    def reset(self, position: ArrayLike, yaw: float, velocity: ArrayLike | None = None) -> None:
        """Start from ``position`` (and ``velocity``) with the target right there."""
        self.position = np.asarray(position, dtype=float).copy()
        self.velocity = np.zeros(3) if velocity is None else np.asarray(velocity, float).copy()
        self.acceleration = np.zeros(3)
        self.yaw, self.yaw_rate = float(yaw), 0.0
        self.target, self.target_yaw = self.position.copy(), float(yaw)

    def set_target(self, position: ArrayLike, yaw: float) -> None:
        self.target = np.asarray(position, dtype=float).copy()
        self.target_yaw = float(yaw)

    def step(self, dt: float) -> Reference:
        """Advance by ``dt`` seconds and return the new reference."""
        lim = self.limits
        if dt > 0:
            offset = self.target - self.position
            distance = float(np.linalg.norm(offset))
            if distance > 1e-9:
                speed = min(lim.max_speed, math.sqrt(2.0 * lim.max_accel * distance),
                            lim.final_gain * distance)
                v_goal = offset / distance * speed
            else:
                v_goal = np.zeros(3)
            accel = (v_goal - self.velocity) / dt
            norm = float(np.linalg.norm(accel))
            if norm > lim.max_accel:
                accel *= lim.max_accel / norm
            self.acceleration = accel
            self.position = self.position + self.velocity * dt + 0.5 * accel * dt * dt
            self.velocity = self.velocity + accel * dt
            if distance < 1e-6 and float(np.linalg.norm(self.velocity)) < lim.max_accel * dt:
                self.position, self.velocity = self.target.copy(), np.zeros(3)
                self.acceleration = np.zeros(3)
            yaw_err = wrap_angle(self.target_yaw - self.yaw)
            step = float(np.clip(yaw_err, -lim.max_yaw_rate * dt, lim.max_yaw_rate * dt))
            self.yaw = wrap_angle(self.yaw + step)
            self.yaw_rate = step / dt
        return Reference(position=self.position.copy(), velocity=self.velocity.copy(),
                         acceleration=self.acceleration.copy(), yaw=self.yaw,
                         yaw_rate=self.yaw_rate)


def sample_trajectory(traj: Trajectory, t: float) -> Reference:
    """The reference of ``traj`` at absolute time ``t`` (linear interpolation, hold the ends)."""
    points = traj.points
    tau = t - traj.start
    if tau <= points[0].time:
        first = points[0]
        return Reference(position=np.array(first.position), velocity=np.array(first.velocity),
                         acceleration=np.array(first.acceleration), yaw=first.yaw)
    if tau >= points[-1].time:
        last = points[-1]
        return Reference(position=np.array(last.position), yaw=last.yaw)
    times = np.fromiter((p.time for p in points), float, len(points))
    i = int(np.searchsorted(times, tau, side='right')) - 1
    a, b = points[i], points[i + 1]
    s = (tau - a.time) / (b.time - a.time)

    def lerp(u: tuple[float, ...], w: tuple[float, ...]) -> NDArray[np.float64]:
        return (1.0 - s) * np.asarray(u) + s * np.asarray(w)

    dyaw = wrap_angle(b.yaw - a.yaw)
    jerk = (np.asarray(b.acceleration) - np.asarray(a.acceleration)) / (b.time - a.time)
    return Reference(position=lerp(a.position, b.position), velocity=lerp(a.velocity, b.velocity),
                     acceleration=lerp(a.acceleration, b.acceleration),
                     yaw=wrap_angle(a.yaw + s * dyaw), jerk=jerk,
                     yaw_rate=dyaw / (b.time - a.time))


class ReferenceGenerator:
    """The reference the controller tracks: a shaped setpoint or a sampled trajectory."""

    def __init__(self, limits: ShaperLimits | None = None) -> None:
        self.shaper = ReferenceShaper(limits)
        self.trajectory: Trajectory | None = None
        self.last: Reference | None = None
        self._last_time: float | None = None

    @property
    def source(self) -> str:
        return 'trajectory' if self.trajectory is not None else 'setpoint'

    def reset(self, position: ArrayLike, yaw: float, t: float) -> None:
        """Hold ``position``/``yaw`` from time ``t`` (forgets any trajectory)."""
        self.trajectory = None
        self.shaper.reset(position, yaw)
        self._last_time = t
        self.last = self.shaper.step(0.0)

    def set_setpoint(self, position: ArrayLike, yaw: float) -> None:
        """A newer setpoint replaces the setpoint or trajectory in use."""
        if self.trajectory is not None and self.last is not None:
            self.shaper.reset(self.last.position, self.last.yaw, self.last.velocity)
        self.trajectory = None
        self.shaper.set_target(position, yaw)

    def set_trajectory(self, traj: Trajectory) -> bool:
        """A newer trajectory replaces what is in use; one starting before the active
        trajectory is out of date and refused (returns False)."""
        if self.trajectory is not None and traj.start < self.trajectory.start:
            return False
        self.trajectory = traj
        return True

    def update(self, t: float) -> Reference:
        dt = 0.0 if self._last_time is None else max(t - self._last_time, 0.0)
        self._last_time = t
        if self.trajectory is not None:
            self.last = sample_trajectory(self.trajectory, t)
        else:
            self.last = self.shaper.step(dt)
        return self.last
