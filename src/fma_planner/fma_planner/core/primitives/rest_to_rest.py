"""A-priori guarantees for rest-to-rest primitives (P1 §6.1).

A primitive from rest to rest over a distance ``d`` (any direction) stays on the straight
segment between its end points (1.53)-(1.55), peaks in speed at T/2 with ``15 d / (8 T)``
(1.56), and is input feasible for every end time ``T >= max(T_fmin, T_fmax, T_wmax)`` (1.52)::

    T_fmin = sqrt(10 d / (sqrt(3) (|g| - f_min)))      (1.47)
    T_fmax = sqrt(10 d / (sqrt(3) (f_max - |g|)))      (1.48)
    T_wmax = cbrt(60 d / (w_max f_min))                 (1.51), needs f_min > 0

(worst case: motion along gravity, peak jerk at minimum thrust). The guarantee holds for any
distance up to ``d``, because each bound grows with ``d``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

SQRT3 = math.sqrt(3.0)


@dataclass(frozen=True)
class RestToRestBound:
    """The three end-time bounds of (1.47), (1.48), (1.51) and their maximum (1.52)."""

    t_f_min: float
    t_f_max: float
    t_w_max: float

    @property
    def end_time(self) -> float:
        return max(self.t_f_min, self.t_f_max, self.t_w_max)


def guaranteed_end_time(distance: float, f_min: float, f_max: float, w_max: float,
                        gravity: float = 9.81) -> RestToRestBound:
    """End-time bounds beyond which every rest-to-rest primitive of length <= ``distance`` is
    input feasible (P1 §6.1). Requires 0 < f_min < |g| < f_max and w_max > 0."""
    g = abs(float(gravity))
    values = dict(distance=distance, f_min=f_min, f_max=f_max, w_max=w_max, gravity=gravity)
    for name, v in values.items():
        if not math.isfinite(float(v)):
            raise ValueError(f'{name}: expected a finite number, got {v!r}')
    if distance < 0.0:
        raise ValueError(f'distance: must be >= 0, got {distance}')
    if not 0.0 < f_min < g:
        raise ValueError(f'f_min: the guarantee needs 0 < f_min < |g| = {g}, got {f_min}')
    if not f_max > g:
        raise ValueError(f'f_max: the guarantee needs f_max > |g| = {g}, got {f_max}')
    if w_max <= 0.0:
        raise ValueError(f'w_max: must be > 0, got {w_max}')
    return RestToRestBound(
        t_f_min=math.sqrt(10.0 * distance / (SQRT3 * (g - f_min))),
        t_f_max=math.sqrt(10.0 * distance / (SQRT3 * (f_max - g))),
        t_w_max=(60.0 * distance / (w_max * f_min)) ** (1.0 / 3.0))


def peak_acceleration(distance: float, T: float) -> float:
    """Largest |x''| of a rest-to-rest primitive, 10 sqrt(3) d / (3 T^2) at
    t = (1/2 -+ sqrt(3)/6) T (1.45)-(1.46)."""
    return 10.0 * SQRT3 * distance / (3.0 * T * T)


def peak_jerk(distance: float, T: float) -> float:
    """Largest |x'''|, 60 d / T^3 at t = 0 and T (1.50)."""
    return 60.0 * distance / T ** 3


def peak_speed(distance: float, T: float) -> float:
    """Largest speed, 15 d / (8 T) at T/2 (1.56)."""
    return 15.0 * distance / (8.0 * T)


def end_time_for_speed(distance: float, max_speed: float) -> float:
    """Shortest T whose rest-to-rest primitive stays at or below ``max_speed``, from (1.56)."""
    if max_speed <= 0.0:
        raise ValueError(f'max_speed: must be > 0, got {max_speed}')
    return 15.0 * distance / (8.0 * max_speed)
