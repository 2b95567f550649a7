"""The vehicle's onboard command path with the blind-hover failsafe of P4 (800 Hz).

:class:`BlindHoverWatchdog` sits between the command radio and the firmware. Offboard commands
pass straight through while the switching logic is ``NORMAL``; otherwise the firmware gets
the emergency controller's commands (or motors off). It runs the lateral estimator every cycle
(:mod:`.lateral_estimator`), takes the offboard updates of the data channel, the propeller
thrusts and the calibration of P4 §5.2 (:mod:`.calibration`). Feed it, in onboard time:

* :meth:`on_command` for each radio command: returns it when it goes to the firmware now;
* :meth:`on_offboard_state` for each data-channel estimate;
* :meth:`on_thrusts` with the propeller thrusts (N);
* :meth:`step` every onboard cycle with the gyro: returns the emergency command to send (None
  while offboard commands pass through).
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from fma_msgs_py.records import RadioCommand
from fma_failsafe.core.blind_hover.calibration import Calibrator
from fma_failsafe.core.blind_hover.emergency_controller import emergency_command
from fma_failsafe.core.blind_hover.lateral_estimator import (LateralEstimator, OffboardUpdate,
                                                             VehicleConstants)
from fma_failsafe.core.blind_hover.params import BlindHoverParams
from fma_failsafe.core.blind_hover.switching import Inputs, Mode, SwitchingLogic, Transition


def offboard_update(position: ArrayLike, velocity_world: ArrayLike, quaternion_xyzw: ArrayLike,
                    stamp: float) -> OffboardUpdate:
    """Yawed-frame angles and velocity of an offboard estimate (R = R3(psi) R2(theta) R1(phi),
    P4 (4.8)-(4.12))."""
    yaw, pitch, roll = Rotation.from_quat(np.asarray(quaternion_xyzw, float)).as_euler('ZYX')
    v = np.asarray(velocity_world, dtype=float)
    c, s = math.cos(yaw), math.sin(yaw)
    return OffboardUpdate(roll=float(roll), pitch=float(pitch), yaw=float(yaw),
                          velocity_x=float(c * v[0] + s * v[1]),
                          velocity_y=float(-s * v[0] + c * v[1]),
                          height=float(np.asarray(position, float)[2]), stamp=float(stamp))


class BlindHoverWatchdog:
    """Estimator + switching logic + emergency controller + calibration of one vehicle."""

    def __init__(self, vehicle: VehicleConstants, params: BlindHoverParams | None = None) -> None:
        self.vehicle = vehicle
        self.params = params or BlindHoverParams()
        self.estimator = LateralEstimator(vehicle, self.params.estimator)
        self.switching = SwitchingLogic(self.params.switching)
        self.calibrator = Calibrator(vehicle, self.params.calibration,
                                     self.params.controller.gravity)
        self.command: RadioCommand | None = None
        self.command_time = -math.inf
        self.thrusts: tuple[float, ...] | None = None
        self.now = 0.0
        self.stationary = False
        self.output: RadioCommand | None = None     # what the firmware executes now
        self.cycles = 0
        self.missed_cycles = 0                      # cycles filled in for lost gyro samples
        self.last_step: float | None = None         # onboard time of the last cycle
        self.held_gyro = (0.0, 0.0, 0.0)
        self.command_arrived = False                # a command came in since the last cycle
        self.last_update_delay = math.nan           # s, onboard time - stamp of the last update

    @property
    def mode(self) -> Mode:
        return self.switching.mode

    def drain_transitions(self) -> list[Transition]:
        out, self.switching.transitions = self.switching.transitions, []
        return out

    # --- inputs -----------------------------------------------------------------------------
    def on_command(self, command: RadioCommand, now: float) -> RadioCommand | None:
        """A radio command arrived; returned when it goes to the firmware right away.

        ``now`` is the onboard clock of the last cycle; the command counts as received in the
        next cycle (:meth:`step`), as the firmware's loop would see it. Stamping it with the
        last cycle alone made a command that came in during a gap in the gyro samples look
        as old as the gap (a spurious command timeout, handed back by the next command)."""
        self.command, self.command_time = command, now
        self.command_arrived = True
        self._switch(now)
        if self.switching.mode is Mode.NORMAL:
            self.output = command
            return command
        return None

    def on_offboard_state(self, position: ArrayLike, velocity_world: ArrayLike,
                          quaternion_xyzw: ArrayLike, angular_velocity: ArrayLike,
                          stamp: float, now: float) -> None:
        """An offboard estimate arrived over the data channel (eqs. (4.21)-(4.22))."""
        u = offboard_update(position, velocity_world, quaternion_xyzw, stamp)
        self.last_update_delay = now - float(stamp)
        rate = float(np.linalg.norm(np.asarray(angular_velocity, float)))
        cal = self.calibrator
        flying = self.mode is Mode.NORMAL and self.command is not None and self.command.armed
        self.stationary = flying and cal.is_stationary(math.hypot(u.velocity_x, u.velocity_y),
                                                       rate)
        f_c = None
        if self.command is not None:
            f_c = [self.vehicle.mass * self.command.thrust / 4.0] * 4   # zero-moment mix
        cal.on_hover_sample(now, self.stationary, u.roll, u.pitch, f_c)
        roll_mis, pitch_mis = cal.misalignment
        self.estimator.update(OffboardUpdate(u.roll - roll_mis, u.pitch - pitch_mis, u.yaw,
                                             u.velocity_x, u.velocity_y, u.height, u.stamp), now)

    def on_thrusts(self, thrusts: ArrayLike) -> None:
        f = tuple(float(x) for x in thrusts)
        self.thrusts = f if len(f) == 4 and all(math.isfinite(x) for x in f) else None

    # --- every cycle ------------------------------------------------------------------------
    def step(self, now: float, gyro: ArrayLike) -> RadioCommand | None:
        """One onboard cycle at ``now`` with the gyro sample; the emergency command (or motors
        off) to send, None while offboard commands pass through.

        The estimator integrates a fixed ``dt`` per cycle, so a gap of n cycles since the last
        sample (a gyro sample lost on the way, e.g. a best-effort topic under CPU load) is
        filled with n - 1 cycles on the held sample before this one: the estimate then spans
        the same time as the vehicle's flight instead of falling behind it."""
        g = (float(gyro[0]), float(gyro[1]), float(gyro[2]))
        dt = self.params.estimator.dt
        if self.command_arrived:
            self.command_time = max(self.command_time, now)
            self.command_arrived = False
        if self.last_step is not None:
            gap = int(round((now - self.last_step) / dt)) - 1
            for i in range(min(gap, self.params.estimator.max_delay_cycles)):
                self.missed_cycles += 1
                self._cycle(self.last_step + dt, self.held_gyro)
        self.held_gyro = g
        return self._cycle(now, g)

    def _cycle(self, now: float, g: tuple[float, float, float]) -> RadioCommand | None:
        self.now = self.last_step = now
        self.cycles += 1
        out = self.output
        motors_on = out is not None and out.armed and out.thrust > 0
        self.calibrator.on_gyro(now, g, motors_on, self.stationary)
        scale = self.calibrator.thrust_scale
        collective = out.thrust * scale if motors_on else 0.0
        bias = tuple(float(b) for b in self.calibrator.gyro_bias)
        self.estimator.step(g, bias, self.thrusts, collective)
        mode = self._switch(now)
        if mode is Mode.NORMAL:
            return None
        if mode in (Mode.EMERGENCY_HOVER, Mode.CRASH_LANDING):
            e = self.estimator
            descent = self.params.switching.descent_accel if mode is Mode.CRASH_LANDING else 0.0
            cmd = emergency_command(e.roll, e.pitch, e.vx, e.vy, self.params.controller,
                                    descent_accel=descent, thrust_scale=scale)
            self.output = RadioCommand(stamp=now, thrust=cmd.thrust, rates=cmd.rates,
                                       armed=True, mocap_lost=True)
        else:
            self.output = RadioCommand(stamp=now, thrust=0.0, rates=(0.0, 0.0, 0.0),
                                       armed=False, mocap_lost=True)
        return self.output

    def _switch(self, now: float) -> Mode:
        e, cmd = self.estimator, self.command
        return self.switching.step(Inputs(
            now=now, command_age=now - self.command_time if cmd is not None else math.inf,
            armed=cmd is not None and cmd.armed, mocap_lost=cmd is not None and cmd.mocap_lost,
            update_age=e.update_age(now), max_angle=max(abs(e.roll), abs(e.pitch)),
            speed=e.speed, height=e.last_height))

    def status(self) -> dict[str, str]:
        """Key values for the state topic."""
        e, s, c = self.estimator, self.switching, self.calibrator
        return {'mode': s.mode.value, 'cause': s.cause, 'time_in_mode': f'{self.now - s.entered:.4f}',
                'landing_duration': f'{s.landing_duration:.3f}',
                'roll_deg': f'{math.degrees(e.roll):.2f}', 'pitch_deg': f'{math.degrees(e.pitch):.2f}',
                'vx': f'{e.vx:.3f}', 'vy': f'{e.vy:.3f}',
                'update_age': f'{e.update_age(self.now):.3f}', 'updates': str(e.updates),
                'cycles': str(self.cycles), 'missed_cycles': str(self.missed_cycles),
                'last_update_delay': f'{self.last_update_delay:.4f}',
                'gyro_bias': ','.join(f'{b:.5f}' for b in c.gyro_bias),
                'thrust_scale': f'{c.thrust_scale:.4f}',
                'hover_calibrations': str(c.hover_calibrations)}
