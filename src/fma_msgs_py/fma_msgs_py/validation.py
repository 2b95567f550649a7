"""Plausibility of message values: finite and inside documented physical ranges (no rclpy).

Every decoding conversion of :mod:`fma_msgs_py.conversions` checks the fields it returns
against :data:`LIMITS` and raises :class:`ValueError` (``MessageError`` there) naming the field,
the value and the range, so a finite but absurd value (x = 1e308, thrust = 3.4e38) is refused
at the boundary like a NaN instead of reaching a controller or a filter. The ranges are
generous physical bounds, not flight limits (those are the controller's safety envelope):

========================  =================================================================
field                     range
========================  =================================================================
position                  the 10 x 10 x 10 m arena (x, y in [-5, 5], z in [0, 10]) plus
                          ``position_margin`` = 2 m on every side
velocity                  |v| <= 30 m/s per axis (a thrown ball, a falling vehicle)
angular velocity / rates  |w| <= 100 rad/s per axis (a spinning relaxed-hover vehicle: ~20)
acceleration (IMU)        |a| <= 200 m/s^2 per axis (a 16 g accelerometer, with headroom)
collective thrust         [0, 100] m/s^2 mass-normalised (a hummingbird: c_max ~ 25)
stamp                     [0, 2^31) s (sim or wall time; ROS stamps have int32 seconds);
                          against the node's clock see :func:`check_stamp`
                          (future <= ``max_future``, age <= ``max_age``)
time from start           [0, 3600] s (a trajectory point, an interception target)
yaw                       |yaw| <= 1000 rad
========================  =================================================================

A node that knows its world (``world_file``) may build :class:`Limits` for that arena with
:meth:`Limits.for_arena`. Nodes count refusals and report the counts on /diagnostics
(:class:`RefusalCounter`).
"""
from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, replace
from typing import Iterable, Sequence


@dataclass(frozen=True)
class Limits:
    """Plausible ranges of message fields (SI units; see the module table)."""

    arena_size: tuple[float, float, float] = (10.0, 10.0, 10.0)   # x, y centred; z from 0
    position_margin: float = 2.0
    max_speed: float = 30.0
    max_angular_rate: float = 100.0
    max_acceleration: float = 200.0
    max_thrust: float = 100.0
    max_stamp: float = 2.0 ** 31
    max_time_from_start: float = 3600.0
    max_yaw: float = 1000.0

    @classmethod
    def for_arena(cls, size: Sequence[float], margin: float = 2.0) -> 'Limits':
        return replace(cls(), arena_size=tuple(float(s) for s in size), position_margin=margin)

    @property
    def position_low(self) -> tuple[float, float, float]:
        sx, sy, _ = self.arena_size
        m = self.position_margin
        return (-sx / 2 - m, -sy / 2 - m, -m)

    @property
    def position_high(self) -> tuple[float, float, float]:
        sx, sy, sz = self.arena_size
        m = self.position_margin
        return (sx / 2 + m, sy / 2 + m, sz + m)


LIMITS = Limits()


def _fmt(values: Iterable[float]) -> str:
    return '[' + ', '.join(f'{v:.6g}' for v in values) + ']'


def check_finite(name: str, values: Sequence[float]) -> None:
    """Raise ValueError when any value is NaN or infinite."""
    for v in values:
        if not math.isfinite(v):
            raise ValueError(f'{name} has a non-finite value: {_fmt(values)}')


def check_bound(name: str, values: Sequence[float], bound: float, unit: str) -> None:
    """Finite and ``|v| <= bound`` for every component."""
    check_finite(name, values)
    for v in values:
        if abs(v) > bound:
            raise ValueError(f'{name} {_fmt(values)} is out of range (|{name}| <= {bound:g} '
                             f'{unit})')


def check_range(name: str, value: float, low: float, high: float, unit: str) -> None:
    check_finite(name, (value,))
    if not low <= value <= high:
        raise ValueError(f'{name} {value:.6g} is out of range [{low:g}, {high:g}] {unit}')


def check_position(name: str, p: Sequence[float], limits: Limits = LIMITS) -> None:
    """Finite and inside the arena box plus the margin."""
    check_finite(name, p)
    lo, hi = limits.position_low, limits.position_high
    if any(not lo[i] <= p[i] <= hi[i] for i in range(3)):
        raise ValueError(f'{name} {_fmt(p)} is outside the arena (+{limits.position_margin:g} m '
                         f'margin): x in [{lo[0]:g}, {hi[0]:g}], y in [{lo[1]:g}, {hi[1]:g}], '
                         f'z in [{lo[2]:g}, {hi[2]:g}] m')


