"""Per-cycle decisions of the catcher (P1 §9 closed loop), ROS-free so the node stays thin.

Modes:

* ``WAITING``: no ball in free flight; nothing is sent (the vehicle keeps what it flies).
* ``TRACKING``: a ball is in free flight; every cycle predicts its flight and runs the full
  search from the vehicle's current state (an implicit feedback law). A new plan replaces the
  old; when none survives, the last feasible plan stays in force ("fallback"); when there never
  was one, the cycle reports ``no feasible catch`` and the vehicle keeps its hover.
* ``COMMITTED``: the catch is imminent (closer than ``min_catch_time``), the arena reported
  the catch, or the ball was lost with a plan in force: no more re-planning; the sent
  trajectory carries on into its stopping primitive. Back to WAITING when that is over and the
  ball is no longer in free flight.

With ``home`` set, the cycle also says when to send the vehicle to its hover point: once at the
start (take-off) and ``home_delay`` after each catch sequence (a no-feasible-catch throw
never moved it).

Inputs are validated here; bad ones come back as a text for the node to log, the state stays.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.dataclass_params import param

from fma_msgs_py.problems import Problem
from fma_planner.core.catcher.ball_estimator import BallEstimator, BallEstimatorConfig
from fma_planner.core.catcher.ball_model import BallFlight, predict_flight
from fma_planner.core.catcher.config import CatcherConfig
from fma_planner.core.catcher.search import CatchPlan, SearchResult, SearchStats, plan_catch


class Mode(enum.Enum):
    WAITING = 'waiting'
    TRACKING = 'tracking'
    COMMITTED = 'committed'


@dataclass(frozen=True)
class SupervisorParams:
    ball_timeout: float = param(0.1, 'no ball point for this long: ball lost (s)')
    vehicle_timeout: float = param(0.1, 'no vehicle estimate for this long: no planning (s)')
    prediction_horizon: float = 4.0      # s, longest predicted flight
    prediction_step: float = 0.01        # s, RK4 step
    home: tuple[float, float, float] | None = None   # hover point: sent at start, after a catch
    home_delay: float = param(1.0, 'wait after a stop before flying home (s)')

    def __post_init__(self) -> None:
        if self.home is not None and (len(self.home) != 3
                                      or not all(math.isfinite(x) for x in self.home)):
            raise ValueError(f'catcher home: expected 3 finite values, got {self.home}')
        for name in ('ball_timeout', 'vehicle_timeout', 'prediction_horizon', 'prediction_step',
                     'home_delay'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'catcher {name}: must be > 0, got {value}')


@dataclass(frozen=True)
class SupervisorOutput:
    """What one cycle decided. ``new_plan`` is set only when a new plan is to be sent."""

    time: float
    mode: Mode
    status: str                          # planned | fallback | no_feasible_catch | waiting | ...
    new_plan: CatchPlan | None
    stats: SearchStats | None
    flight: BallFlight | None
    result: SearchResult | None
    home: NDArray[np.float64] | None = None      # set: send this hover setpoint now


@dataclass
class _Vehicle:
    stamp: float
    received: float
    position: NDArray[np.float64]
    velocity: NDArray[np.float64]
    yaw: float


class CatcherSupervisor:
    """Feed ball points, vehicle estimates and arena events; call :meth:`step` at 50 Hz."""

    def __init__(self, config: CatcherConfig | None = None,
                 ball: BallEstimatorConfig | None = None,
                 params: SupervisorParams | None = None) -> None:
        self.config = config or CatcherConfig()
        self.params = params or SupervisorParams()
        self.ball = BallEstimator(ball or BallEstimatorConfig(gravity=self.config.gravity))
        self.mode = Mode.WAITING
        self.plan: CatchPlan | None = None
        self.vehicle: _Vehicle | None = None
        self.yaw = 0.0
        self.caught = False
        self.throws = 0
        self._last_ball_rx = -math.inf
        self._home_at: float | None = None     # when the next home setpoint is due
        self._home_started = False

    # --- inputs ---------------------------------------------------------------------------
    def add_ball_point(self, stamp: float, position: ArrayLike, now: float) -> Problem | None:
        problem = self.ball.add(stamp, position, now=now)
        if problem is None:
            self._last_ball_rx = now
        return problem

    def set_vehicle(self, now: float, stamp: float, position: ArrayLike, velocity: ArrayLike,
                    yaw: float) -> Problem | None:
        p, v = np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)
        if (p.shape != (3,) or v.shape != (3,) or not np.all(np.isfinite(p))
                or not np.all(np.isfinite(v)) or not math.isfinite(yaw)
                or not math.isfinite(stamp)):
            return Problem('not_finite', 'vehicle estimate is not finite: ignored')
        self.vehicle = _Vehicle(float(stamp), float(now), p, v, float(yaw))
        return None

    def on_catch(self) -> None:
        """The arena reports the ball in our net: stop re-planning, fly the stop."""
        self.caught = True
        if self.mode is Mode.TRACKING:
            self.mode = Mode.COMMITTED

    def on_throw(self, throw_time: float) -> None:
        """The arena reports a throw at sim time ``throw_time``. The event may arrive after the
        ball's first points (it travels on another topic): a track that began after the throw
        and plans made after it are kept; anything older (a ball carried in the net, the
        previous catch) is forgotten."""
        start = self.ball.track_start
        if start is not None and start < throw_time - 1e-6:
            self.ball.reset(f'throw at {throw_time:.3f} s after the track began at {start:.3f} s')
        self.caught = False
        if self.plan is not None and self.plan.start < throw_time:
            self.plan = None
            self.mode = Mode.WAITING
        elif self.mode is Mode.COMMITTED:
            self.mode = Mode.WAITING

    # --- the cycle ------------------------------------------------------------------------
    def ball_in_flight(self, now: float) -> bool:
        est = self.ball.estimate
        return (est is not None and est.free_flight
                and now - self._last_ball_rx <= self.params.ball_timeout)

    def why_not_in_flight(self, now: float) -> str:
        """Why :meth:`ball_in_flight` is False (for the log)."""
        est = self.ball.estimate
        if est is None:
            return f'no ball estimate ({len(self.ball._times)} points in the window)'
        if now - self._last_ball_rx > self.params.ball_timeout:
            return (f'no ball point for {now - self._last_ball_rx:.3f} s '
                    f'(limit {self.params.ball_timeout:g} s)')
        if not est.free_flight:
            return (f'fit over {est.span:.3f} s ({est.points} points): acceleration '
                    f'{np.round(est.acceleration, 2).tolist()} is not free flight')
        return 'in flight'

    def step(self, now: float) -> SupervisorOutput:
        out = self._step(now)
        home = self._home_due(now)
        if home is not None:
            out = SupervisorOutput(out.time, out.mode, out.status, out.new_plan, out.stats,
                              out.flight, out.result, home)
        return out

    def _home_due(self, now: float) -> NDArray[np.float64] | None:
        """The home setpoint when it is due: once a vehicle estimate is there, and
        ``home_delay`` after a catch sequence ended while no ball flies."""
        if self.params.home is None or self.vehicle is None:
            return None
        if not self._home_started:
            self._home_started = True
            return np.array(self.params.home, dtype=float)
        if self._home_at is not None and now >= self._home_at and self.mode is Mode.WAITING:
            self._home_at = None
            return np.array(self.params.home, dtype=float)
        return None

    def _step(self, now: float) -> SupervisorOutput:
        in_flight = self.ball_in_flight(now)
        if self.mode is Mode.COMMITTED:
            over = self.plan is None or now >= self.plan.end_time
            if over and not in_flight:
                self.mode, self.plan = Mode.WAITING, None
                self._home_at = now + self.params.home_delay
            return self._out(now, 'committed')
        if not in_flight:
            if self.mode is Mode.TRACKING:
                if self.plan is not None:
                    self.mode = Mode.COMMITTED
                    return self._out(now, 'ball_lost')
                self.mode = Mode.WAITING
            return self._out(now, 'waiting')
        if self.mode is Mode.WAITING:
            self.caught = False
            self._home_at = None
            self.mode, self.plan = Mode.TRACKING, None
            self.throws += 1
            if self.vehicle is not None:
                self.yaw = self.vehicle.yaw
        if self.plan is not None and self.plan.catch_time - now < self.config.min_catch_time:
            self.mode = Mode.COMMITTED
            return self._out(now, 'committed')
        veh = self.vehicle
        if veh is None or now - veh.received > self.params.vehicle_timeout:
            return self._out(now, 'no_vehicle_estimate')
        est = self.ball.estimate
        flight = predict_flight(self.ball.model(), est.stamp, est.position, est.velocity,
                                self.config.min_catch_height, self.params.prediction_horizon,
                                self.params.prediction_step)
        age = min(max(now - veh.stamp, 0.0), self.params.vehicle_timeout)
        p0 = veh.position + veh.velocity * age
        a0 = self._plan_acceleration(now)
        result = plan_catch(now, p0, veh.velocity, a0, flight, self.config)
        if result.plan is not None:
            self.plan = result.plan
            return SupervisorOutput(now, self.mode, 'planned', result.plan, result.stats, flight,
                               result)
        status = 'fallback' if self.plan is not None else 'no_feasible_catch'
        return SupervisorOutput(now, self.mode, status, None, result.stats, flight, result)

    def _plan_acceleration(self, now: float) -> NDArray[np.float64]:
        """The acceleration the plan in force asks for now (the start acceleration of the next
        plan, a0 of (1.22)); zero (hover) without a plan."""
        plan = self.plan
        if plan is None:
            return np.zeros(3)
        tau = now - plan.start
        Tc = float(plan.catching.T[0])
        if tau <= Tc:
            return plan.catching.acceleration(max(tau, 0.0))[0]
        return plan.stopping.acceleration(min(tau - Tc, float(plan.stopping.T[0])))[0]

    def _out(self, now: float, status: str) -> SupervisorOutput:
        return SupervisorOutput(now, self.mode, status, None, None, None, None)
