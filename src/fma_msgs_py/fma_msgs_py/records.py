"""Typed records of fma: plain dataclasses, SI units, no ROS import.

Conversion to and from standard messages lives in :mod:`fma_msgs_py.conversions`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray


def _finite(name: str, values: tuple[float, ...] | list[float]) -> None:
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f'{name} has a non-finite value: {list(values)}')


@dataclass(frozen=True)
class RelaxedHoverCommand:
    """Payload of a relaxed-hover command (P3 §4): what the onboard attitude loop tracks.

    ``failed``: the lost propellers (1-based), from which the vehicle computes its hover
    solution; ``direction``: desired thrust direction n_des in the world frame (3.20);
    ``attitude``: the offboard attitude estimate (x, y, z, w) at the command's stamp, which
    the vehicle propagates with its gyro. The collective goes in ``RadioCommand.thrust`` as
    f_Sigma / m (m/s^2).
    """

    failed: tuple[int, ...]
    direction: tuple[float, float, float]
    attitude: tuple[float, float, float, float]

    def __post_init__(self) -> None:
        _finite('relaxed-hover direction/attitude', (*self.direction, *self.attitude))
        if len(self.direction) != 3 or len(self.attitude) != 4:
            raise ValueError('relaxed-hover command needs a 3-vector direction and a quaternion')
        if math.hypot(*self.direction) < 1e-6:
            raise ValueError('relaxed-hover direction must not be zero')
        if abs(math.hypot(*self.attitude) - 1.0) > 1e-3:
            raise ValueError(f'relaxed-hover attitude is not a unit quaternion: '
                             f'{list(self.attitude)}')
        if not self.failed or any(not 1 <= i <= 8 for i in self.failed):
            raise ValueError(f'relaxed-hover failed propellers must be 1..8 and not empty, '
                             f'got {list(self.failed)}')


@dataclass(frozen=True)
class RadioCommand:
    """Offboard command to the onboard firmware (P4 §2.3): collective thrust and body rates.

    ``thrust`` is mass-normalised (m/s^2), ``rates`` are (p, q, r) in rad/s in the
    FLU body frame. ``armed`` False means motors off; ``mocap_lost`` is the
    explicit flag of P4 §3 telling the vehicle the offboard side is blind.
    """

    stamp: float
    thrust: float
    rates: tuple[float, float, float]
    armed: bool = True
    mocap_lost: bool = False
    relaxed_hover: RelaxedHoverCommand | None = None   # set: onboard relaxed-hover mode

    def __post_init__(self) -> None:
        _finite('command thrust/rates', (self.stamp, self.thrust, *self.rates))
        if len(self.rates) != 3:
            raise ValueError(f'command needs 3 body rates, got {len(self.rates)}')


@dataclass(frozen=True)
class ImuSample:
    """Accelerometer (specific force, m/s^2) and gyro (rad/s) in the body frame."""

    stamp: float
    accel: tuple[float, float, float]
    gyro: tuple[float, float, float]
    accel_variance: float = 0.0
    gyro_variance: float = 0.0


@dataclass
class BodyState:
    """Pose and twist of a rigid body.

    ``velocity`` is in the world frame, ``angular_velocity`` in the body frame,
    ``quaternion`` in ROS order (x, y, z, w). Covariances are 6x6 in the order
    of nav_msgs/Odometry (pose: x y z rx ry rz in ``map``; twist: body frame).
    """

    stamp: float
    position: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    velocity: NDArray[np.float64]
    angular_velocity: NDArray[np.float64]
    pose_covariance: NDArray[np.float64] = field(default_factory=lambda: np.zeros((6, 6)))
    twist_covariance: NDArray[np.float64] = field(default_factory=lambda: np.zeros((6, 6)))

    def is_finite(self) -> bool:
        return bool(np.all(np.isfinite(self.position)) and np.all(np.isfinite(self.quaternion))
                    and np.all(np.isfinite(self.velocity))
                    and np.all(np.isfinite(self.angular_velocity)))


@dataclass(frozen=True)
class TrajectoryPoint:
    """One sample of a reference trajectory (world frame)."""

    time: float                                  # seconds after the trajectory start
    position: tuple[float, float, float]
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    acceleration: tuple[float, float, float] = (0.0, 0.0, 0.0)
    yaw: float = 0.0


@dataclass(frozen=True)
class Trajectory:
    """A sampled reference trajectory starting at ``start`` (sim time, s)."""

    start: float
    points: tuple[TrajectoryPoint, ...]

    def __post_init__(self) -> None:
        times = [p.time for p in self.points]
        if not self.points:
            raise ValueError('trajectory has no points')
        if any(b <= a for a, b in zip(times, times[1:])):
            raise ValueError('trajectory times must increase strictly')
        for p in self.points:
            _finite('trajectory point', (p.time, *p.position, *p.velocity, *p.acceleration, p.yaw))


@dataclass(frozen=True)
class RotorState:
    """Body-relative rotor speeds (rad/s) and thrusts (N) of one vehicle."""

    stamp: float
    speeds: tuple[float, ...]
    thrusts: tuple[float, ...]


@dataclass(frozen=True)
class ArenaEvent:
    """Something that happened in the arena: a fault injected, a phase of a mission, ..."""

    stamp: float
    source: str                      # node that reports it
    kind: str                        # e.g. 'mocap_outage', 'takeoff'
    body: str = ''                   # vehicle/ball concerned, '' for all
    level: int = 0                   # diagnostic_msgs level: 0 OK, 1 WARN, 2 ERROR
    message: str = ''
    values: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class InterceptionTarget:
    """A partially specified end state to reach at an absolute time (P1 §3.3 / P2 §2).

    What a catch planner asks of a trajectory planner: be at ``position`` with ``velocity``
    and ``acceleration`` (world frame, SI) at sim time ``time``. A NaN component is *free*
    (not constrained), every other component must be finite.
    """

    stamp: float                                 # when the target was computed (sim time)
    time: float                                  # interception time (sim time, s)
    position: tuple[float, float, float]
    velocity: tuple[float, float, float] = (math.nan, math.nan, math.nan)
    acceleration: tuple[float, float, float] = (math.nan, math.nan, math.nan)

    def __post_init__(self) -> None:
        _finite('interception target stamp/time', (self.stamp, self.time))
        for name in ('position', 'velocity', 'acceleration'):
            values = getattr(self, name)
            if len(values) != 3:
                raise ValueError(f'interception target {name} needs 3 components')
            if any(math.isinf(v) for v in values):
                raise ValueError(f'interception target {name} is infinite: {list(values)}')
        if self.time < self.stamp:
            raise ValueError(f'interception time {self.time:.3f} s is before the target stamp '
                             f'{self.stamp:.3f} s')

    def free_mask(self) -> NDArray[np.bool_]:
        """3x3 booleans (rows position, velocity, acceleration; columns x, y, z): True = free."""
        return np.isnan(np.array([self.position, self.velocity, self.acceleration], dtype=float))
