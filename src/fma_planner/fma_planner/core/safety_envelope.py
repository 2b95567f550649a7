"""Safety envelope of one vehicle: where its setpoints and trajectories may go (pure Python).

The envelope is the arena box minus a margin (default: the 10 m arena with 0.5 m to the walls
and the ceiling; the floor is allowed, a vehicle stands on it), a speed limit and a tilt limit.
The controller checks every input against it before flying it:

* a **setpoint** outside the box is refused (not clamped: a setpoint at (50, 0, 1) is a
  mistake, and flying to the nearest wall would act on it); the last good input stays in use;
* a **trajectory** is refused when a sample leaves the box, exceeds the speed or the tilt limit
  (tilt of the thrust axis x'' - g, P1 (1.9)), or when the motion between two samples is not
  flyable: every segment is rebuilt as the P1 primitive between the sampled states (P1 §3) and
  put through the exact box test (P1 §4.2) and the recursive input-feasibility test
  (P1 §4.1, thrust in [f_min, f_max] and body rates below w_max). A segment the input test
  cannot decide is accepted (the controller saturates); only a proven infeasible one is refused.
  A trajectory that jumps 10 m in 20 ms needs ~10^5 m/s^2 and is refused.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from fma_msgs_py.dataclass_params import param
from fma_msgs_py.records import Trajectory, TrajectoryPoint

GRAVITY = 9.81


@dataclass(frozen=True)
class SafetyEnvelope:
    lower: tuple[float, float, float] = param(
        (-4.5, -4.5, -0.05),
        'safety envelope: lowest x, y, z of setpoints and trajectories (m; the arena minus 0.5 m, floor allowed)')
    upper: tuple[float, float, float] = param(
        (4.5, 4.5, 9.5), 'safety envelope: highest x, y, z (m)')
    max_speed: float = param(
        8.0, 'safety envelope: fastest trajectory sample (m/s)', minimum=0.01, maximum=30.0)
    max_tilt: float = param(
        math.radians(70.0), 'safety envelope: largest thrust-axis tilt of a trajectory (deg)',
        minimum=1.0, maximum=89.0, degrees=True)
    min_thrust: float = param(
        0.1, 'P1 input test of trajectories: f_min (m/s^2)', minimum=0.0, maximum=50.0)
    max_thrust: float = param(
        35.0, 'P1 input test of trajectories: f_max (m/s^2)', minimum=0.1, maximum=100.0)
    max_body_rate: float = param(
        30.0, 'P1 input test of trajectories: w_max (rad/s)', minimum=0.1, maximum=100.0)

    def __post_init__(self) -> None:
        values = (*self.lower, *self.upper, self.max_speed, self.max_tilt, self.min_thrust,
                  self.max_thrust, self.max_body_rate)
        if len(self.lower) != 3 or len(self.upper) != 3 or not all(map(math.isfinite, values)):
            raise ValueError('envelope: lower/upper need 3 finite values and every limit must '
                             'be finite')
        if any(lo >= hi for lo, hi in zip(self.lower, self.upper)):
            raise ValueError(f'envelope: lower {list(self.lower)} must be below upper '
                             f'{list(self.upper)} on every axis')
        if not (self.max_speed > 0 and 0 < self.max_tilt < math.pi / 2 and
                0 <= self.min_thrust < self.max_thrust and self.max_body_rate > 0):
            raise ValueError('envelope: need max_speed > 0, 0 < max_tilt < 90 deg, '
                             '0 <= min_thrust < max_thrust, max_body_rate > 0')

    @classmethod
    def for_arena(cls, size: ArrayLike, margin: float = 0.5, **limits: float
                  ) -> 'SafetyEnvelope':
        """The box of an arena ``size`` (x, y centred, z from the floor) minus ``margin``."""
        sx, sy, sz = (float(s) for s in np.asarray(size, dtype=float))
        return cls(lower=(-sx / 2 + margin, -sy / 2 + margin, -0.05),
                   upper=(sx / 2 - margin, sy / 2 - margin, sz - margin), **limits)

    def _box_text(self) -> str:
        lo, hi = self.lower, self.upper
        return (f'x in [{lo[0]:g}, {hi[0]:g}], y in [{lo[1]:g}, {hi[1]:g}], '
                f'z in [{lo[2]:g}, {hi[2]:g}] m')

    def inside(self, position: ArrayLike) -> bool:
        p = np.asarray(position, dtype=float)
        return bool(np.all(np.isfinite(p)) and np.all(p >= self.lower) and
                    np.all(p <= self.upper))

    def check_setpoint(self, position: ArrayLike) -> str:
        """'' when the setpoint is inside the box, else why it is refused."""
        p = np.asarray(position, dtype=float)
        if self.inside(p):
            return ''
        return (f'setpoint {np.round(p, 3).tolist()} is outside the safety envelope '
                f'({self._box_text()}): refused')

    def warm_up(self) -> None:
        """Check one short trajectory: loads (or compiles) the P1 test kernels now, so that the
        first real trajectory does not stall a command loop."""
        self.check_trajectory(Trajectory(start=0.0, points=(
            TrajectoryPoint(0.0, (0.0, 0.0, 1.0)), TrajectoryPoint(0.5, (0.1, 0.0, 1.0)))))

    def check_trajectory(self, traj: Trajectory) -> str:
        """'' when every sample and every segment between samples is inside the envelope."""
        pos = np.array([p.position for p in traj.points], dtype=float).reshape(-1, 3)
        vel = np.array([p.velocity for p in traj.points], dtype=float).reshape(-1, 3)
        acc = np.array([p.acceleration for p in traj.points], dtype=float).reshape(-1, 3)
        t = np.array([p.time for p in traj.points], dtype=float)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel)) and
                np.all(np.isfinite(acc)) and np.all(np.isfinite(t))):
            return 'trajectory has non-finite samples: refused'
        outside = np.nonzero(np.any((pos < self.lower) | (pos > self.upper), axis=1))[0]
        if outside.size:
            i = int(outside[0])
            return (f'trajectory point {i} {np.round(pos[i], 3).tolist()} is outside the '
                    f'safety envelope ({self._box_text()}): refused')
        speed = np.linalg.norm(vel, axis=1)
        if np.any(speed > self.max_speed):
            i = int(np.argmax(speed))
            return (f'trajectory point {i} speed {speed[i]:.3g} m/s exceeds the envelope '
                    f'limit {self.max_speed:g} m/s: refused')
        u = acc + np.array([0.0, 0.0, GRAVITY])
        norm_u = np.linalg.norm(u, axis=1)
        tilt = np.arccos(np.clip(u[:, 2] / np.maximum(norm_u, 1e-9), -1.0, 1.0))
        if np.any(tilt > self.max_tilt):
            i = int(np.argmax(tilt))
            return (f'trajectory point {i} needs a tilt of {math.degrees(tilt[i]):.1f} deg '
                    f'(envelope limit {math.degrees(self.max_tilt):g} deg): refused')
        if len(t) < 2:
            return ''
        return self._check_segments(pos, vel, acc, t)

    def _check_segments(self, pos, vel, acc, t) -> str:
        from fma_planner.core.primitives import InputFeasibility, generate

        dt = np.diff(t)
        if np.any(dt <= 0):
            return 'trajectory times are not increasing: refused'
        P = generate(pos[:-1], vel[:-1], acc[:-1], dt, pos[1:], vel[1:], acc[1:],
                     gravity=(0.0, 0.0, -GRAVITY))
        in_box = P.box_feasible(self.lower, self.upper)
        if not np.all(in_box):
            i = int(np.argmin(in_box))
            return (f'trajectory segment {i} (t = {t[i]:.3f}..{t[i + 1]:.3f} s) leaves the '
                    f'safety envelope ({self._box_text()}) between its samples: refused')
        codes = P.input_feasibility(self.min_thrust, self.max_thrust, self.max_body_rate,
                                    dt_min=max(float(dt.min()) / 4, 1e-3))
        bad = np.nonzero(codes == int(InputFeasibility.INFEASIBLE))[0]
        if bad.size:
            i = int(bad[0])
            return (f'trajectory segment {i} (t = {t[i]:.3f}..{t[i + 1]:.3f} s, '
                    f'{np.linalg.norm(pos[i + 1] - pos[i]):.3g} m) is not flyable: thrust '
                    f'outside [{self.min_thrust:g}, {self.max_thrust:g}] m/s^2 or body rate '
                    f'above {self.max_body_rate:g} rad/s (P1 input test): refused')
        return ''