def check_velocity(name: str, v: Sequence[float], limits: Limits = LIMITS) -> None:
    check_bound(name, v, limits.max_speed, 'm/s')


def check_rates(name: str, w: Sequence[float], limits: Limits = LIMITS) -> None:
    check_bound(name, w, limits.max_angular_rate, 'rad/s')


def check_acceleration(name: str, a: Sequence[float], limits: Limits = LIMITS) -> None:
    check_bound(name, a, limits.max_acceleration, 'm/s^2')


def check_thrust(name: str, c: float, limits: Limits = LIMITS) -> None:
    check_range(name, c, 0.0, limits.max_thrust, 'm/s^2')


def check_stamp_value(name: str, t: float, limits: Limits = LIMITS) -> None:
    check_range(name, t, 0.0, limits.max_stamp, 's')


def check_yaw(name: str, yaw: float, limits: Limits = LIMITS) -> None:
    check_range(name, yaw, -limits.max_yaw, limits.max_yaw, 'rad')


def check_stamp(stamp: float, now: float, max_future: float, max_age: float) -> str:
    """'' when ``stamp`` is within ``[now - max_age, now + max_future]``, else the reason.

    ``now`` is the receiving node's clock (sim time). A stamp from the future would make a
    filter refuse every genuine measurement after it as "older than the last one"; one from
    too far in the past describes a state that no longer exists.
    """
    if not math.isfinite(stamp):
        return f'stamp {stamp} is not finite'
    if stamp > now + max_future:
        return (f'stamp {stamp:.4f} s is {stamp - now:.3g} s in the future of the clock '
                f'({now:.4f} s; at most {max_future:g} s allowed)')
    if stamp < now - max_age:
        return (f'stamp {stamp:.4f} s is {now - stamp:.3g} s old (clock {now:.4f} s; at most '
                f'{max_age:g} s allowed)')
    return ''


class RefusalCounter:
    """Refused messages per input, for a node's /diagnostics (``refused_<input>`` values)."""

    def __init__(self) -> None:
        self.counts: Counter[str] = Counter()

    def refuse(self, source: str) -> int:
        self.counts[source] += 1
        return self.counts[source]

    @property
    def total(self) -> int:
        return sum(self.counts.values())

    def values(self) -> dict[str, int]:
        return {f'refused_{k}': v for k, v in sorted(self.counts.items())}


class StampSequence:
    """Increasing stamps of one input that heal from any single bad stamp.

    :meth:`check` returns '' for a stamp after the last accepted one by at most ``max_jump``
    seconds, else the reason it is refused: not after the last one (a duplicate, out of order,
    or everything after a stamp from the future), or a jump of more than ``max_jump`` (a stamp
    from the future, a clock restart). Refused stamps are watched: once they form a sequence of
    their own (each within ``max_jump`` of the one before) spanning ``heal_after`` seconds, the
    input has evidently moved to that time base; the sequence restarts there, :attr:`restarted`
    is set (the consumer re-anchors or restarts its filter) and the stamp is accepted. So one
    bad stamp costs at most ``heal_after`` of refused data, never the input for good.
    """

    def __init__(self, max_jump: float, heal_after: float) -> None:
        if not (max_jump > 0 and heal_after >= 0):
            raise ValueError('StampSequence needs max_jump > 0 and heal_after >= 0')
        self.max_jump = max_jump
        self.heal_after = heal_after
        self.last: float | None = None
        self.restarted = False
        self.restarts = 0
        self._first_refused: float | None = None
        self._last_refused: float | None = None

    def check(self, stamp: float) -> str:
        self.restarted = False
        if not math.isfinite(stamp):
            return f'stamp {stamp} is not finite'
        last = self.last
        if last is None or 0.0 < stamp - last <= self.max_jump:
            self.last = stamp
            self._first_refused = self._last_refused = None
            return ''
        if self._heals(stamp):
            self.last = stamp
            self.restarted = True
            self.restarts += 1
            self._first_refused = self._last_refused = None
            return ''
        if stamp <= last:
            return (f'stamp {stamp:.4f} s is not after the last accepted one ({last:.4f} s)')
        return (f'stamp {stamp:.4f} s jumps {stamp - last:.4g} s past the last accepted one '
                f'({last:.4f} s; at most {self.max_jump:g} s)')

    def _heals(self, stamp: float) -> bool:
        prev = self._last_refused
        if prev is None or not 0.0 < stamp - prev <= self.max_jump:
            self._first_refused = self._last_refused = stamp
            return self.heal_after == 0.0
        self._last_refused = stamp
        return stamp - self._first_refused >= self.heal_after
