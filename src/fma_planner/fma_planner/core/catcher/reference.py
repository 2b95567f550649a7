"""What the catcher hands on: the chosen plan as one controller trajectory (catching primitive,
then its stopping primitive, P1 §9), and thinned candidate paths for visualisation."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.records import Trajectory, TrajectoryPoint
from fma_planner.core.catcher.search import CatchPlan, SearchResult
from fma_planner.core.primitives import Primitives


def _sample_times(T: float, rate_hz: float) -> NDArray[np.float64]:
    times = np.arange(0.0, T, 1.0 / rate_hz)
    if times.size and T - times[-1] < 1e-6:
        times = times[:-1]
    return np.append(times, T)


def _points(P: Primitives, times: NDArray, offset: float, yaw: float) -> list[TrajectoryPoint]:
    p, v, a = P.position(times)[0], P.velocity(times)[0], P.acceleration(times)[0]
    return [TrajectoryPoint(time=float(offset + t), position=tuple(map(float, p[m])),
                            velocity=tuple(map(float, v[m])),
                            acceleration=tuple(map(float, a[m])), yaw=float(yaw))
            for m, t in enumerate(times)]


def plan_to_trajectory(plan: CatchPlan, rate_hz: float = 50.0, yaw: float = 0.0,
                       stop_rate_hz: float | None = None) -> Trajectory:
    """Catching primitive from ``plan.start`` to the catch sampled at ``rate_hz``, then the
    stopping primitive at ``stop_rate_hz`` (default: the same; both ends of each part
    included). After its end the controller holds the last point at rest."""
    stop_rate_hz = rate_hz if stop_rate_hz is None else stop_rate_hz
    if not (rate_hz > 0.0 and stop_rate_hz > 0.0):
        raise ValueError(f'rate_hz, stop_rate_hz: must be > 0, got {rate_hz}, {stop_rate_hz}')
    Tc = float(plan.catching.T[0])
    Ts = float(plan.stopping.T[0])
    catching = _points(plan.catching, _sample_times(Tc, rate_hz), 0.0, yaw)
    stopping = _points(plan.stopping, _sample_times(Ts, stop_rate_hz)[1:], Tc, yaw)
    return Trajectory(start=plan.start, points=tuple(catching + stopping))


@dataclass(frozen=True)
class CandidatePath:
    kind: str                             # 'chosen', 'feasible' or 'rejected'
    positions: NDArray[np.float64]        # (S, 3)


def candidate_paths(result: SearchResult, max_paths: int = 60, samples: int = 12,
                    rng: np.random.Generator | None = None) -> list[CandidatePath]:
    """Up to ``max_paths`` catching primitives of a cycle: the chosen one, then survivors and
    rejected ones in equal shares (a random subset of each), each sampled at ``samples``
    times."""
    cands = result.candidates
    if cands is None or result.survivor_mask is None or max_paths < 1:
        return []
    rng = rng or np.random.default_rng(0)
    P = cands.primitives
    ok = result.survivor_mask
    chosen = -1
    if result.plan is not None:
        match = np.flatnonzero(np.isclose(P.cost, result.plan.cost, rtol=0, atol=1e-12)
                               & (cands.catch_time == result.plan.catch_time))
        chosen = int(match[0]) if match.size else -1
    picks: list[tuple[str, int]] = [('chosen', chosen)] if chosen >= 0 else []
    rest = max_paths - len(picks)
    good, bad = np.flatnonzero(ok), np.flatnonzero(~ok)
    n_good = min(good.size, rest // 2 if bad.size else rest)
    n_bad = min(bad.size, rest - n_good)
    picks += [('feasible', int(i)) for i in rng.choice(good, n_good, replace=False)]
    picks += [('rejected', int(i)) for i in rng.choice(bad, n_bad, replace=False)]
    if not picks:
        return []
    sub = P[np.array([i for _, i in picks])]
    pos = sub.position(np.linspace(0.0, 1.0, samples)[None, :] * sub.T[:, None])
    return [CandidatePath(kind=kind, positions=pos[m]) for m, (kind, _) in enumerate(picks)]
