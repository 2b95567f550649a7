"""Metric functions of scenarios: ``f(bag, **options) -> dict`` (JSON-ready), pluggable.

A scenario names a metric by its registered name. The registry is the entry-point group
``fma.scenario_metrics`` (:data:`ENTRY_POINT_GROUP`): every installed package declares its
metrics in its ``setup.py``, so other packages bring their own (e.g. a catch success rate)
without touching this module. A scenario file never names a module path: a file is data, and
resolving an arbitrary ``module:function`` would run code the file chose. ``bag`` is a
:class:`BagData`: decoded messages per topic, read once and shared by all metrics. Times are
sim seconds.
"""
from __future__ import annotations

from importlib.metadata import entry_points
from pathlib import Path
from typing import Any, Callable

import numpy as np

from fma_msgs_py.conversions import msg_to_events
from fma_sim.bag.reader import read_messages


class BagData:
    """Lazily decoded topics of one bag (``series(topic)`` caches)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._cache: dict[str, list[tuple[int, Any]]] = {}

    def messages(self, topic: str) -> list[tuple[int, Any]]:
        if topic not in self._cache:
            self._cache[topic] = read_messages(self.path, [topic]).get(topic, [])
        return self._cache[topic]


def _stamp(msg: Any) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _truth(bag: BagData, vehicle: str) -> tuple[np.ndarray, np.ndarray]:
    items = bag.messages(f'/{vehicle}/truth/odom')
    t = np.array([_stamp(m) for _, m in items])
    p = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                  for _, m in items]).reshape(-1, 3)
    return t, p


def hover_error(bag: BagData, vehicle: str, position: list[float] | None = None,
                start: float = 0.0, end: float = float('inf'), **_: Any) -> dict:
    """RMS / max distance of the true position from ``position`` (default: the last
    setpoint before ``start``) over ``[start, end]`` sim seconds."""
    t, p = _truth(bag, vehicle)
    if position is None:
        sp = [(_stamp(m) or ns * 1e-9, m) for ns, m in bag.messages(f'/{vehicle}/setpoint')]
        before = [m for ts, m in sp if ts <= start] or [m for _, m in sp]
        if not before:
            return {'error': f'no setpoint of {vehicle} in the bag and no position given'}
        q = before[-1].pose.position
        position = [q.x, q.y, q.z]
    mask = (t >= start) & (t <= end)
    if not mask.any():
        return {'error': f'no truth samples of {vehicle} in [{start:g}, {end:g}] s'}
    err = np.linalg.norm(p[mask] - np.asarray(position, float), axis=1)
    return {'rms_m': float(np.sqrt(np.mean(err ** 2))), 'max_m': float(err.max()),
            'samples': int(mask.sum()), 'position': [float(x) for x in position],
            'window_s': [float(t[mask][0]), float(t[mask][-1])]}


def mocap_gaps(bag: BagData, vehicle: str, min_gap: float = 0.02, **_: Any) -> dict:
    """Gaps longer than ``min_gap`` s between consecutive mocap capture stamps."""
    t = np.array([_stamp(m) for _, m in bag.messages(f'/mocap/{vehicle}/pose')])
    if t.size < 2:
        return {'gaps': [], 'frames': int(t.size)}
    dt = np.diff(t)
    idx = np.nonzero(dt > min_gap)[0]
    return {'frames': int(t.size), 'median_period_s': float(np.median(dt)),
            'gaps': [{'after_s': float(t[i]), 'length_s': float(dt[i])} for i in idx]}


def events(bag: BagData, prefix: str = '', **_: Any) -> dict:
    """The /fma/events whose ``source/kind`` starts with ``prefix``, in order."""
    out = []
    for _, msg in bag.messages('/fma/events'):
        for e in msg_to_events(msg):
            name = f'{e.source}/{e.kind}'
            if name.startswith(prefix):
                out.append({'t': round(e.stamp, 4), 'name': name, 'body': e.body,
                            'phase': e.values.get('phase', '')})
    return {'events': out}


def max_position_error(bag: BagData, vehicle: str, start: float = 0.0,
                       end: float = float('inf'), **_: Any) -> dict:
    """Largest distance between the estimate and the truth over a window (estimator drift)."""
    t, p = _truth(bag, vehicle)
    est = bag.messages(f'/{vehicle}/estimate/odom')
    if not est or t.size == 0:
        return {'error': f'no estimate or truth of {vehicle}'}
    te = np.array([_stamp(m) for _, m in est])
    pe = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                   for _, m in est])
    mask = (te >= start) & (te <= end) & (te >= t[0]) & (te <= t[-1])
    if not mask.any():
        return {'error': f'no estimate of {vehicle} in [{start:g}, {end:g}] s'}
    truth_at = np.column_stack([np.interp(te[mask], t, p[:, k]) for k in range(3)])
    err = np.linalg.norm(pe[mask] - truth_at, axis=1)
    return {'max_m': float(err.max()), 'rms_m': float(np.sqrt(np.mean(err ** 2))),
            'samples': int(mask.sum())}


ENTRY_POINT_GROUP = 'fma.scenario_metrics'


def registered() -> list[str]:
    """Names of the metrics installed packages declare, sorted."""
    return sorted({ep.name for ep in entry_points(group=ENTRY_POINT_GROUP)})


def resolve(name: object) -> Callable[..., dict]:
    """The registered metric ``name``; raises ValueError when it is not registered."""
    if not isinstance(name, str) or not name:
        raise ValueError(f'metric name must be a non-empty string, got {name!r}')
    found = [ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name == name]
    if not found:
        raise ValueError(f'unknown metric {name!r} (registered: {", ".join(registered())}; '
                         f'a package adds one under the entry-point group {ENTRY_POINT_GROUP!r})')
    try:
        func = found[0].load()
    except Exception as exc:         # a broken installed package, reported as one line
        raise ValueError(f'metric {name!r} ({found[0].value}) cannot be loaded: '
                         f'{type(exc).__name__}: {exc}') from None
    if not callable(func):
        raise ValueError(f'metric {name!r} ({found[0].value}) is not a function')
    return func


def compute(bag: Path, specs: list[dict]) -> list[dict]:
    """Every metric of a scenario: ``{'metric', 'options', 'result'}``; errors are results."""
    data = BagData(bag)
    out = []
    for spec in specs:
        options = {k: v for k, v in spec.items() if k != 'metric'}
        kwargs = {('start' if k == 'from' else 'end' if k == 'to' else k): v
                  for k, v in options.items()}
        try:
            result = resolve(spec['metric'])(data, **kwargs)
        except Exception as exc:          # a metric's failure is reported, not fatal
            result = {'error': f'{type(exc).__name__}: {exc}'}
        out.append({'metric': spec['metric'], 'options': options, 'result': result})
    return out
