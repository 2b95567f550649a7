"""Flight modes of the offboard controller: IDLE -> FLYING -> LANDING -> IDLE (pure Python).

:class:`FlightManager` owns the reference generator and the tracking controller and decides
what goes into every command:

* **IDLE**: ``armed=False``, ``c = 0`` (motors off).
* **FLYING**: track the shaped setpoint or the trajectory. With ``auto_arm`` the first setpoint
  or trajectory arms the vehicle; the reference then starts where the vehicle is (take-off from
  where it stands).
* **LANDING**: hold the x-y of the estimate at the landing request and move the reference
  height down at ``land_speed``; once the estimate is below ``touchdown_height`` and nearly
  still the motors go off (-> IDLE).
* The estimate is predicted forward from its capture stamp to the command time
  (``p + v * age``, age clipped to ``estimate_timeout``) to compensate the mocap latency.
* **Mocap lost** (no estimate for ``estimate_timeout`` while FLYING/LANDING): the commands keep
  flowing with ``mocap_lost=True``, ``c = g / (cos theta cos phi)`` of the last estimated
  attitude (P4 (4.30); ``g`` without one) and zero body rates. This is the hand-over point to
  the onboard blind-hover failsafe (P4 §4.3: the vehicle switches to its emergency controller
  when it sees the flag); the offboard side only keeps the vehicle level until the estimate
  returns, then resumes tracking.

Bad inputs (non-finite setpoint, trajectory or estimate) are refused by the ``set_*`` methods,
which return an error text for the node to log; the last good input stays in use.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param
from fma_msgs_py.quaternion import yaw_from_quaternion_xyzw
from fma_msgs_py.records import Trajectory
from fma_planner.core.reference_shaper import ReferenceGenerator, ShaperLimits
from fma_planner.core.tracking_controller import (ControlOutput, ControllerGains, Reference,
                                                  TrackingController, blind_hover_thrust)


class Mode(enum.Enum):
    IDLE = 'IDLE'
    FLYING = 'FLYING'
    LANDING = 'LANDING'


@dataclass(frozen=True)
class FlightParams:
    estimate_timeout: float = param(
        0.1, 'no estimate for this long (s) = mocap lost', minimum=1e-3)
    auto_arm: bool = param(True, 'the first setpoint/trajectory arms and takes off')
    land_speed: float = param(0.4, 'descent speed when landing (m/s)', minimum=0.01, maximum=5.0)
    touchdown_height: float = param(
        0.05, 'below this height and nearly still = landed (m)', minimum=0.0, maximum=1.0)
    touchdown_speed: float = 0.1       # m/s, "nearly still"
    land_depth: float = 0.1            # m, the landing reference stops this far below touchdown

    def __post_init__(self) -> None:
        for name in ('estimate_timeout', 'land_speed', 'touchdown_speed', 'land_depth'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'controller parameter {name} must be > 0, got {value}')
        if not math.isfinite(self.touchdown_height):
            raise ValueError('controller parameter touchdown_height must be finite')


@dataclass(frozen=True)
class Command:
    """One command for the radio plus what the node reports."""

    thrust: float
    rates: tuple[float, float, float]
    armed: bool
    mocap_lost: bool
    mode: Mode
    reference: Reference | None
    control: ControlOutput | None


@dataclass
class _Estimate:
    time: float                        # when it was received (controller clock)
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    stamp: float                       # capture time of the measurement it is based on


class FlightManager:
    """Mode logic + reference + controller. Feed estimates and inputs, call :meth:`step`."""

    def __init__(self, gains: ControllerGains | None = None, limits: ShaperLimits | None = None,
                 params: FlightParams | None = None) -> None:
        self.controller = TrackingController(gains)
        self.reference = ReferenceGenerator(limits)
        self.params = params or FlightParams()
        self.mode = Mode.IDLE
        self.estimate: _Estimate | None = None
        self.mode_changes: list[tuple[float, Mode, Mode]] = []    # drained by the node
        self._pending: tuple[str, object] | None = None        # arm request waiting for estimate
        self._land_z: float | None = None
        self._last_time: float | None = None
        self.mocap_lost = False

    # --- inputs ---------------------------------------------------------------------------
    def set_estimate(self, t: float, position: ArrayLike, velocity: ArrayLike,
                     quaternion: ArrayLike, stamp: float | None = None) -> str | None:
        """A state estimate received at ``t``; ``stamp`` is its capture time (default ``t``):
        the controller predicts the position forward over the age ``t_now - stamp``."""
        p, v, q = (np.asarray(a, dtype=float) for a in (position, velocity, quaternion))
        if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v)) and np.all(np.isfinite(q))
                and p.shape == (3,) and v.shape == (3,) and q.shape == (4,)
                and np.linalg.norm(q) > 1e-6):
            return 'estimate is not finite (or has a zero quaternion): ignored'
        if stamp is None or not math.isfinite(stamp):
            stamp = t
        self.estimate = _Estimate(t, p, v, q / np.linalg.norm(q), float(stamp))
        return None

    def set_setpoint(self, t: float, position: ArrayLike, yaw: float) -> str | None:
        p = np.asarray(position, dtype=float)
        if p.shape != (3,) or not (np.all(np.isfinite(p)) and math.isfinite(yaw)):
            return f'setpoint is not finite: p={p.tolist()} yaw={yaw}: ignored'
        if self.mode is Mode.FLYING:
            self.reference.set_setpoint(p, yaw)
        elif self.mode is Mode.IDLE and self.params.auto_arm:
            self._pending = ('setpoint', (p, float(yaw)))
            self._try_arm(t)
        elif self.mode is Mode.IDLE:
            return 'setpoint while IDLE and auto_arm is off: call ~/arm first'
        else:
            return 'setpoint while LANDING: ignored'
        return None

    def set_trajectory(self, t: float, traj: Trajectory) -> str | None:
        if self.mode is Mode.FLYING:
            if not self.reference.set_trajectory(traj):
                return 'trajectory starts before the one in use: ignored'
        elif self.mode is Mode.IDLE and self.params.auto_arm:
            self._pending = ('trajectory', traj)
            self._try_arm(t)
        elif self.mode is Mode.IDLE:
            return 'trajectory while IDLE and auto_arm is off: call ~/arm first'
        else:
            return 'trajectory while LANDING: ignored'
        return None

    @property
    def has_nothing_to_do(self) -> bool:
        """Motors off and no setpoint, trajectory or arm request waiting: the controller could
        sleep until one comes."""
        return self.mode is Mode.IDLE and self._pending is None

    def arm(self, t: float, on: bool) -> tuple[bool, str]:
        """``~/arm``: True arms and holds the current position; False = motors off now."""
        if not on:
            self._pending = None
            if self.mode is not Mode.IDLE:
                self._set_mode(t, Mode.IDLE)
            return True, 'disarmed'
        if self.mode is not Mode.IDLE:
            return True, f'already armed ({self.mode.value})'
        if not self._estimate_fresh(t):
            return False, 'no fresh estimate: cannot arm'
        self._pending = ('hold', None)
        self._try_arm(t)
        return True, 'armed, holding position'

    def fallback_command(self) -> Command:
        """What to send when :meth:`step` cannot compute a command (non-finite): the level
        blind-hover command with ``mocap_lost`` set (thrust ``g / tilt``, zero rates; motors off
        when idle), after resetting the controller."""
        self.controller.reset()
        est = self.estimate
        thrust = blind_hover_thrust(None if est is None else est.quaternion,
                                    self.controller.gains.gravity)
        if not math.isfinite(thrust):
            thrust = self.controller.gains.gravity
        armed = self.mode is not Mode.IDLE
        return Command(thrust if armed else 0.0, (0.0, 0.0, 0.0), armed, armed, self.mode, None,
                       None)

    def forget_estimate(self) -> None:
        """Drop the estimate (a controller going to sleep: it would be stale on waking)."""
        self.estimate = None

    def request_arm(self, t: float) -> tuple[bool, str]:
        """Arm and hold position as soon as a fresh estimate arrives (:meth:`arm` refuses
        without one; a controller that slept through the estimates has none yet)."""
        if self.mode is not Mode.IDLE:
            return True, f'already armed ({self.mode.value})'
        self._pending = ('hold', None)
        self._try_arm(t)
        return True, ('armed, holding position' if self.mode is not Mode.IDLE
                      else 'arming on the next fresh estimate')

    def land(self, t: float) -> tuple[bool, str]:
        """``~/land``: descend from the current x-y."""
        if self.mode is Mode.IDLE:
            self._pending = None
            return False, 'not flying'
        if self.mode is Mode.LANDING:
            return True, 'already landing'
        est = self.estimate
        last = self.reference.last
        xy = (est.position if est is not None else last.position)[:2]
        z = float(est.position[2] if est is not None else last.position[2])
        yaw = last.yaw if last is not None else 0.0
        self.reference.reset(np.array([xy[0], xy[1], z]), yaw, t)
        self._land_z = z
        self._set_mode(t, Mode.LANDING)
        return True, 'landing'

    # --- output ---------------------------------------------------------------------------
    def step(self, t: float) -> Command:
        dt = 0.0 if self._last_time is None else max(t - self._last_time, 0.0)
        self._last_time = t
        if self.mode is Mode.IDLE:
            self._try_arm(t)
        if self.mode is Mode.IDLE:
            self.mocap_lost = False
            return Command(0.0, (0.0, 0.0, 0.0), False, False, Mode.IDLE, None, None)
        if self.mode is Mode.LANDING:
            ref = self._landing_reference(dt)
        else:
            ref = self.reference.update(t)
        self.mocap_lost = not self._estimate_fresh(t)
        if self.mocap_lost:
            q = self.estimate.quaternion if self.estimate is not None else None
            thrust = blind_hover_thrust(q, self.controller.gains.gravity)
            return Command(thrust, (0.0, 0.0, 0.0), True, True, self.mode, ref, None)
        est = self.estimate
        # compensate the estimate's age (mocap latency + transport), at most estimate_timeout
        age = float(np.clip(t - est.stamp, 0.0, self.params.estimate_timeout))
        position = est.position + est.velocity * age
        out = self.controller.update(position, est.velocity, est.quaternion, ref, dt)
        if self.mode is Mode.LANDING and self._touched_down():
            self._set_mode(t, Mode.IDLE)
            return Command(0.0, (0.0, 0.0, 0.0), False, False, Mode.IDLE, ref, out)
        return Command(out.thrust, out.rates, True, False, self.mode, ref, out)

    # --- internals ------------------------------------------------------------------------
    def _estimate_fresh(self, t: float) -> bool:
        return (self.estimate is not None
                and t - self.estimate.time <= self.params.estimate_timeout)

    def _try_arm(self, t: float) -> None:
        if self._pending is None or not self._estimate_fresh(t):
            return
        kind, payload = self._pending
        self._pending = None
        est = self.estimate
        self.reference.reset(est.position, yaw_from_quaternion_xyzw(est.quaternion), t)
        self.controller.reset()
        if kind == 'setpoint':
            position, yaw = payload
            self.reference.set_setpoint(position, yaw)
        elif kind == 'trajectory':
            self.reference.set_trajectory(payload)
        self._set_mode(t, Mode.FLYING)

    def _landing_reference(self, dt: float) -> Reference:
        """Descend at land_speed above the x-y where the landing started."""
        floor = self.params.touchdown_height - self.params.land_depth
        self._land_z = max(floor, self._land_z - self.params.land_speed * dt)
        last = self.reference.last
        descending = self._land_z > floor
        ref = Reference(position=np.array([last.position[0], last.position[1], self._land_z]),
                        velocity=np.array([0.0, 0.0, -self.params.land_speed if descending
                                           else 0.0]), yaw=last.yaw)
        self.reference.last = ref
        return ref

    def _touched_down(self) -> bool:
        est = self.estimate
        return (est is not None and est.position[2] < self.params.touchdown_height
                and float(np.linalg.norm(est.velocity)) < self.params.touchdown_speed)

    def _set_mode(self, t: float, mode: Mode) -> None:
        if mode is not self.mode:
            self.mode_changes.append((t, self.mode, mode))
            self.mode = mode
            if mode is Mode.IDLE:
                self._land_z = None
                self.controller.reset()
