"""Fault windows: a fault that its owner switches on and off itself at exact sim times.

A window is one string of a node's ``*_windows`` parameter::

    '<target>@<start>..<end>'            e.g. 'cf1@12.5..13.5', '*@20..21'
    '<target>@<start>..<end>=<value>'    e.g. 'cf2@12.5..13.5=0.3'  (a loss probability)

``target`` is a body / vehicle (``cf1``), ``*`` for every one, or for the arena's propeller
windows ``<vehicle>:<propeller>``. Times are sim seconds, kept as integer nanoseconds like the
stamps they are compared with; the window covers ``start <= t < end``, so a window of 1.000 s
covers exactly 200 frames of a 200 Hz stream (P4 §2.3 mocap). ``end`` may be ``inf`` (until
the list is changed). The owner decides per frame / slot / step (:meth:`FaultSchedule.covers`,
:meth:`FaultSchedule.value`) against its own sim clock, so the window does not depend on when
the client's request arrives, on the machine's load or on lockstep versus real time.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Iterable

from fma_msgs_py.records import ArenaEvent

ALL = '*'
OPEN_END_NS = 2 ** 63 - 1           # 'inf': until the list changes
_ENTRY = re.compile(r'^(?P<target>[^@\s]+)@(?P<start>[^=]+?)\.\.(?P<end>[^=]+?)'
                    r'(?:=(?P<value>.+))?$')


class WindowError(ValueError):
    """A window entry that cannot be used; the message names the entry and the problem."""


@dataclass(frozen=True)
class FaultWindow:
    """One fault window of ``target`` from ``start_ns`` (inclusive) to ``end_ns`` (exclusive)."""

    target: str
    start_ns: int
    end_ns: int
    value: float | None = None

    @property
    def start(self) -> float:
        return self.start_ns * 1e-9

    @property
    def end(self) -> float:
        return math.inf if self.end_ns == OPEN_END_NS else self.end_ns * 1e-9

    def covers(self, t_ns: int) -> bool:
        return self.start_ns <= t_ns < self.end_ns

    def hits(self, target: str) -> bool:
        return self.target == ALL or self.target == target

    def text(self) -> str:
        """The entry this window is parsed from (:func:`parse_window` inverts it)."""
        end = 'inf' if self.end_ns == OPEN_END_NS else _seconds_text(self.end_ns)
        value = '' if self.value is None else f'={self.value:g}'
        return f'{self.target}@{_seconds_text(self.start_ns)}..{end}{value}'


def _seconds_text(ns: int) -> str:
    return f'{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}'.rstrip('0').rstrip('.')


def to_ns(t: float) -> int:
    """Sim seconds -> integer nanoseconds (the resolution of a ROS stamp)."""
    return int(round(t * 1e9))


def _time(text: str, entry: str, what: str, open_end: bool = False) -> int:
    try:
        t = float(text)
    except ValueError:
        raise WindowError(f'window {entry!r}: {what} {text!r} is not a number of seconds') \
            from None
    if open_end and t == math.inf:
        return OPEN_END_NS
    if not math.isfinite(t):
        raise WindowError(f'window {entry!r}: {what} must be a finite number of sim seconds'
                          f'{" (or inf)" if open_end else ""}, got {text}')
    if t < 0:
        raise WindowError(f'window {entry!r}: {what} must be >= 0 s, got {text}')
    return to_ns(t)


def parse_window(entry: str, known: Iterable[str], valued: bool = False) -> FaultWindow:
    """One entry -> :class:`FaultWindow`; :class:`WindowError` for a bad format, an unknown
    target, a NaN / negative / infinite start, an end before the start, or a value that is
    missing (``valued``: a probability in [0, 1]) or not wanted."""
    known = list(known)
    m = _ENTRY.match(entry.strip())
    if not m:
        example = 'cf1@12.0..13.0=0.5' if valued else 'cf1@12.0..13.0'
        raise WindowError(f'window {entry[:80]!r}: expected <target>@<start>..<end>'
                          f'{"=<probability>" if valued else ""}, e.g. {example}')
    target = m.group('target')
    if target != ALL and target not in known:
        raise WindowError(f'window {entry!r}: unknown {target!r} (known: '
                          f'{", ".join([ALL, *known])})')
    start = _time(m.group('start'), entry, 'start')
    end = _time(m.group('end'), entry, 'end', open_end=True)
    if end < start:
        raise WindowError(f'window {entry!r}: ends before it starts')
    value = None
    if m.group('value') is not None:
        if not valued:
            raise WindowError(f'window {entry!r}: this fault takes no =<value>')
        try:
            value = float(m.group('value'))
        except ValueError:
            raise WindowError(f'window {entry!r}: {m.group("value")!r} is not a number') from None
        if not (math.isfinite(value) and 0.0 <= value <= 1.0):
            raise WindowError(f'window {entry!r}: the probability must be in [0, 1]')
    elif valued:
        raise WindowError(f'window {entry!r}: give the probability as =<p>, e.g. '
                          f'{entry.strip()}=0.5')
    return FaultWindow(target, start, end, value)


class FaultSchedule:
    """The windows of one ``*_windows`` parameter and the per-frame decisions they make."""

    def __init__(self, windows: Iterable[FaultWindow] = ()) -> None:
        self.windows = tuple(windows)
        self._active: set[FaultWindow] = set()

    @classmethod
    def parse(cls, entries: Iterable[str], known: Iterable[str], valued: bool = False,
              what: str = 'windows') -> 'FaultSchedule':
        """``['']`` or ``[]`` = no windows (as the other string-list parameters)."""
        known = list(known)
        try:
            return cls(parse_window(e, known, valued) for e in entries if e)
        except WindowError as exc:
            raise WindowError(f'{what}: {exc}') from None

    def __bool__(self) -> bool:
        return bool(self.windows)

    @property
    def watching(self) -> bool:
        """Windows to decide on or to announce the end of (cheap: for a node's hot loop)."""
        return bool(self.windows or self._active)

    def covers(self, target: str, t: float) -> bool:
        """Is ``target`` inside a window at sim time ``t``?"""
        t_ns = to_ns(t)
        return any(w.covers(t_ns) and w.hits(target) for w in self.windows)

    def value(self, target: str, t: float) -> float | None:
        """The largest value of the windows covering ``target`` at ``t``; None outside."""
        t_ns = to_ns(t)
        values = [w.value for w in self.windows if w.covers(t_ns) and w.hits(target)
                  and w.value is not None]
        return max(values) if values else None

    def active(self, t: float) -> list[FaultWindow]:
        t_ns = to_ns(t)
        return [w for w in self.windows if w.covers(t_ns)]

    def changes(self, t: float) -> list[tuple[FaultWindow, bool]]:
        """Windows that started (True) or ended (False) since the last call, for the owner's
        announcements; a window that started and ended between two calls is not reported."""
        now = set(self.active(t))
        out = [(w, True) for w in self.windows if w in now and w not in self._active]
        out += [(w, False) for w in sorted(self._active, key=lambda w: (w.start_ns, w.text()))
                if w not in now]
        self._active = now
        return out

    def replacing(self, old: 'FaultSchedule') -> 'FaultSchedule':
        """This schedule taking over from ``old`` (a new parameter value): a window active in
        both is not announced again, one removed while active is announced as ended."""
        self._active = set(old._active)
        return self

    def texts(self) -> list[str]:
        return [w.text() for w in self.windows]


def add_windows(current: Iterable[str], new: Iterable[FaultWindow], now: float) -> list[str]:
    """The parameter value with ``new`` appended and the windows ended before ``now`` dropped
    (what a client sends to schedule more windows); entries it cannot parse are kept as they
    are for the owner to judge."""
    keep = []
    for entry in current or []:
        if not entry:
            continue
        m = _ENTRY.match(entry.strip())
        try:
            ended = m is not None and float(m.group('end')) < now
        except ValueError:
            ended = False
        if not ended:
            keep.append(entry)
    return keep + [w.text() for w in new]


def window_events(source: str, parameter: str, schedule: FaultSchedule, now: float
                  ) -> list[ArenaEvent]:
    """The owner's announcements of the windows of ``parameter`` that started or ended by
    ``now``: kind ``<parameter>`` without its ``s`` (``outage_windows`` -> ``outage_window``),
    stamped at the window's own start or end (the sim time the decision changed),
    ``noticed_at`` = ``now``."""
    out = []
    for w, started in schedule.changes(now):
        edge = w.start if started else w.end
        phase = 'start' if started else 'end'
        values = {'phase': phase, 'window': w.text(), 'from': f'{w.start:.9g}',
                  'until': f'{w.end:.9g}', 'noticed_at': f'{now:.9g}'}
        if w.value is not None:
            values['value'] = f'{w.value:g}'
        out.append(ArenaEvent(stamp=edge if math.isfinite(edge) else now, source=source,
                              kind=parameter.removesuffix('s'),
                              body='' if w.target == ALL else w.target,
                              level=1 if started else 0,
                              message=f'{source} {parameter}: {w.text()} {phase}',
                              values=values))
    return out
