"""Scenario metrics of a fleet: closest approach of every pair, and one summary per vehicle.

``min_separation`` and ``fleet`` have the scenario-metric signature ``f(bag, **options) ->
dict`` (see :mod:`fma_sim.cli.scenario_metrics`); the pure functions below them take arrays.
Times are sim seconds; positions come from ``/<v>/truth/odom`` (the arena publishes every
vehicle's truth at the same physics steps, so the stamps line up).
"""
from __future__ import annotations

import math
from itertools import combinations
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.conversions import msg_to_events


def pair_separations(times: dict[str, NDArray[np.float64]],
                     positions: dict[str, NDArray[np.float64]]) -> dict[tuple[str, str], dict]:
    """Per pair: the smallest centre distance, when, and where both were.

    The second vehicle's track is interpolated at the first one's stamps (inside its span).
    """
    out = {}
    for a, b in combinations(sorted(times), 2):
        ta, pa, tb, pb = times[a], positions[a], times[b], positions[b]
        if ta.size == 0 or tb.size < 2:
            continue
        inside = (ta >= tb[0]) & (ta <= tb[-1])
        if not inside.any():
            continue
        t = ta[inside]
        pb_at = np.column_stack([np.interp(t, tb, pb[:, k]) for k in range(3)])
        d = np.linalg.norm(pa[inside] - pb_at, axis=1)
        i = int(np.argmin(d))
        out[(a, b)] = {'min_m': float(d[i]), 'at_s': float(t[i]),
                       'positions': [[round(float(x), 3) for x in pa[inside][i]],
                                     [round(float(x), 3) for x in pb_at[i]]],
                       'below': d}
    return out


def _stamp(msg: Any) -> float:
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def _track(bag: Any, topic: str, start: float, end: float
           ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    items = bag.messages(topic)
    t = np.array([_stamp(m) for _, m in items])
    p = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                  for _, m in items]).reshape(-1, 3)
    mask = (t >= start) & (t <= end)
    return t[mask], p[mask]


def _vehicles_in(bag: Any) -> list[str]:
    """Bodies with a truth track and a vehicle topic (balls have only the truth)."""
    from fma_sim.bag.reader import bag_info
    names = set(bag_info(bag.path).topics)
    return sorted(t.split('/')[1] for t in names
                  if t.endswith('/truth/odom') and t.count('/') == 3
                  and any(x.format(t.split('/')[1]) in names for x in (
                      '/{}/rotors', '/{}/cmd', '/{}/controller/reference', '/mocap/{}/pose')))


def min_separation(bag: Any, vehicles: list[str] | None = None, start: float = 0.0,
                   end: float = math.inf, threshold: float = 0.5, **_: Any) -> dict:
    """Closest approach of the vehicles (centre distance), per pair and overall; the time
    each pair spent closer than ``threshold`` m; the ``arena/collision`` events."""
    vehicles = vehicles or _vehicles_in(bag)
    times, positions = {}, {}
    for v in vehicles:
        times[v], positions[v] = _track(bag, f'/{v}/truth/odom', start, end)
    pairs = pair_separations(times, positions)
    if not pairs:
        return {'error': f'no overlapping truth of two vehicles among {", ".join(vehicles)}'}
    result: dict[str, Any] = {'vehicles': vehicles, 'threshold_m': threshold, 'pairs': {}}
    for (a, b), r in pairs.items():
        dt = np.diff(times[a][(times[a] >= times[b][0]) & (times[a] <= times[b][-1])])
        below = r.pop('below') < threshold
        closer = float(np.sum(dt[below[1:]])) if dt.size else 0.0
        result['pairs'][f'{a}-{b}'] = {**r, 'below_threshold_s': round(closer, 4)}
    worst = min(result['pairs'].items(), key=lambda kv: kv[1]['min_m'])
    result.update(min_m=worst[1]['min_m'], closest_pair=worst[0], at_s=worst[1]['at_s'])
    result['collisions'] = [
        {'t': round(e.stamp, 4), 'vehicles': e.body, 'relative_speed': e.values.get(
            'relative_speed'), 'normal_speed': e.values.get('normal_speed')}
        for _, msg in bag.messages('/fma/events') for e in msg_to_events(msg)
        if e.source == 'arena' and e.kind == 'collision' and start <= e.stamp <= end]
    return result


def tracking(t: NDArray[np.float64], p: NDArray[np.float64], ref_t: NDArray[np.float64],
             ref_p: NDArray[np.float64]) -> dict:
    """RMS / max distance of a track from a reference interpolated at its stamps."""
    inside = (t >= ref_t[0]) & (t <= ref_t[-1]) if ref_t.size >= 2 else np.zeros(t.size, bool)
    if not inside.any():
        return {'error': 'no reference over the track'}
    ref = np.column_stack([np.interp(t[inside], ref_t, ref_p[:, k]) for k in range(3)])
    err = np.linalg.norm(p[inside] - ref, axis=1)
    return {'rms_m': float(np.sqrt(np.mean(err ** 2))), 'max_m': float(err.max()),
            'samples': int(inside.sum())}


