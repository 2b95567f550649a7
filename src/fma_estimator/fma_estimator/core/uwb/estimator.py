"""The UWB + IMU quadrocopter estimator of P6 on the EKF-A of P5.

* Angular velocity is not filtered: the gyro sample is the estimate (6.11).
* A 9-state EKF-A (:mod:`.process_model`) is predicted at every IMU sample with the gyro,
  the thrust from the latest motor speeds (6.4) and the drag speed sum (6.5); the
  accelerometer (drag model (6.18), :mod:`.mm_accelerometer`) is fused at the same rate
  when the drag coefficients are non-zero.
* Every range (6.10) is one sequential scalar update (:mod:`.mm_range`) behind a
  Mahalanobis gate on the normalised innovation ``d^2 = y^2 / S``: P6 §4.3 rejects when the
  "Mahalanobis distance" exceeds 3. ``gate_squared=True`` (the default, the paper's literal
  reading) compares ``d^2`` with ``gate_threshold``: 3 rejects 8.3 % of consistent
  innovations (P(chi2_1 > 3)); ``gate_squared=False`` compares ``|y| / sqrt(S)`` (3 = the
  3-sigma gate, 0.27 %).
* Resets: ``reset_mode`` of EKF-A, ``first_order`` (P5 Theorem 1) or ``none`` (P6 as
  published).

Bad input never raises: each call returns ``None`` when used or a one-line reason, and
counts it in :attr:`UwbEstimator.counters`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from fma_msgs_py.dataclass_params import param
from fma_estimator.core.attitude import EKFA
from fma_estimator.core.attitude.rotations import rot
from fma_estimator.core.uwb.mm_accelerometer import AccelerometerAxis
from fma_estimator.core.uwb.mm_range import RangeModel
from fma_estimator.core.uwb.process_model import UwbProcess, VehicleParams
from fma_msgs_py.problems import Problem

Array = NDArray[np.float64]



MAX_ROTOR_SPEED = 1e4      # rad/s; a hummingbird's rotors turn at ~1e3

@dataclass
class EstimatorSettings:
    """Noise, gating and robustness parameters (P6 §6.1 values as defaults)."""

    vehicle: VehicleParams = field(default_factory=VehicleParams)
    gyro_var: tuple[float, float, float] = param(  # rad^2/s^2 (6.24)
        (0.01, 0.01, 0.25), 'gyro noise variances (rad^2/s^2) (6.24)', length=3)
    accel_var: tuple[float, float, float] = param(  # m^2/s^4 (6.25)
        (9.0, 9.0, 81.0), 'accelerometer noise variances (m^2/s^4) (6.25)', length=3)
    accel_process_var: float = param(  # m^2/s^4 (P6 §6.1)
        9.0, 'acceleration process noise (m^2/s^4; P6: 9)', minimum=1e-12)
    range_variance: float = param(  # m^2 (P6: (0.25 m)^2); <= 0: the message's variance
        0.0625, 'range variance used by the filter (m^2; P6: 0.0625); <= 0 = the '
        'variance of each message')
    gate_threshold: float = param(
        3.0, 'Mahalanobis gate on the range innovation (P6: 3)', minimum=1e-6)
    gate_squared: bool = param(
        True, 'true: reject y^2/S > gate (P6 literal, 8.3 % of consistent '
        'innovations at 3); false: reject |y|/sqrt(S) > gate (0.27 %)')
    reset_mode: str = param(
        'first_order', 'attitude reset: first_order (P5) | none (P6 as published) | unscented')
    exact_error_kinematics: bool = param(
        True, 'd delta+/d delta = I - S(omega dt)/2 (false: P6 literal I)')
    use_accelerometer: bool = param(True, 'fuse the drag accelerometer (6.18) when kappa != 0')
    nominal_imu_dt: float = 1.0 / 800.0   # s, used for the first sample and to split gaps
    max_imu_gap: float = param(  # s; a longer gap is reported and bridged
        0.02, 'IMU gap reported and bridged above this (s)', minimum=1e-4)
    rotor_timeout: float = param(  # s; older motor speeds -> thrust from the accelerometer
        0.1, 'older motor speeds: thrust from the accelerometer (s)', minimum=1e-3)
    ground_thrust_fraction: float = 0.3   # thrust below this * g: on the ground (see imu())
    max_range_age: float = param(  # s; older ranges are dropped
        0.1, 'older ranges are dropped (s)', minimum=1e-3)
    max_range: float = 100.0              # m
    initial_position: tuple[float, float, float] = param(
        (0.0, 0.0, 0.0), 'position at start (m; the vehicle spawn point)', length=3)
    initial_yaw: float = param(0.0, 'yaw at start (deg)', degrees=True)  # rad
    initial_std: tuple[float, float, float] = (1.0, 0.2, 0.05)       # position m, velocity m/s, tilt rad
    initial_yaw_std: float = math.radians(10.0)
    yaw_warn_std: float = param(  # yaw std above which yaw counts as weakly observable
        math.radians(10.0), 'yaw std above which the diagnostic warns (deg)', minimum=0.01, degrees=True)

    def check(self) -> None:
        """Raise ``ValueError`` naming the first unusable setting."""
        self.vehicle.check()
        for name in ('gyro_var', 'accel_var'):
            v = getattr(self, name)
            if len(v) != 3 or not all(math.isfinite(a) and a > 0.0 for a in v):
                raise ValueError(f'{name} must be 3 positive variances, got {v}')
        for name in ('accel_process_var', 'gate_threshold', 'nominal_imu_dt', 'max_imu_gap',
                     'rotor_timeout', 'max_range_age', 'max_range', 'initial_yaw_std', 'yaw_warn_std'):
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        if not math.isfinite(self.range_variance):
            raise ValueError(f'range_variance must be finite, got {self.range_variance}')
        if self.reset_mode not in ('first_order', 'none', 'unscented'):
            raise ValueError(f'unknown reset_mode {self.reset_mode!r} (known: first_order, none, unscented)')


@dataclass(frozen=True)
class Estimate:
    """The estimate in the conventions of ``nav_msgs/Odometry`` (pose in ``map``, twist in
    the body frame; rotation covariances about the world axes for the pose)."""

    stamp: float
    position: Array
    quaternion: Array              # xyzw
    velocity: Array                # world frame
    body_velocity: Array
    angular_velocity: Array        # gyro (6.11)
    pose_covariance: Array         # 6x6
    twist_covariance: Array        # 6x6
    yaw_std: float                 # rad


class UwbEstimator:
    """P6 estimator: feed :meth:`imu`, :meth:`rotors`, :meth:`range`; read :meth:`estimate`."""

    def __init__(self, settings: EstimatorSettings | None = None,
                 anchors: dict[int, tuple[float, float, float]] | None = None) -> None:
        self.settings = settings or EstimatorSettings()
        self.settings.check()
        self.anchors: dict[int, tuple[float, float, float]] = dict(anchors or {})
        self.process = UwbProcess(self.settings.vehicle, self.settings.gyro_var, self.settings.accel_process_var,
                                  self.settings.exact_error_kinematics)
        self.range_model = RangeModel()
        self.accel_models = [AccelerometerAxis(i) for i in range(3)]
        self.ekf: EKFA | None = None
        self.time = -math.inf
        self.gyro: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.thrust: float | None = None          # mass-normalised (m/s^2)
        self.theta_sum = 0.0
        self.rotor_time = -math.inf
        self.counters: dict[str, int] = {k: 0 for k in (
            'imu', 'imu_rejected', 'imu_gaps', 'rotors_rejected', 'ranges', 'range_accepted',
            'range_gated', 'range_nan', 'range_negative', 'range_unknown_anchor', 'range_stale',
            'range_future', 'range_before_start', 'accel_updates', 'thrust_from_accelerometer')}
        self.gated_by_anchor: dict[int, int] = {}
        self.last_gap = 0.0
        self.last_nis = float('nan')

    @property
    def started(self) -> bool:
        return self.ekf is not None

    # ---------------------------------------------------------------- inputs
    def set_anchors(self, anchors: dict[int, tuple[float, float, float]]) -> None:
        self.anchors = {int(k): tuple(float(c) for c in v) for k, v in anchors.items()}

    def rotors(self, t: float, speeds: ArrayLike) -> Problem | None:
        """Motor speeds (rad/s) -> thrust ``kappa sum theta^2 / m`` (6.4) and ``sum |theta|``."""
        w = np.asarray(speeds, dtype=float).reshape(-1)
        if w.size == 0 or not np.all(np.isfinite(w)) or not math.isfinite(t):
            self.counters['rotors_rejected'] += 1
            return Problem('rotors_not_finite', f'rotor speeds not finite or empty: {w.tolist()}')
        if np.any(np.abs(w) > MAX_ROTOR_SPEED):
            self.counters['rotors_rejected'] += 1
            return Problem('rotors_out_of_range', f'rotor speeds {w.tolist()} out of range '
                           f'(|speed| <= {MAX_ROTOR_SPEED:g} rad/s)')
        v = self.settings.vehicle
        self.thrust = v.thrust_coefficient * float(w @ w) / v.mass
        self.theta_sum = float(np.abs(w).sum())
        self.rotor_time = t
        return None

    def imu(self, t: float, gyro: ArrayLike, accel: ArrayLike) -> Problem | None:
        """One IMU sample: the prediction (Steps 1-2 of EKF-A) over the time since the last
        one, then the accelerometer update. Returns a :class:`Problem` (one kind per rule:
        ``imu_malformed``, ``imu_not_finite``, ``imu_out_of_order``, ``imu_gap``) or ``None``."""
        try:
            gx, gy, gz = (float(v) for v in gyro)
            ax, ay, az = (float(v) for v in accel)
        except (TypeError, ValueError):
            self.counters['imu_rejected'] += 1
            return Problem('imu_malformed', 'IMU sample rejected: need 3 gyro and 3 accelerometer '
                           f'values, got {gyro!r}, {accel!r}')
        if not math.isfinite(gx + gy + gz + ax + ay + az + t):
            self.counters['imu_rejected'] += 1
            return Problem('imu_not_finite', f'IMU sample rejected: not finite (gyro {[gx, gy, gz]}, '
                           f'accel {[ax, ay, az]}, t {t})')
        g = (gx, gy, gz)
        a = (ax, ay, az)
        if self.ekf is None:
            self._start(t, np.array(a))
            self.gyro = g
            return None
        dt = t - self.time
        if dt <= 0.0:
            self.counters['imu_rejected'] += 1
            return Problem('imu_out_of_order', f'IMU sample rejected: stamp {t:.4f} not after the last '
                           f'one ({self.time:.4f})')
        problem = None
        if dt > self.settings.max_imu_gap:
            self.counters['imu_gaps'] += 1
            self.last_gap = dt
            problem = Problem('imu_gap', f'IMU gap of {dt * 1e3:.1f} ms (> {self.settings.max_imu_gap * 1e3:.0f} '
                              'ms): bridged on the last gyro sample, covariance grown')
        c = self.thrust
        if (c is None or t - self.rotor_time > self.settings.rotor_timeout
                or c < self.settings.ground_thrust_fraction * self.settings.vehicle.gravity):
            # no motor speeds, or too little thrust to fly (on the ground the floor's normal
            # force, which (6.1) does not model, carries the vehicle): the measured specific force
            c = az
            self.counters['thrust_from_accelerometer'] += 1
        steps = max(1, int(math.ceil(dt / self.settings.nominal_imu_dt - 1e-6))) if problem else 1
        h = dt / steps
        for k in range(steps):
            w = self.gyro if k < steps - 1 else g
            self.ekf.predict(self.process, (w, c, self.theta_sum, h))
        self.gyro = g
        self.time = t
        self.counters['imu'] += 1
        if self.settings.use_accelerometer:
            self._accelerometer(a, c)
        return problem

    def retime(self, t: float) -> None:
        """Continue from the state as it is with the IMU clock at ``t`` (no prediction over
        the jump): after a run of stamps on a new time base (see the node)."""
        if self.ekf is not None and math.isfinite(t):
            self.time = t
            self.rotor_time = -math.inf

    def _accelerometer(self, a: tuple[float, float, float], c: float) -> None:
        """(6.18) per axis, skipped where the drag gain is zero (no information)."""
        v = self.settings.vehicle
        gains = (v.kappa_perp * self.theta_sum / v.mass, v.kappa_perp * self.theta_sum / v.mass,
                 v.kappa_par * self.theta_sum / v.mass)
        z = (a[0], a[1], a[2] - c)
        for i in range(3):
            if gains[i] != 0.0:
                self.ekf.update(self.accel_models[i].set(gains[i], self.settings.accel_var[i]), z[i],
                                reset=(i == 2))
                self.counters['accel_updates'] += 1

    def range(self, t: float, anchor_id: int, distance: float, variance: float = float('nan')
              ) -> Problem | None:
        """One range (6.10) to anchor ``anchor_id``: the gated scalar update (Steps 3-4)."""
        self.counters['ranges'] += 1
        if not (math.isfinite(distance) and math.isfinite(t)):
            self.counters['range_nan'] += 1
            return Problem('range_not_finite', f'range from anchor {anchor_id} rejected: not finite ({distance})')
        if distance < 0.0 or distance > self.settings.max_range:
            self.counters['range_negative'] += 1
            return Problem('range_out_of_range', f'range from anchor {anchor_id} rejected: {distance:.3f} m '
                           f'outside [0, {self.settings.max_range:g}] m')
        anchor = self.anchors.get(anchor_id)
        if anchor is None:
            self.counters['range_unknown_anchor'] += 1
            return Problem('range_unknown_anchor', f'range rejected: unknown anchor id {anchor_id} '
                           f'(known: {", ".join(map(str, sorted(self.anchors))) or "none yet"})')
        if self.ekf is None:
            self.counters['range_before_start'] += 1
            return Problem('range_before_start', 'range ignored: no IMU sample yet')
        if self.time - t > self.settings.max_range_age:
            self.counters['range_stale'] += 1
            return Problem('range_stale', f'range from anchor {anchor_id} rejected: {self.time - t:.3f} s old')
        var = self.settings.range_variance if self.settings.range_variance > 0.0 else variance
        if not (math.isfinite(var) and var > 0.0):
            self.counters['range_nan'] += 1
            return Problem('range_variance', f'range from anchor {anchor_id} rejected: variance {variance} '
                           'unusable')
        gate = self.settings.gate_threshold if self.settings.gate_squared else self.settings.gate_threshold ** 2
        ok = self.ekf.update(self.range_model.set(anchor, var), float(distance), max_nis=gate)
        self.last_nis = self.ekf.last_nis
        if not ok:
            self.counters['range_gated'] += 1
            self.gated_by_anchor[anchor_id] = self.gated_by_anchor.get(anchor_id, 0) + 1
            return None
        self.counters['range_accepted'] += 1
        return None

    # ---------------------------------------------------------------- output
    def _start(self, t: float, accel: Array) -> None:
        """Step 0: level from the accelerometer (at rest it measures -g in the body frame),
        yaw and position from the settings."""
        s = self.settings
        roll = math.atan2(accel[1], accel[2]) if np.linalg.norm(accel) > 1.0 else 0.0
        pitch = math.atan2(-accel[0], math.hypot(accel[1], accel[2])) if np.linalg.norm(accel) > 1.0 else 0.0
        R0 = Rotation.from_euler('ZYX', [s.initial_yaw, pitch, roll]).as_matrix()
        x0 = np.zeros(9)
        x0[:3] = s.initial_position
        sp, sv, sa = s.initial_std
        P0 = np.diag([sp ** 2] * 3 + [sv ** 2] * 3 + [(0.5 * sa) ** 2] * 2 + [(0.5 * s.initial_yaw_std) ** 2])
        self.ekf = EKFA(x0, P0, R0, reset_mode=s.reset_mode)
        self.time = t

    def yaw_std(self) -> float:
        """Standard deviation of the yaw (rotation about world z, rad) from ``P``."""
        if self.ekf is None:
            return math.inf
        w = self.ekf.R_ref[2, :]                          # R^T e3
        return 2.0 * math.sqrt(max(float(w @ self.ekf.P[6:9, 6:9] @ w), 0.0))

    def yaw_weakly_observable(self) -> bool:
        return self.yaw_std() > self.settings.yaw_warn_std

    def estimate(self) -> Estimate | None:
        """The current estimate (``None`` before the first IMU sample)."""
        f = self.ekf
        if f is None:
            return None
        R = f.R_ref @ rot(f.x[6:9])
        rho = f.x[3:6].copy()
        P = f.P
        J = 2.0 * R if np.any(f.x[6:9]) else 2.0 * f.R_ref          # world rotation vector = 2 R delta
        pose = np.zeros((6, 6))
        pose[:3, :3] = P[:3, :3]
        pose[:3, 3:] = P[:3, 6:9] @ J.T
        pose[3:, :3] = pose[:3, 3:].T
        pose[3:, 3:] = J @ P[6:9, 6:9] @ J.T
        twist = np.zeros((6, 6))
        twist[:3, :3] = P[3:6, 3:6]
        twist[3:, 3:] = np.diag(self.settings.gyro_var)
        return Estimate(stamp=self.time, position=f.x[:3].copy(),
                        quaternion=Rotation.from_matrix(R).as_quat(), velocity=R @ rho,
                        body_velocity=rho, angular_velocity=np.array(self.gyro),
                        pose_covariance=pose, twist_covariance=twist, yaw_std=self.yaw_std())

    def error_state(self, position: ArrayLike, velocity_world: ArrayLike, quaternion_xyzw: ArrayLike
                    ) -> Array:
        """The 9-state error ``x_true - x_hat`` against a true state, attitude error as the
        Rodrigues parameters of ``R_ref^T R_true`` (for NEES with :attr:`ekf`.P)."""
        f = self.ekf
        R_true = Rotation.from_quat(quaternion_xyzw).as_matrix()
        e = np.empty(9)
        e[:3] = np.asarray(position, dtype=float) - f.x[:3]
        e[3:6] = R_true.T @ np.asarray(velocity_world, dtype=float) - f.x[3:6]
        q = Rotation.from_matrix(f.R_ref.T @ R_true).as_quat()
        e[6:9] = q[:3] / q[3] - f.x[6:9]
        return e

