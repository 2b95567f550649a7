"""Mission runner state machine (pure Python): take off, hover, fly waypoints, land.

Phases, in order::

    WAIT_START -> TAKEOFF -> HOVER -> WAYPOINT 0..n-1 -> LAND -> DONE

* WAIT_START: until ``start_delay`` seconds after the first position estimate.
* TAKEOFF: setpoint ``takeoff_height`` above the start x-y (start yaw); ends when the vehicle is
  within ``tolerance`` of it.
* HOVER: hold the take-off point for ``hover_time``.
* WAYPOINT i: setpoint = waypoint i; once within ``tolerance``, hold ``hold_time``. With
  ``waypoints_from_start`` the waypoints' x and y are offsets from the start position (z stays a
  height): every vehicle of a fleet flies the same pattern in its own space.
* LAND (only if ``land``): ask the controller to land (retried until it accepts), then wait for
  the controller to report IDLE. Without ``land`` the mission is DONE after the last waypoint
  (the vehicle keeps hovering there).

At the start of every phase the runner emits a :class:`PhaseEvent` whose ``kind`` is one of
``takeoff``, ``hover``, ``waypoint``, ``land``, ``done`` and whose values carry
``target = 'x,y,z'`` (and ``index`` for waypoints): the summary tool cuts recordings at them.

A mission that cannot go on gives up instead of waiting for ever: when the controller reports
IDLE (motors off: a failsafe landed or cut the vehicle) during take-off, hover or a waypoint,
or when take-off, a waypoint (until reached) or the landing takes longer than
``phase_timeout`` (0 = never), it emits ``aborted`` (values ``reason``, ``phase``) and goes to
DONE. Every ``done`` event carries ``outcome``: ``completed`` or ``aborted``.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray


class Phase(enum.Enum):
    WAIT_START = 'wait_start'
    TAKEOFF = 'takeoff'
    HOVER = 'hover'
    WAYPOINT = 'waypoint'
    LAND = 'land'
    DONE = 'done'


@dataclass(frozen=True)
class Waypoint:
    position: tuple[float, float, float]
    yaw: float = 0.0


@dataclass(frozen=True)
class MissionParams:
    takeoff_height: float = 1.0
    hover_time: float = 5.0
    waypoints: tuple[Waypoint, ...] = (Waypoint((1.0, 0.0, 1.0)), Waypoint((1.0, 1.0, 1.0)),
                                       Waypoint((0.0, 1.0, 1.0)), Waypoint((0.0, 0.0, 1.0)))
    hold_time: float = 1.0
    tolerance: float = 0.1
    land: bool = True
    start_delay: float = 1.0
    waypoints_from_start: bool = False    # waypoint x, y relative to the start x, y
    land_retry: float = 1.0         # s between land requests the controller has not accepted
    phase_timeout: float = 60.0     # s a take-off, waypoint or landing may take (0 = no limit)

    def __post_init__(self) -> None:
        for name in ('takeoff_height', 'tolerance', 'land_retry'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'mission parameter {name} must be > 0, got {value}')
        for name in ('hover_time', 'hold_time', 'start_delay', 'phase_timeout'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f'mission parameter {name} must be >= 0, got {value}')


def waypoints_from_flat(values: Sequence[float]) -> tuple[Waypoint, ...]:
    """``[x, y, z, yaw, x, y, z, yaw, ...]`` -> waypoints; raises ValueError naming the problem."""
    values = [float(v) for v in values]
    if len(values) % 4:
        raise ValueError(f'waypoints must be a flat list of x,y,z,yaw quadruples, got '
                         f'{len(values)} numbers')
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f'waypoints contain a non-finite value: {values}')
    return tuple(Waypoint((values[i], values[i + 1], values[i + 2]), values[i + 3])
                 for i in range(0, len(values), 4))


@dataclass(frozen=True)
class PhaseEvent:
    kind: str                       # takeoff / hover / waypoint / land / done / aborted
    values: dict[str, str] = field(default_factory=dict)


@dataclass
class Actions:
    """What the node must do after a :meth:`MissionRunner.step`."""

    setpoint: tuple[NDArray[np.float64], float] | None = None   # (position, yaw) to publish
    events: list[PhaseEvent] = field(default_factory=list)
    request_land: bool = False


def _fmt(p: ArrayLike) -> str:
    return ','.join(f'{float(v):.3f}' for v in p)


class MissionRunner:
    """Feed it the vehicle position and controller modes; it says what to publish."""

    def __init__(self, params: MissionParams | None = None) -> None:
        self.params = params or MissionParams()
        self.phase = Phase.WAIT_START
        self.index = -1                     # waypoint index in WAYPOINT
        self.target: NDArray[np.float64] | None = None
        self.target_yaw = 0.0
        self._first_estimate: float | None = None
        self.start_xy = np.zeros(2)         # where the vehicle was when it took off
        self._phase_start = 0.0
        self._reached_at: float | None = None
        self._land_accepted = False
        self._last_land_request = -math.inf
        self._controller_idle = False
        self._controller_flew = False       # the controller reported FLYING at least once
        self._abort_reason = ''
        self.outcome = ''                   # 'completed' or 'aborted' once DONE

    @property
    def done(self) -> bool:
        return self.phase is Phase.DONE

    # --- inputs ---------------------------------------------------------------------------
    def on_land_response(self, accepted: bool, controller_idle: bool = False) -> None:
        """Result of a land request: ``accepted`` (the controller is landing), or refused
        because the controller is already IDLE (``controller_idle``: nothing left to do)."""
        if self.phase is Phase.LAND:
            self._land_accepted = self._land_accepted or accepted or controller_idle
            self._controller_idle = self._controller_idle or controller_idle

    def on_controller_mode(self, mode: str) -> None:
        """A mode change of the controller (its ``controller/mode`` events, value ``to``)."""
        if self.phase is Phase.LAND and self._land_accepted and mode == 'IDLE':
            self._controller_idle = True
        if mode == 'FLYING':
            self._controller_flew = True
        elif (mode == 'IDLE' and self._controller_flew and not self._abort_reason
              and self.phase in (Phase.TAKEOFF, Phase.HOVER, Phase.WAYPOINT)):
            self._abort_reason = f'the controller went IDLE (motors off) during {self.phase.value}'

    # --- the machine ----------------------------------------------------------------------
    def step(self, t: float, position: ArrayLike | None, yaw: float = 0.0) -> Actions:
        """Advance at time ``t`` with the latest position estimate (None if there is none)."""
        actions = Actions()
        p = None if position is None else np.asarray(position, dtype=float)
        if p is not None and not np.all(np.isfinite(p)):
            p = None
        if self.phase is Phase.WAIT_START:
            if p is not None and self._first_estimate is None:
                self._first_estimate = t
            if (p is not None and self._first_estimate is not None
                    and t - self._first_estimate >= self.params.start_delay):
                self.start_xy = np.array([p[0], p[1]])
                start = np.array([p[0], p[1], self.params.takeoff_height])
                self._enter(t, Phase.TAKEOFF, start, yaw, actions)
            return actions
        if self.phase not in (Phase.WAIT_START, Phase.DONE):
            reason = self._abort_reason or self._overdue(t)
            if reason:
                self._abort(t, reason, p, actions)
                return actions
        if self.phase in (Phase.TAKEOFF, Phase.HOVER, Phase.WAYPOINT):
            near = p is not None and float(np.linalg.norm(p - self.target)) <= self.params.tolerance
            if self.phase is Phase.TAKEOFF:
                if near:
                    self._enter(t, Phase.HOVER, self.target, self.target_yaw, actions)
            elif self.phase is Phase.HOVER:
                if t - self._phase_start >= self.params.hover_time:
                    self._next_waypoint(t, 0, actions)
            else:
                if near and self._reached_at is None:
                    self._reached_at = t
                if (self._reached_at is not None
                        and t - self._reached_at >= self.params.hold_time):
                    self._next_waypoint(t, self.index + 1, actions)
            return actions
        if self.phase is Phase.LAND:
            if self._controller_idle:
                self.outcome = 'completed'
                self._enter(t, Phase.DONE, p if p is not None else self.target, self.target_yaw,
                            actions, extra={'outcome': 'completed'})
            elif (not self._land_accepted
                  and t - self._last_land_request >= self.params.land_retry):
                self._last_land_request = t
                actions.request_land = True
        return actions

    def _overdue(self, t: float) -> str:
        """Why the current phase has taken too long ('' if it has not)."""
        limit = self.params.phase_timeout
        if limit <= 0.0 or t - self._phase_start <= limit:
            return ''
        if self.phase is Phase.WAYPOINT and self._reached_at is not None:
            return ''                       # reached: only the hold is left
        if self.phase is Phase.HOVER:
            return ''                       # ends by itself after hover_time
        what = f'waypoint {self.index}' if self.phase is Phase.WAYPOINT else self.phase.value
        return f'{what} not finished within phase_timeout {limit:g} s'

    def _abort(self, t: float, reason: str, position, actions: Actions) -> None:
        phase = self.phase.value
        actions.events.append(PhaseEvent('aborted', {'reason': reason, 'phase': phase}))
        self.outcome = 'aborted'
        self._enter(t, Phase.DONE, position if position is not None else self.target,
                    self.target_yaw, actions, extra={'outcome': 'aborted', 'reason': reason})

    def _next_waypoint(self, t: float, index: int, actions: Actions) -> None:
        waypoints = self.params.waypoints
        if index < len(waypoints):
            wp = waypoints[index]
            self.index = index
            target = np.array(wp.position)
            if self.params.waypoints_from_start:
                target[:2] += self.start_xy
            self._enter(t, Phase.WAYPOINT, target, wp.yaw, actions,
                        extra={'index': str(index)})
        elif self.params.land:
            landing = np.array([self.target[0], self.target[1], 0.0])
            self._enter(t, Phase.LAND, landing, self.target_yaw, actions, publish=False)
            self._last_land_request = t
            actions.request_land = True
        else:
            self.outcome = 'completed'
            self._enter(t, Phase.DONE, self.target, self.target_yaw, actions, publish=False,
                        extra={'outcome': 'completed'})

    def _enter(self, t: float, phase: Phase, target: ArrayLike, yaw: float, actions: Actions,
               extra: dict[str, str] | None = None, publish: bool = True) -> None:
        self.phase = phase
        self._phase_start = t
        self._reached_at = None
        self.target = np.asarray(target, dtype=float).copy()
        self.target_yaw = float(yaw)
        values = {'target': _fmt(self.target), 'yaw': f'{self.target_yaw:.3f}'}
        values.update(extra or {})
        actions.events.append(PhaseEvent(phase.value, values))
        if publish and phase is not Phase.DONE:
            actions.setpoint = (self.target.copy(), self.target_yaw)

    def current_setpoint(self) -> tuple[NDArray[np.float64], float] | None:
        """The setpoint to repeat (None outside TAKEOFF/HOVER/WAYPOINT)."""
        if self.phase in (Phase.TAKEOFF, Phase.HOVER, Phase.WAYPOINT):
            return self.target.copy(), self.target_yaw
        return None
