"""Offboard state estimate of one vehicle from 200 Hz motion-capture poses (P4 §2.3).

Translation: a linear Kalman filter per world axis with state (position, velocity) and a
white-acceleration process model (continuous power spectral density ``accel_psd``,
m^2/s^3). For a step ``dt``::

    F = [[1, dt], [0, 1]],   Q = accel_psd * [[dt^3/3, dt^2/2], [dt^2/2, dt]]

and the measurement is the position with standard deviation ``position_noise``.

Rotation: a multiplicative (error-state) filter with the same structure, applied to the
body-frame attitude error ``delta`` (rotation vector) and the body angular velocity
``omega`` under a white angular-acceleration model (``angular_accel_psd``, rad^2/s^3):

* predict: ``R <- R exp([omega dt]x)`` (constant body rate over the step), per-axis
  covariance propagated with the F/Q above;
* update: innovation ``r = log(R_pred^T R_meas)`` (body-frame rotation vector between
  prediction and measurement), ``delta = K_theta r``, ``omega += K_omega r``,
  ``R <- R exp([delta]x)``.

So the body rate is estimated from successive attitudes by a filtered (Kalman-weighted)
finite difference of the measured rotations, not by raw differencing, which would carry a
noise of sqrt(2) * 0.1 deg / 5 ms ~ 0.5 rad/s. The coupling ``-omega x delta`` of the error
dynamics is neglected (it is ``|omega| dt`` ~ 5 % per step even at 10 rad/s and only
matters for the cross-axis covariance).

All axes share one noise level, so every 2x2 covariance is the same for the three axes and
the resulting 3x3 blocks are isotropic: rotating them between world and body frame (as
nav_msgs/Odometry wants: pose covariance in ``map``, twist covariance in the body frame)
leaves them unchanged, which keeps the published covariances exact for this model.

Stamps are the capture times. Poses with a stamp not after the last accepted one
(duplicates, out-of-order) and non-finite poses are rejected; a gap is bridged by one
longer prediction; a gap longer than ``reset_after`` restarts the filter from the pose.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param


_EYE3 = np.eye(3)


class PoseVerdict(enum.Enum):
    """What the filter did with one pose."""

    INITIALISED = 'initialised'
    UPDATED = 'updated'
    RESET = 'reset after outage'
    REJECTED_STALE = 'rejected: stamp not after the last pose (duplicate or out of order)'
    REJECTED_INVALID = 'rejected: non-finite position or invalid quaternion'


@dataclass(frozen=True)
class MocapFilterParams:
    """Noise model (SI units)."""

    position_noise: float = param(1.0e-4, 'std of a mocap position (m)',  # P4 §2.3: ~0.1 mm
                                  minimum=1e-9)
    attitude_noise: float = param(math.radians(0.1), 'std of a mocap attitude per axis (rad)',
                                  minimum=1e-9)                          # ~0.1 deg
    accel_psd: float = param(2.0, 'white-acceleration process noise density (m^2/s^3)',
                             minimum=1e-9)
    angular_accel_psd: float = param(50.0, 'white angular-acceleration density (rad^2/s^3)',
                                     minimum=1e-9)
    initial_velocity_std: float = param(1.0, 'velocity std at (re)initialisation (m/s)',
                                        minimum=1e-9)
    initial_rate_std: float = param(2.0, 'body-rate std at (re)initialisation (rad/s)',
                                    minimum=1e-9)
    reset_after: float = param(0.5, 'a gap between poses longer than this restarts the filter (s)',
                               minimum=1e-3)

    def __post_init__(self) -> None:
        for name in ('position_noise', 'attitude_noise', 'accel_psd', 'angular_accel_psd',
                     'initial_velocity_std', 'initial_rate_std', 'reset_after'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'mocap filter parameter {name} must be > 0, got {value}')


@dataclass(frozen=True)
class MocapEstimate:
    """Filter output at one capture time (velocity in the world frame, rates in the body frame)."""

    stamp: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    quaternion: NDArray[np.float64]          # x, y, z, w; unit; sign continuous over time
    angular_velocity: NDArray[np.float64]    # body frame
    pose_covariance: NDArray[np.float64]     # 6x6: x y z (map), rotation about x y z
    twist_covariance: NDArray[np.float64]    # 6x6: v (body), omega (body)
    velocity_covariance_world: NDArray[np.float64]   # 3x3, world frame (for NEES checks)


# --- unit quaternions (x, y, z, w) as float tuples -----------------------------------------
# The filter runs at 200 Hz per vehicle on single rotations, where scipy's Rotation objects
# cost ~10 us per operation (eight per update); these few Hamilton-product helpers in plain
# floats compute the same rotations (scipy's convention: ``a * b`` applies b first) in ~1 us.
Quat = tuple[float, float, float, float]


def _quat_mul(a: Quat, b: Quat) -> Quat:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def _quat_from_rotvec(x: float, y: float, z: float) -> Quat:
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-3:     # sin(a/2)/a by its series (as scipy does), exact to double precision
        half = 0.5 - angle * angle / 48.0 + angle ** 4 / 3840.0
    else:
        half = math.sin(0.5 * angle) / angle
    return (x * half, y * half, z * half, math.cos(0.5 * angle))


def _quat_to_rotvec(q: Quat) -> tuple[float, float, float]:
    x, y, z, w = q
    if w < 0.0:          # the same rotation with w >= 0: angle in [0, pi]
        x, y, z, w = -x, -y, -z, -w
    s = math.sqrt(x * x + y * y + z * z)
    angle = 2.0 * math.atan2(s, w)
    if angle < 1e-3:     # angle / sin(angle/2) by its series
        scale = 2.0 + angle * angle / 12.0 + 7.0 * angle ** 4 / 2880.0
    else:
        scale = angle / math.sin(0.5 * angle)
    return (x * scale, y * scale, z * scale)


def _conjugate(q: Quat) -> Quat:
    return (-q[0], -q[1], -q[2], q[3])


class AxisFilter:
    """Constant-velocity Kalman filter run on three axes with one shared 2x2 covariance.

    The covariance is kept as its three distinct entries in floats (predict and Joseph-form
    update written out: the same arithmetic as the matrix form, without the numpy overhead
    that dominated a 2x2 update).
    """

    def __init__(self, psd: float, measurement_std: float) -> None:
        self.psd = psd
        self.measurement_var = measurement_std ** 2
        self.value = np.zeros(3)       # position (or attitude error) per axis
        self.rate = np.zeros(3)        # velocity (or body rate) per axis
        self._p00, self._p01, self._p11 = 1.0, 0.0, 1.0

    @property
    def cov(self) -> NDArray[np.float64]:
        return np.array([[self._p00, self._p01], [self._p01, self._p11]])

    def initialise(self, value: ArrayLike, rate_std: float) -> None:
        self.value = np.asarray(value, dtype=float).copy()
        self.rate = np.zeros(3)
        self._p00, self._p01, self._p11 = self.measurement_var, 0.0, rate_std ** 2

    def predict(self, dt: float) -> None:
        """F P F^T + Q with F = [[1, dt], [0, 1]], Q = psd [[dt^3/3, dt^2/2], [dt^2/2, dt]]."""
        self.value = self.value + dt * self.rate
        p00, p01, p11, q = self._p00, self._p01, self._p11, self.psd
        self._p00 = p00 + 2.0 * dt * p01 + dt * dt * p11 + q * dt ** 3 / 3.0
        self._p01 = p01 + dt * p11 + q * dt * dt / 2.0
        self._p11 = p11 + q * dt

    def gain(self) -> NDArray[np.float64]:
        """Kalman gain (value, rate) for a measurement of the value."""
        s = self._p00 + self.measurement_var
        return np.array([self._p00 / s, self._p01 / s])

    def correct(self, innovation: NDArray[np.float64]) -> None:
        """Apply an innovation (measurement minus predicted value) on all three axes."""
        p00, p01, p11, r = self._p00, self._p01, self._p11, self.measurement_var
        s = p00 + r
        k0, k1 = p00 / s, p01 / s
        self.value = self.value + k0 * innovation
        self.rate = self.rate + k1 * innovation
        # Joseph form (I - K H) P (I - K H)^T + K r K^T with H = [1, 0], written out: it keeps
        # the covariance symmetric positive definite.
        a = 1.0 - k0
        self._p00 = a * a * p00 + k0 * k0 * r
        self._p01 = a * (p01 - k1 * p00) + k0 * k1 * r
        self._p11 = p11 - 2.0 * k1 * p01 + k1 * k1 * p00 + k1 * k1 * r


class MocapFilter:
    """Per-vehicle pose/twist filter; feed :meth:`update` with every mocap pose."""

    def __init__(self, params: MocapFilterParams | None = None) -> None:
        self.params = params or MocapFilterParams()
        p = self.params
        self._translation = AxisFilter(p.accel_psd, p.position_noise)
        self._rotation = AxisFilter(p.angular_accel_psd, p.attitude_noise)
        self._attitude: Quat = (0.0, 0.0, 0.0, 1.0)
        self._last_quaternion: NDArray[np.float64] | None = None
        self.last_stamp: float | None = None
        self.accepted = 0
        self.rejected = 0

    @property
    def initialised(self) -> bool:
        return self.last_stamp is not None

    def reset(self) -> None:
        """Forget everything; the next pose initialises the filter."""
        self.last_stamp = None
        self._last_quaternion = None

    def update(self, stamp: float, position: ArrayLike,
               quaternion_xyzw: ArrayLike) -> tuple[PoseVerdict, MocapEstimate | None]:
        """Process one pose captured at ``stamp``; returns the verdict and the new estimate."""
        pos = np.asarray(position, dtype=float).reshape(-1)
        quat = np.asarray(quaternion_xyzw, dtype=float).reshape(-1)
        norm = math.sqrt(float(quat @ quat)) if quat.size == 4 else float('nan')
        if (pos.size != 3 or not math.isfinite(float(pos.sum())) or not math.isfinite(stamp)
                or not math.isfinite(norm) or norm < 1e-6):
            self.rejected += 1
            return PoseVerdict.REJECTED_INVALID, None
        if self.last_stamp is not None and stamp <= self.last_stamp:
            self.rejected += 1
            return PoseVerdict.REJECTED_STALE, None
        qx, qy, qz, qw = (float(c) / norm for c in quat)
        measured: Quat = (qx, qy, qz, qw)
        if self.last_stamp is None or stamp - self.last_stamp > self.params.reset_after:
            verdict = PoseVerdict.INITIALISED if self.last_stamp is None else PoseVerdict.RESET
            self._translation.initialise(pos, self.params.initial_velocity_std)
            self._rotation.initialise(np.zeros(3), self.params.initial_rate_std)
            self._attitude = measured
        else:
            verdict = PoseVerdict.UPDATED
            dt = stamp - self.last_stamp
            self._translation.predict(dt)
            self._translation.correct(pos - self._translation.value)
            # Attitude: propagate with the body rate, then correct with the body-frame residual.
            wx, wy, wz = (float(c) * dt for c in self._rotation.rate)
            self._attitude = _quat_mul(self._attitude, _quat_from_rotvec(wx, wy, wz))
            self._rotation.predict(dt)
            self._rotation.value = np.zeros(3)     # the prediction lives in self._attitude
            residual = np.array(_quat_to_rotvec(_quat_mul(_conjugate(self._attitude), measured)))
            self._rotation.correct(residual)
            dx, dy, dz = (float(c) for c in self._rotation.value)
            self._attitude = _quat_mul(self._attitude, _quat_from_rotvec(dx, dy, dz))
            self._rotation.value = np.zeros(3)
        self.last_stamp = stamp
        self.accepted += 1
        return verdict, self.estimate()

    def estimate(self) -> MocapEstimate:
        """The current estimate (valid only once :attr:`initialised`)."""
        if self.last_stamp is None:
            raise RuntimeError('mocap filter has no pose yet')
        quat = np.array(self._attitude)
        if self._last_quaternion is not None and float(np.dot(quat, self._last_quaternion)) < 0:
            quat = -quat      # q and -q are the same rotation: keep the published sign continuous
        self._last_quaternion = quat
        t_cov, r_cov = self._translation.cov, self._rotation.cov
        eye = _EYE3
        pose_cov = np.zeros((6, 6))
        pose_cov[:3, :3] = t_cov[0, 0] * eye
        pose_cov[3:, 3:] = r_cov[0, 0] * eye        # isotropic: same in body and world frame
        twist_cov = np.zeros((6, 6))
        twist_cov[:3, :3] = t_cov[1, 1] * eye       # isotropic: R^T (s I) R = s I
        twist_cov[3:, 3:] = r_cov[1, 1] * eye
        return MocapEstimate(stamp=self.last_stamp, position=self._translation.value.copy(),
                             velocity=self._translation.rate.copy(), quaternion=quat,
                             angular_velocity=self._rotation.rate.copy(),
                             pose_covariance=pose_cov, twist_covariance=twist_cov,
                             velocity_covariance_world=t_cov[1, 1] * eye)

    def position_velocity_covariance(self) -> NDArray[np.float64]:
        """Per-axis 2x2 covariance of (position, velocity) (the same for x, y and z)."""
        return self._translation.cov.copy()

    def attitude_rate_covariance(self) -> NDArray[np.float64]:
        """Per-axis 2x2 covariance of (attitude error, body rate)."""
        return self._rotation.cov.copy()
