"""Flight metrics of a recorded mission (pure numpy, no ROS): phases, hover and tracking errors.

Mission phases come from ``/fma/events`` statuses named ``mission/<kind>`` (hardware_id =
vehicle); each event marks the START of its phase, which lasts until the next mission event of
the same vehicle. Hover error = truth position - setpoint (zero-order hold, the setpoint is
published on change) during ``hover`` after its first ``HOVER_SETTLE`` seconds (the mission
enters ``hover`` as soon as the vehicle is within tolerance, so that second still holds the end
of the take-off transient); tracking error = truth - controller reference
(linearly interpolated, 50 Hz) during ``waypoint`` phases.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

PHASE_KINDS = ('takeoff', 'hover', 'waypoint', 'land', 'done')
HOVER_SETTLE = 1.0   # s at the start of the hover phase left out of the hover error
MISSION_SOURCE = 'mission'


@dataclass(frozen=True)
class Phase:
    kind: str
    start: float
    end: float            # inf for the last phase

    def contains(self, t: NDArray[np.float64]) -> NDArray[np.bool_]:
        return (t >= self.start) & (t < self.end)


@dataclass(frozen=True)
class ErrorStats:
    """Position error statistics over the samples of some phases (m, s)."""

    samples: int
    duration: float
    rms_3d: float
    rms_axes: tuple[float, float, float]
    max_3d: float

    @classmethod
    def empty(cls) -> ErrorStats:
        nan = math.nan
        return cls(0, 0.0, nan, (nan, nan, nan), nan)


@dataclass(frozen=True)
class VehicleMetrics:
    vehicle: str
    phases: tuple[Phase, ...]
    hover: ErrorStats
    tracking: ErrorStats
    flight_time: float | None       # first takeoff -> done (or the last truth sample)
    max_error: float                # max 3D error over hover and tracking


def phases_from_events(events: list[tuple[float, str, str]]) -> dict[str, list[Phase]]:
    """``(stamp, status name, hardware_id)`` events -> the mission phases of each vehicle."""
    starts: dict[str, list[tuple[float, str]]] = {}
    for stamp, name, vehicle in events:
        source, _, kind = name.partition('/')
        if source == MISSION_SOURCE and kind in PHASE_KINDS:
            starts.setdefault(vehicle, []).append((float(stamp), kind))
    phases = {}
    for vehicle, items in starts.items():
        items.sort(key=lambda item: item[0])
        ends = [t for t, _ in items[1:]] + [math.inf]
        phases[vehicle] = [Phase(kind, t, end) for (t, kind), end in zip(items, ends)]
    return phases


def _sorted_reference(ref_t: ArrayLike, ref_p: ArrayLike, t: ArrayLike
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                 NDArray[np.float64]]:
    """Reference times/positions sorted by time, the query times, and an all-NaN output."""
    ref_t, ref_p, t = np.asarray(ref_t, float), np.asarray(ref_p, float), np.asarray(t, float)
    order = np.argsort(ref_t, kind='stable')
    return ref_t[order], ref_p[order], t, np.full((len(t), 3), np.nan)


def hold(ref_t: ArrayLike, ref_p: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """Zero-order hold of ``ref_p`` (N x 3) at times ``t``; NaN before the first sample."""
    ref_t, ref_p, t, out = _sorted_reference(ref_t, ref_p, t)
    if len(ref_t) == 0:
        return out
    idx = np.searchsorted(ref_t, t, side='right') - 1
    ok = idx >= 0
    out[ok] = ref_p[idx[ok]]
    return out


def interpolate(ref_t: ArrayLike, ref_p: ArrayLike, t: ArrayLike) -> NDArray[np.float64]:
    """Linear interpolation of ``ref_p`` at ``t``; NaN outside the reference's time span."""
    ref_t, ref_p, t, out = _sorted_reference(ref_t, ref_p, t)
    if len(ref_t) == 0:
        return out
    inside = (t >= ref_t[0]) & (t <= ref_t[-1])
    for axis in range(3):
        out[inside, axis] = np.interp(t[inside], ref_t, ref_p[:, axis])
    return out
    order = np.argsort(ref_t, kind='stable')
    ref_t, ref_p = ref_t[order], ref_p[order]
    inside = (t >= ref_t[0]) & (t <= ref_t[-1])
    for axis in range(3):
        out[inside, axis] = np.interp(t[inside], ref_t, ref_p[:, axis])
    return out


def error_stats(t: ArrayLike, error: ArrayLike, mask: ArrayLike) -> ErrorStats:
    """RMS (3D and per axis) and max of ``error`` (N x 3) where ``mask`` and finite."""
    t, error, mask = np.asarray(t, float), np.asarray(error, float), np.asarray(mask, bool)
    mask = mask & np.all(np.isfinite(error), axis=1)
    if not np.any(mask):
        return ErrorStats.empty()
    e = error[mask]
    norms = np.linalg.norm(e, axis=1)
    tm = t[mask]
    return ErrorStats(samples=int(mask.sum()), duration=float(tm[-1] - tm[0]),
                      rms_3d=float(np.sqrt(np.mean(norms ** 2))),
                      rms_axes=tuple(float(v) for v in np.sqrt(np.mean(e ** 2, axis=0))),
                      max_3d=float(norms.max()))


def phase_mask(t: NDArray[np.float64], phases: list[Phase], kind: str,
               skip: float = 0.0) -> NDArray[np.bool_]:
    """Samples inside every phase of ``kind``, leaving out the first ``skip`` seconds of each."""
    mask = np.zeros(len(t), dtype=bool)
    for p in phases:
        if p.kind == kind:
            mask |= p.contains(t) & (t >= p.start + skip)
    return mask


def flight_time(phases: list[Phase], last_sample: float | None) -> float | None:
    takeoff = next((p.start for p in phases if p.kind == 'takeoff'), None)
    if takeoff is None:
        return None
    done = next((p.start for p in phases if p.kind == 'done' and p.start >= takeoff), None)
    end = done if done is not None else last_sample
    return None if end is None else max(0.0, end - takeoff)


def vehicle_metrics(vehicle: str, truth_t: ArrayLike, truth_p: ArrayLike,
                    setpoint_t: ArrayLike, setpoint_p: ArrayLike,
                    reference_t: ArrayLike, reference_p: ArrayLike,
                    phases: list[Phase]) -> VehicleMetrics:
    """All metrics of one vehicle from its truth, setpoint and reference series."""
    truth_t = np.asarray(truth_t, float)
    truth_p = np.asarray(truth_p, float).reshape(-1, 3)
    hover = error_stats(truth_t, truth_p - hold(setpoint_t, np.reshape(setpoint_p, (-1, 3)),
                                                truth_t),
                        phase_mask(truth_t, phases, 'hover', skip=HOVER_SETTLE))
    tracking = error_stats(truth_t, truth_p - interpolate(reference_t,
                                                          np.reshape(reference_p, (-1, 3)),
                                                          truth_t),
                           phase_mask(truth_t, phases, 'waypoint'))
    maxima = [s.max_3d for s in (hover, tracking) if s.samples]
    last = float(truth_t.max()) if len(truth_t) else None
    return VehicleMetrics(vehicle, tuple(phases), hover, tracking, flight_time(phases, last),
                          max(maxima) if maxima else math.nan)
