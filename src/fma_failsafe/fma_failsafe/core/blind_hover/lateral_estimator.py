"""Onboard lateral state estimate of P4 §4.1, eqs. (4.17)-(4.22), run every onboard cycle.

Both lateral channels of the yawed frame Y (eq. (4.11)) are estimated: x with pitch theta and
body rate q, y with roll phi and body rate p (the analogue P4 leaves to the reader, with the
sign of (4.16): v_y' = -c sin(phi)). Per cycle k:

* rates, eqs. (4.17)-(4.18): predict with the propeller thrust moment of (4.4) (p: l(f2 - f4)
  / I_xx; q: l(f3 - f1) / I_yy, the erratum of the engineering notes) and blend with the
  bias-corrected gyro, weight ``model_weight`` = lambda;
* angles by Euler integration of the rates, eq. (4.19) with (phi', theta') ~ (p, q) (4.14);
* velocities by Euler integration of (4.16) with the collective command c[k], eq. (4.20).

The yaw of the Y frame follows the yaw gyro, and the velocity is turned with it so that it
stays expressed in the current yawed frame (P4 assumes constant yaw; ours).

An offboard update (angle, velocity, valid ``delay_cycles`` = N cycles ago) re-bases the
estimate and replays the stored N + 1 cycles, eqs. (4.21)-(4.22) (``delay_source='stamp'``,
ours: the cycles since the update's capture stamp, which also covers an update that waited
for a data-channel slot) (summands indexed by l, the
erratum): ``replay='stored'`` adds c[l] sin(theta_hat[l]) with the angles estimated back then,
as printed; ``'rebased'`` (ours) re-integrates the angles from the update first.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

from fma_failsafe.core.blind_hover.params import EstimatorParams


@dataclass(frozen=True)
class VehicleConstants:
    """What the onboard estimator knows about its vehicle (P4 §2.1)."""

    mass: float                 # kg
    arm_length: float           # m, l
    inertia_xx: float           # kg m^2
    inertia_yy: float           # kg m^2
    torque_to_thrust: float     # kappa, m

    def __post_init__(self) -> None:
        for name in ('mass', 'arm_length', 'inertia_xx', 'inertia_yy'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'vehicle constant {name} must be > 0, got {value}')

    @staticmethod
    def from_model(model) -> 'VehicleConstants':
        """From a :class:`fma_msgs_py.config.VehicleModel`."""
        return VehicleConstants(mass=float(model.mass), arm_length=float(model.arm_length),
                                inertia_xx=float(model.inertia[0][0]),
                                inertia_yy=float(model.inertia[1][1]),
                                torque_to_thrust=float(model.torque_to_thrust))


@dataclass(frozen=True)
class OffboardUpdate:
    """An offboard estimate as it arrives over the data channel (yawed-frame quantities)."""

    roll: float                 # phi_bar, rad
    pitch: float                # theta_bar, rad
    yaw: float                  # psi_bar, rad
    velocity_x: float           # v_bar_x in the yawed frame, m/s
    velocity_y: float           # v_bar_y in the yawed frame, m/s
    height: float               # m (for the crash-landing time)
    stamp: float                # capture time of the data behind it (offboard clock), s


class LateralEstimator:
    """Rates (p, q), angles (phi, theta, psi) and yawed-frame velocity (v_x, v_y) on board."""

    def __init__(self, vehicle: VehicleConstants, params: EstimatorParams | None = None) -> None:
        self.vehicle = vehicle
        self.params = params or EstimatorParams()
        self.p = self.q = 0.0                 # rate estimates p_hat, q_hat (rad/s)
        self.roll = self.pitch = self.yaw = 0.0
        self.vx = self.vy = 0.0               # yawed frame (m/s)
        self.updates = 0
        self.last_update_time = -math.inf     # onboard time of the last update (s)
        self.last_height = math.nan
        # (p_hat, q_hat, r, c, phi_hat, theta_hat) of the last N + 1 cycles, eqs. (4.21)-(4.22)
        self.history: deque[tuple[float, float, float, float, float, float]] = deque(
            maxlen=max(self.params.delay_cycles + 1, self.params.max_delay_cycles))

    # --- every onboard cycle ----------------------------------------------------------------
    def step(self, gyro: tuple[float, float, float], bias: tuple[float, float, float],
             thrusts: tuple[float, ...] | None, collective: float) -> None:
        """Advance one cycle with the gyro output, its bias estimate, the propeller thrusts
        f_1..f_4 (N; None = unknown, the model term is skipped) and the collective c[k]."""
        dt, lam = self.params.dt, self.params.model_weight
        p, q, roll, pitch = self.p, self.q, self.roll, self.pitch
        r = gyro[2] - bias[2]
        self.history.append((p, q, r, collective, roll, pitch))
        # (4.19)-(4.20) with the full (4.16): v_x' = c sin(theta) cos(phi), v_y' = -c sin(phi)
        self.vx += collective * math.sin(pitch) * math.cos(roll) * dt
        self.vy -= collective * math.sin(roll) * dt
        self.roll = roll + p * dt
        self.pitch = pitch + q * dt
        self._turn(r * dt)
        # (4.17) model prediction (moments of (4.4)), (4.18) blend with the gyro
        if thrusts is not None and len(thrusts) == 4:
            f1, f2, f3, f4 = thrusts
            v = self.vehicle
            p += dt * v.arm_length * (f2 - f4) / v.inertia_xx
            q += dt * v.arm_length * (f3 - f1) / v.inertia_yy
        self.p = lam * p + (1.0 - lam) * (gyro[0] - bias[0])
        self.q = lam * q + (1.0 - lam) * (gyro[1] - bias[1])

    def _turn(self, dyaw: float) -> None:
        """Yaw of the Y frame advanced by ``dyaw``: express the velocity in the new frame."""
        if dyaw == 0.0:
            return
        self.yaw += dyaw
        c, s = math.cos(dyaw), math.sin(dyaw)
        self.vx, self.vy = c * self.vx + s * self.vy, -s * self.vx + c * self.vy

    # --- offboard update --------------------------------------------------------------------
    def update(self, u: OffboardUpdate, now: float) -> None:
        """Re-base on an offboard update N cycles old and replay, eqs. (4.21)-(4.22)."""
        dt = self.params.dt
        roll, pitch, yaw, vx, vy = u.roll, u.pitch, u.yaw, u.velocity_x, u.velocity_y
        rebased = self.params.replay == 'rebased'
        for p, q, r, c, roll_l, pitch_l in self.replay_window(u, now):
            a_roll, a_pitch = (roll, pitch) if rebased else (roll_l, pitch_l)
            vx += c * math.sin(a_pitch) * math.cos(a_roll) * dt
            vy -= c * math.sin(a_roll) * dt
            roll += p * dt
            pitch += q * dt
            yaw += r * dt
        self.roll, self.pitch, self.vx, self.vy = roll, pitch, vx, vy
        # the velocity of the update is in the yaw frame of the update; turn it to ``yaw``
        self.yaw = u.yaw
        self._turn(yaw - u.yaw)
        self.updates += 1
        self.last_update_time = now
        self.last_height = u.height

    def replay_window(self, u: OffboardUpdate, now: float) -> list:
        """The stored cycles since the data behind ``u`` was captured: the last N + 1 (P4's
        sum from k - N to k) or, with ``delay_source='stamp'``, those after its stamp."""
        if self.params.delay_source == 'stamp':
            n = int(round((now - u.stamp) / self.params.dt))
        else:
            n = self.params.delay_cycles + 1
        n = min(max(n, 0), len(self.history))
        return list(self.history)[len(self.history) - n:]

    # --- queries ----------------------------------------------------------------------------
    @property
    def speed(self) -> float:
        return math.hypot(self.vx, self.vy)

    def update_age(self, now: float) -> float:
        return now - self.last_update_time

    def world_velocity(self) -> tuple[float, float]:
        """The lateral velocity in the world frame (rotated by the estimated yaw)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return c * self.vx - s * self.vy, s * self.vx + c * self.vy
