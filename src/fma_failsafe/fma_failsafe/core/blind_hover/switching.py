"""Switching logic of P4 §4.3 (Fig. 4.4) as an explicit state machine, one step per cycle.

States: ``NORMAL`` (offboard commands pass through), ``EMERGENCY_HOVER`` (onboard controller
for ``hover_duration``), ``CRASH_LANDING`` (c = g - ``descent_accel`` for the time to descend
from the last measured height, T = sqrt(2 (h - h_floor) / a)), ``IDLE`` (motors off after the
landing), ``MOTORS_OFF`` (the entry check failed: fall ballistically).

Triggers while the vehicle flies (last command armed): no radio command for
``command_timeout``, or the commands carry the offboard "mocap lost" flag. On the first
emergency step the estimate is checked once: last offboard update younger than
``max_update_age``, |roll|, |pitch| below ``max_entry_angle_deg``, speed below
``max_entry_speed``; otherwise the motors go off at once. From every emergency state, a fresh
command without the flag hands control straight back (``NORMAL``).

Timing: a state that lasts T is left on the first cycle at or after its entry time + T.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from fma_failsafe.core.blind_hover.params import SwitchingParams

_EPS = 1e-9        # s: cycle times are sums of floats


class Mode(enum.Enum):
    NORMAL = 'NORMAL'
    EMERGENCY_HOVER = 'EMERGENCY_HOVER'
    CRASH_LANDING = 'CRASH_LANDING'
    IDLE = 'IDLE'
    MOTORS_OFF = 'MOTORS_OFF'


EMERGENCY_MODES = (Mode.EMERGENCY_HOVER, Mode.CRASH_LANDING, Mode.IDLE, Mode.MOTORS_OFF)


@dataclass(frozen=True)
class Inputs:
    """What the switching logic looks at in one cycle."""

    now: float                       # onboard time, s
    command_age: float               # s since the last radio command (inf: none yet)
    armed: bool                      # the last radio command had the motors on
    mocap_lost: bool                 # the last radio command carried the mocap-lost flag
    update_age: float                # s since the last offboard update (inf: none yet)
    max_angle: float                 # max(|roll|, |pitch|) of the estimate, rad
    speed: float                     # estimated lateral speed, m/s
    height: float                    # last measured height, m (nan: unknown)


@dataclass(frozen=True)
class Transition:
    time: float
    old: Mode
    new: Mode
    reason: str


class SwitchingLogic:
    """Fig. 4.4 of P4. Call :meth:`step` every onboard cycle; read :attr:`mode`."""

    def __init__(self, params: SwitchingParams | None = None) -> None:
        self.params = params or SwitchingParams()
        self.mode = Mode.NORMAL
        self.entered = 0.0                 # onboard time the current mode began
        self.landing_duration = 0.0        # s, computed when the crash landing starts
        self.cause = ''                    # what triggered the current emergency
        self.transitions: list[Transition] = []     # drained by the node

    def trigger(self, i: Inputs) -> str:
        """The emergency cause in this cycle, '' when there is none."""
        if i.command_age > self.params.command_timeout + _EPS:
            return 'command_timeout'
        if i.mocap_lost:
            return 'mocap_lost'
        return ''

    def entry_check(self, i: Inputs) -> str:
        """'' when the estimate is good enough to fly on, else what is wrong (P4 §4.3)."""
        p = self.params
        if not i.update_age < p.max_update_age:
            return f'last offboard update {i.update_age:.2f} s old (limit {p.max_update_age:g})'
        if not i.max_angle < math.radians(p.max_entry_angle_deg):
            return (f'estimated angle {math.degrees(i.max_angle):.1f} deg '
                    f'(limit {p.max_entry_angle_deg:g})')
        if not i.speed < p.max_entry_speed:
            return f'estimated speed {i.speed:.2f} m/s (limit {p.max_entry_speed:g})'
        return ''

    def step(self, i: Inputs) -> Mode:
        cause = self.trigger(i)
        p = self.params
        if self.mode is Mode.NORMAL:
            if cause and i.armed:
                bad = self.entry_check(i)
                if bad:
                    self._go(i.now, Mode.MOTORS_OFF, f'{cause}; entry check failed: {bad}')
                else:
                    self._go(i.now, Mode.EMERGENCY_HOVER, cause)
                self.cause = cause
            return self.mode
        if not cause:
            self._go(i.now, Mode.NORMAL, 'commands back' if self.cause == 'command_timeout'
                     else 'mocap back')
            self.cause = ''
            return self.mode
        elapsed = i.now - self.entered
        if self.mode is Mode.EMERGENCY_HOVER and elapsed >= p.hover_duration - _EPS:
            h = i.height - p.floor_height if math.isfinite(i.height) else 0.0
            self.landing_duration = math.sqrt(2.0 * max(h, 0.0) / p.descent_accel)
            self._go(i.now, Mode.CRASH_LANDING,
                     f'{p.hover_duration:g} s of emergency hover; descending for '
                     f'{self.landing_duration:.2f} s from {i.height:.2f} m')
            elapsed = 0.0
        if self.mode is Mode.CRASH_LANDING and elapsed >= self.landing_duration - _EPS:
            self._go(i.now, Mode.IDLE, 'crash landing complete: motors off')
        return self.mode

    def _go(self, now: float, mode: Mode, reason: str) -> None:
        self.transitions.append(Transition(now, self.mode, mode, reason))
        self.mode = mode
        self.entered = now