def fleet(bag: Any, vehicles: list[str] | None = None, start: float = 0.0,
          end: float = math.inf, **_: Any) -> dict:
    """Per vehicle: tracking error against its controller's reference, heights, where it
    ended, the events about it (failsafes, faults, collisions) in order."""
    vehicles = vehicles or _vehicles_in(bag)
    events = [e for _, msg in bag.messages('/fma/events') for e in msg_to_events(msg)
              if start <= e.stamp <= end]
    out = {}
    for v in vehicles:
        t, p = _track(bag, f'/{v}/truth/odom', start, end)
        if t.size == 0:
            out[v] = {'error': f'no truth of {v} in [{start:g}, {end:g}] s'}
            continue
        rt, rp = _track(bag, f'/{v}/controller/reference', start, end)
        mine = [e for e in events if v in e.body.split(',') and e.source != 'mission'
                and not (e.source == 'controller' and e.kind == 'mode')]
        out[v] = {'tracking': tracking(t, p, rt, rp) if rt.size else {'error': 'no reference'},
                  'height_m': {'min': float(p[:, 2].min()), 'max': float(p[:, 2].max())},
                  'final_position': [round(float(x), 3) for x in p[-1]],
                  'events': [{'t': round(e.stamp, 3), 'name': f'{e.source}/{e.kind}',
                              **({'phase': e.values['phase']} if 'phase' in e.values else {})}
                             for e in mine]}
    return {'vehicles': out}


def tracking_error(bag: Any, vehicle: str, start: float = 0.0, end: float = math.inf,
                   **_: Any) -> dict:
    """RMS / max distance of the true position from the controller's reference (the shaped
    setpoint or trajectory it was tracking) over ``[start, end]``."""
    t, p = _track(bag, f'/{vehicle}/truth/odom', start, end)
    rt, rp = _track(bag, f'/{vehicle}/controller/reference', start, end)
    if t.size == 0 or rt.size < 2:
        return {'error': f'no truth or controller reference of {vehicle} in [{start:g}, {end:g}] s'}
    return tracking(t, p, rt, rp)


def _speeds(bag: Any, vehicle: str) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    items = bag.messages(f'/{vehicle}/truth/odom')
    t = np.array([_stamp(m) for _, m in items])
    v = np.array([[m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z]
                  for _, m in items]).reshape(-1, 3)
    return t, np.linalg.norm(v, axis=1)


def failsafe_outcome(bag: Any, vehicle: str, fault_at: float, kind: str = 'blind_hover',
                     end: float = math.inf, settle_band: float = 0.3, floor_height: float = 0.1,
                     **_: Any) -> dict:
    """What a vehicle did after its fault at ``fault_at`` (sim s), as its failsafe promises.

    ``blind_hover`` (P4): when the watchdog switched (emergency hover, crash landing, motors
    off, s after the fault), the hover's length, its horizontal drift and mean speed, the
    touchdown (time, speed, distance from where the fault hit). ``relaxed_hover`` (P3): when
    it engaged, the height lost, when it settled within ``settle_band`` of the position at the
    fault for good, the RMS distance from that position over the last 5 s.
    """
    t, p = _track(bag, f'/{vehicle}/truth/odom', 0.0, end)
    after = t >= fault_at
    if not after.any():
        return {'error': f'no truth of {vehicle} after {fault_at:g} s'}
    i0 = int(np.argmax(after))
    p0 = p[i0]
    times = {}
    for _, msg in bag.messages('/fma/events'):
        for e in msg_to_events(msg):
            if e.source == kind and e.body == vehicle and e.stamp >= fault_at - 0.05:
                times.setdefault(e.kind, round(e.stamp - fault_at, 4))
    out: dict[str, Any] = {'vehicle': vehicle, 'kind': kind, 'fault_at_s': fault_at,
                           'position_at_fault': [round(float(x), 3) for x in p0],
                           'transitions_s': times,
                           'min_height_m': round(float(p[after, 2].min()), 3),
                           'height_lost_m': round(float(p0[2] - p[after, 2].min()), 3)}
    horizontal = np.linalg.norm(p[:, :2] - p0[:2], axis=1)
    if kind == 'blind_hover':
        ts, speed = _speeds(bag, vehicle)
        start, stop = times.get('emergency_hover'), times.get('crash_landing')
        if start is not None and stop is not None:
            hover = (t >= fault_at + start) & (t <= fault_at + stop)
            out['emergency_hover_s'] = round(stop - start, 3)
            out['hover_drift_m'] = round(float(horizontal[hover].max()), 3)
            out['hover_mean_speed_mps'] = round(float(np.mean(
                np.interp(t[hover], ts, speed))), 4)
        down = np.nonzero(after & (p[:, 2] < floor_height))[0]
        if down.size:
            k = int(down[0])
            out['touchdown'] = {'after_s': round(float(t[k] - fault_at), 3),
                                'speed_mps': round(float(np.interp(t[k], ts, speed)), 3),
                                'distance_m': round(float(horizontal[k]), 3)}
        else:
            out['touchdown'] = None
        return out
    err = np.linalg.norm(p - p0, axis=1)
    outside = np.nonzero(after & (err > settle_band))[0]
    out['settled_after_s'] = round(float(t[outside[-1]] - fault_at), 3) if outside.size else 0.0
    if outside.size and outside[-1] == len(t) - 1:
        out['settled_after_s'] = None
    last = after & (t >= t[-1] - 5.0)
    out['rms_last_5s_m'] = round(float(np.sqrt(np.mean(err[last] ** 2))), 4)
    return out
