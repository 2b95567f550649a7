"""Ball state from motion-capture points, with the drag coefficient fitted online (P1 §9).

Every accepted point joins a sliding window (``window`` seconds, stretched to hold at least
``min_points``, never longer than ``reset_gap``). Per axis a weighted least
squares fit of ``p + v tau + a tau^2 / 2`` (tau = time since the newest point) gives the
position, velocity and acceleration at the newest stamp. While the ball flies fast enough, the
fitted acceleration updates the drag coefficient of ``p'' = g - k |v| v``: with
``s = |v| v`` each window contributes to the least-squares estimate

    k = (w0 k0 + sum s.(g - a)) / (w0 + sum |s|^2)

(``k0``/``w0``: prior value and weight; ``s`` at the window's middle, where the fitted
acceleration belongs), clipped to ``[0, max_drag]``. A ball counts as in free
flight when its fitted acceleration matches the model (``free_flight_tolerance``): a ball at
rest in a net or on the floor, or carried by a vehicle, does not.

Bad points are refused with a reason and never enter the window: non-finite values, a stamp
not newer than the last one, a point older than ``stale_after`` at arrival, and a jump further
than ``max_jump`` from the window's prediction. A gap longer than ``reset_gap``, or
``jumps_to_reset`` jumps in a row (the ball was moved), restarts the window (a new throw).
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param

from fma_msgs_py.problems import Problem
from fma_planner.core.catcher.ball_model import GRAVITY, BallModel


@dataclass(frozen=True)
class BallEstimatorConfig:
    window: float = param(0.1, 'ball fit window (s)')
    min_points: int = param(6, 'points before a ball estimate')
    stale_after: float = param(0.1, 'refuse ball points older than this on arrival (s)')
    reset_gap: float = param(0.25, 'gap that starts a new fit window (s)')
    max_jump: float = param(0.3, 'outlier distance from the fit (m)')
    jumps_to_reset: int = 3              # this many outliers in a row: the ball was moved
    drag_prior: float = param(0.02, 'prior drag coefficient k (1/m)')
    drag_prior_weight: float = param(1.0e4,
        'weight of the prior (m^2/s^4)')      # w0; one window at 5 m/s adds 625
    drag_min_speed: float = 3.0          # m/s, slower windows do not update the drag
    max_drag: float = 1.0                # 1/m
    free_flight_tolerance: float = param(2.0, 'fit vs model acceleration for free flight (m/s^2)')
    gravity: tuple[float, float, float] = GRAVITY

    def __post_init__(self) -> None:
        for name in ('window', 'stale_after', 'reset_gap', 'max_jump', 'drag_prior_weight',
                     'max_drag', 'free_flight_tolerance'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'ball estimator {name}: must be > 0, got {value}')
        if self.min_points < 3:
            raise ValueError(f'ball estimator min_points: must be >= 3, got {self.min_points}')
        if not (math.isfinite(self.drag_prior) and 0.0 <= self.drag_prior <= self.max_drag):
            raise ValueError(f'ball estimator drag_prior: must be in [0, max_drag], '
                             f'got {self.drag_prior}')


@dataclass(frozen=True)
class BallEstimate:
    """Fitted state at ``stamp`` (capture time of the newest point)."""

    stamp: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    acceleration: NDArray[np.float64]
    drag: float
    points: int
    free_flight: bool
    span: float = 0.0                    # s covered by the fit


class BallEstimator:
    """Feed points with :meth:`add`, read :attr:`estimate` (None until ``min_points``)."""

    def __init__(self, config: BallEstimatorConfig | None = None) -> None:
        self.config = config or BallEstimatorConfig()
        self._g = np.asarray(self.config.gravity, dtype=float)
        self._times: deque[float] = deque()
        self._points: deque[NDArray[np.float64]] = deque()
        self._drag_num = self.config.drag_prior_weight * self.config.drag_prior
        self._drag_den = self.config.drag_prior_weight
        self.estimate: BallEstimate | None = None
        self.rejected = 0
        self.resets = 0
        self._jumps = 0
        self.track_start: float | None = None   # stamp of the first point since the reset
        self.reset_reason = ''

    @property
    def drag(self) -> float:
        return float(np.clip(self._drag_num / self._drag_den, 0.0, self.config.max_drag))

    def model(self) -> BallModel:
        return BallModel(drag=self.drag, gravity=tuple(float(g) for g in self._g))

    def last_stamp(self) -> float | None:
        return self._times[-1] if self._times else None

    def add(self, stamp: float, position: ArrayLike, now: float | None = None) -> Problem | None:
        """Take one mocap point (capture ``stamp``, arrival ``now``); returns why it was
        refused (kinds ``not_finite``, ``stale``, ``out_of_order``, ``jump``), or None."""
        p = np.asarray(position, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)) or not math.isfinite(stamp):
            self.rejected += 1
            return Problem('not_finite', f'ball point is not finite: stamp={stamp} position={p.tolist()}')
        c = self.config
        if now is not None and now - stamp > c.stale_after:
            self.rejected += 1
            return Problem('stale', f'ball point is stale: captured {now - stamp:.3f} s ago '
                                    f'(limit {c.stale_after:g} s)')
        if self._times and stamp <= self._times[-1]:
            self.rejected += 1
            return Problem('out_of_order', f'ball point out of order: stamp {stamp:.4f} s is not '
                                           f'after the last {self._times[-1]:.4f} s')
        if self._times and stamp - self._times[-1] > c.reset_gap:
            self.reset(f'gap of {stamp - self._times[-1]:.3f} s')
        if self.estimate is not None and self._times:
            dt = stamp - self.estimate.stamp
            predicted = (self.estimate.position + self.estimate.velocity * dt
                         + 0.5 * self.estimate.acceleration * dt * dt)
            jump = float(np.linalg.norm(p - predicted))
            if jump > c.max_jump:
                self.rejected += 1
                self._jumps += 1
                if self._jumps < c.jumps_to_reset:
                    return Problem('jump', f'ball point jumps {jump:.3f} m from the prediction '
                                           f'(limit {c.max_jump:g} m)')
                self.reset(f'{self._jumps} jumps in a row')   # the ball was moved: start over
        self._jumps = 0
        if self.track_start is None:
            self.track_start = float(stamp)
        self._times.append(float(stamp))
        self._points.append(p)
        # keep ``window`` seconds, but never fewer than min_points (sparse points after a
        # dropout or a busy receiver stretch the window instead of ending the estimate)
        while len(self._times) > c.min_points and stamp - self._times[1] >= c.window:
            self._times.popleft()
            self._points.popleft()
        while self._times and stamp - self._times[0] > c.reset_gap:
            self._times.popleft()
            self._points.popleft()
        self._fit()
        return None

    def reset(self, reason: str = 'reset') -> None:
        """Forget the window (the drag estimate stays: it belongs to the ball)."""
        self.reset_reason = reason
        self._times.clear()
        self._points.clear()
        self.estimate = None
        self.track_start = None
        self.resets += 1

    def _fit(self) -> None:
        c = self.config
        n = len(self._times)
        if n < c.min_points:
            self.estimate = None
            return
        t = np.fromiter(self._times, float, n)
        tau = t - t[-1]
        P = np.array(self._points)
        A = np.column_stack([np.ones(n), tau, 0.5 * tau * tau])
        span = -tau[0]
        if span < 1e-3:
            self.estimate = None
            return
        coef, *_ = np.linalg.lstsq(A, P, rcond=None)
        pos, vel, acc = coef[0], coef[1], coef[2]
        speed = float(np.linalg.norm(vel))
        full_window = span >= 0.8 * c.window
        model_acc = self._g - self.drag * speed * vel
        free = bool(full_window and np.linalg.norm(acc - model_acc) < c.free_flight_tolerance)
        if free and speed >= c.drag_min_speed:
            # the fitted acceleration belongs to the middle of the window
            v_mid = vel - 0.5 * span * acc
            s = float(np.linalg.norm(v_mid)) * v_mid
            self._drag_num += float(s @ (self._g - acc))
            self._drag_den += float(s @ s)
        self.estimate = BallEstimate(stamp=float(t[-1]), position=pos, velocity=vel,
                                     acceleration=acc, drag=self.drag, points=n,
                                     free_flight=free, span=float(span))
