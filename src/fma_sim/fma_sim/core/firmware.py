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

Extension point (onboard controllers): a command in another mode than body rates (today:
``RadioCommand.relaxed_hover`` set, the P3 relaxed hover) is handed, every cycle, to an
*onboard controller* object registered for that mode, which replaces the rate loop and the
mixer and returns the per-propeller thrusts (N). The watchdog (timeout, ``armed``) stays in
the firmware. Controllers come from ``onboard_factories`` (mode -> factory(VehicleModel)) or,
by default, from the Python entry-point group ``fma_sim.onboard_controllers`` (fma_failsafe
registers ``relaxed_hover``), created on the first command of their mode. A mode without a
controller, or a controller that raises ValueError, switches the motors off and leaves the
reason in ``Firmware.onboard_error``.
"""
from __future__ import annotations

from importlib.metadata import entry_points
from typing import Callable, Protocol

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import VehicleModel
from fma_msgs_py.records import RadioCommand

ONBOARD_CONTROLLER_GROUP = 'fma_sim.onboard_controllers'
RATE_MODE = 'rates'
RELAXED_HOVER_MODE = 'relaxed_hover'


class OnboardController(Protocol):
    """Replaces rate loop + mixer for the commands of one mode (see the module doc)."""

    def update(self, command: RadioCommand, gyro: NDArray[np.float64],
               now: float) -> NDArray[np.float64]:
        """Per-propeller thrust commands (N) for this cycle."""


OnboardFactory = Callable[[VehicleModel], OnboardController]


def command_mode(command: RadioCommand) -> str:
    """Which controller a command is for: ``'rates'`` or an onboard mode name."""
    return RATE_MODE if getattr(command, 'relaxed_hover', None) is None else RELAXED_HOVER_MODE


def installed_onboard_factories() -> dict[str, OnboardFactory]:
    """Onboard controllers registered by installed packages (entry points)."""
    return {ep.name: ep.load() for ep in entry_points(group=ONBOARD_CONTROLLER_GROUP)}


def mixer_matrix(model: VehicleModel) -> NDArray[np.float64]:
    """M of eq. (4.4) with the collective in the first row (thrusts -> [F, tau_x, tau_y, tau_z])."""
    arm, kappa = model.arm_length, model.torque_to_thrust
    return np.array([[1.0, 1.0, 1.0, 1.0],
                     [0.0, arm, 0.0, -arm],
                     [-arm, 0.0, arm, 0.0],
                     [kappa, -kappa, kappa, -kappa]])


class Firmware:
    """Rate controller + mixer + command watchdog of one vehicle."""

    def __init__(self, model: VehicleModel,
                 onboard_factories: dict[str, OnboardFactory] | None = None) -> None:
        self.model = model
        self.onboard_factories = onboard_factories      # None: entry points, looked up lazily
        self.onboard: dict[str, OnboardController] = {}
        self.onboard_error = ''
        self.mode = 'off'                                # 'off', 'rates' or an onboard mode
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
            self.mode = 'off'
            self.thrust_command[:] = 0.0
            return self.thrust_command
        if cmd.relaxed_hover is not None:
            return self._onboard_update(command_mode(cmd), cmd, gyro, now)
        self.motors_on = True
        self.mode = RATE_MODE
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

    # --- onboard controllers (extension point) ---------------------------------------------
    def install_onboard_controller(self, mode: str, controller: OnboardController) -> None:
        """Use ``controller`` for the commands of ``mode`` (replaces any earlier one)."""
        self.onboard[mode] = controller

    def _onboard_controller(self, mode: str) -> OnboardController:
        controller = self.onboard.get(mode)
        if controller is None:
            if self.onboard_factories is None:
                self.onboard_factories = installed_onboard_factories()
            factory = self.onboard_factories.get(mode)
            if factory is None:
                raise ValueError(f'no onboard controller installed for mode {mode!r} '
                                 f'(entry points {ONBOARD_CONTROLLER_GROUP}: '
                                 f'{", ".join(self.onboard_factories) or "none"})')
            controller = self.onboard[mode] = factory(self.model)
        return controller

    def _onboard_update(self, mode: str, cmd: RadioCommand, gyro: NDArray[np.float64],
                        now: float) -> NDArray[np.float64]:
        try:
            thrusts = self._onboard_controller(mode).update(cmd, gyro, now)
        except ValueError as exc:
            self.onboard_error = str(exc)
            self.motors_on = False
            self.mode = 'off'
            self.thrust_command[:] = 0.0
            return self.thrust_command
        self.onboard_error = ''
        self.motors_on = True
        self.mode = mode
        self.thrust_command = np.asarray(thrusts, dtype=float)
        return self.thrust_command
