"""Onboard firmware of a quadrocopter (P4 §2.3): body-rate loop on the gyro and mixer.

Runs every physics step (800 Hz by default). The offboard command gives the
mass-normalised collective thrust c and the body rates (p, q, r); the rate loop
asks for the angular acceleration K (omega_cmd - omega_gyro), turned into a torque
with the rigid-body model (eq. (4.3), read as I omega_dot = l - omega x I omega), and
the mixer inverts (4.4) for the four propeller thrusts:

    [sum f; l (f2 - f4); l (f3 - f1); kappa (f1 - f2 + f3 - f4)] = M f.

When the demand does not fit [f_min, f_max] the yaw torque is reduced to what
fits first, then the thrusts are clipped. No valid command for ``command_timeout`` seconds, or
``armed`` false, switches the motors off.
"""
from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import VehicleModel
from fma_msgs_py.records import RadioCommand


def mixer_matrix(model: VehicleModel) -> NDArray[np.float64]:
    """M of eq. (4.4) with the collective in the first row (thrusts -> [F, tau_x, tau_y, tau_z])."""
    arm, kappa = model.arm_length, model.torque_to_thrust
    return np.array([[1.0, 1.0, 1.0, 1.0],
                     [0.0, arm, 0.0, -arm],
                     [-arm, 0.0, arm, 0.0],
                     [kappa, -kappa, kappa, -kappa]])


class Firmware:
    """Rate controller + mixer + command watchdog of one vehicle."""

    def __init__(self, model: VehicleModel) -> None:
        self.model = model
        self.gains = np.asarray(model.firmware.rate_gains, dtype=float)
        self.inertia = np.array(model.inertia, dtype=float)
        self.inertia[2, 2] += model.num_propellers * model.rotor_inertia
        self.mix_inverse = np.linalg.inv(mixer_matrix(model))
        self._mix_rows = [tuple(float(v) for v in row) for row in self.mix_inverse]
        self._inertia = [tuple(float(v) for v in row) for row in self.inertia]
        self._gains = tuple(float(k) for k in self.gains)
        self.command: RadioCommand | None = None
        self.command_time = -np.inf
        self.thrust_command = np.zeros(model.num_propellers)
        self.motors_on = False

    def receive(self, command: RadioCommand, now: float) -> None:
        """A command arrived over the radio at sim time ``now``."""
        self.command = command
        self.command_time = now

    def update(self, gyro: NDArray[np.float64], now: float) -> NDArray[np.float64]:
        """One firmware cycle: per-propeller thrust commands (N), zeros when the motors are off."""
        cmd = self.command
        fw = self.model.firmware
        if cmd is None or not cmd.armed or now - self.command_time > fw.command_timeout:
            self.motors_on = False
            self.thrust_command[:] = 0.0
            return self.thrust_command
        self.motors_on = True
        # plain floats: this runs every physics step, where numpy's per-call cost dominates
        lim = fw.max_rate
        gx, gy, gz = float(gyro[0]), float(gyro[1]), float(gyro[2])
        kp, kq, kr = self._gains
        rp, rq, rr = (min(max(float(r), -lim), lim) for r in cmd.rates)
        ax, ay, az = kp * (rp - gx), kq * (rq - gy), kr * (rr - gz)     # desired omega_dot
        (i00, i01, i02), (i10, i11, i12), (i20, i21, i22) = self._inertia
        hx = i00 * gx + i01 * gy + i02 * gz                               # I omega
        hy = i10 * gx + i11 * gy + i12 * gz
        hz = i20 * gx + i21 * gy + i22 * gz
        torque = (i00 * ax + i01 * ay + i02 * az + gy * hz - gz * hy,     # I omega_dot
                  i10 * ax + i11 * ay + i12 * az + gz * hx - gx * hz,     #  + omega x I omega
                  i20 * ax + i21 * ay + i22 * az + gx * hy - gy * hx)
        total = self.model.mass * max(cmd.thrust, 0.0)
        self.thrust_command = self.mix(total, torque)
        return self.thrust_command

    def mix(self, total: float, torque) -> NDArray[np.float64]:
        """Thrusts for a collective force and body torque, within [f_min, f_max]."""
        lo, hi = self.model.thrust_min, self.model.thrust_max
        n = self.model.num_propellers
        total = min(max(total, n * lo), n * hi)
        tx, ty, tz = float(torque[0]), float(torque[1]), float(torque[2])
        base = [r[0] * total + r[1] * tx + r[2] * ty for r in self._mix_rows]
        yaw = [r[3] * tz for r in self._mix_rows]
        f = [b + y for b, y in zip(base, yaw)]
        if min(f) < lo or max(f) > hi:
            # keep as much of the yaw torque as fits, then clip (roll/pitch first)
            scale = 1.0
            for b, y in zip(base, yaw):
                if y > 0.0:
                    scale = min(scale, max(hi - b, 0.0) / y)
                elif y < 0.0:
                    scale = min(scale, min(lo - b, 0.0) / y)
            f = [min(max(b + scale * y, lo), hi) for b, y in zip(base, yaw)]
        return np.array(f)
