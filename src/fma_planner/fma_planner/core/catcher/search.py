"""One planning cycle of the ball catcher (P1 §9): build every catching candidate, keep those
that pass the input test (P1 §4.1, indeterminable = rejected) and the safe-box test (§4.2),
give each survivor a stopping primitive, and pick the survivor of least cost J_Sigma (1.26).

``stop_search='all'`` searches a stopping primitive for every survivor, as the paper words it.
``'lazy'`` (default) searches survivors in increasing cost, ``stop_chunk`` at a time, and stops
at the first chunk holding one with a feasible stop: the chosen candidate is the same (the
least-cost survivor that can stop), at a fraction of the work.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_planner.core.catcher.ball_model import BallFlight
from fma_planner.core.catcher.candidates import CatchCandidates, build_candidates
from fma_planner.core.catcher.config import CatcherConfig
from fma_planner.core.catcher.stopping import search_stops
from fma_planner.core.primitives import InputFeasibility, Primitives


@dataclass(frozen=True)
class CatchPlan:
    """The chosen catch: a catching primitive from ``start`` and a stopping primitive from
    the catch (absolute ``catch_time``)."""

    start: float
    catch_time: float
    catching: Primitives                 # (1,)
    stopping: Primitives                 # (1,)
    normal: NDArray[np.float64]
    thrust: float
    ball_position: NDArray[np.float64]
    cost: float

    @property
    def end_time(self) -> float:
        return self.catch_time + float(self.stopping.T[0])

    def catch_state(self) -> tuple[NDArray, NDArray, NDArray]:
        p, v, a = self.catching.end_state()
        return p[0], v[0], a[0]


@dataclass
class SearchStats:
    """Diagnostics of one cycle (published per cycle on ``/<v>/catcher/status``)."""

    enumerated: int = 0                  # times x normals x thrusts
    catch_times: int = 0
    evaluated: int = 0                   # catching primitives generated and tested
    input_feasible: int = 0
    survivors: int = 0                   # input- and box-feasible catching primitives
    stop_searched: int = 0               # survivors whose stopping search ran
    stop_primitives: int = 0             # stopping primitives generated and tested
    compute_ms: float = 0.0
    catch_time: float = float('nan')     # chosen catch time after the start (s)
    cost: float = float('nan')
    timings_ms: dict[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class SearchResult:
    plan: CatchPlan | None
    stats: SearchStats
    candidates: CatchCandidates | None
    survivor_mask: NDArray[np.bool_] | None


def plan_catch(now: float, p0: ArrayLike, v0: ArrayLike, a0: ArrayLike, flight: BallFlight,
               config: CatcherConfig) -> SearchResult:
    """The full search of one cycle from the vehicle state (p0, v0, a0) at ``now``."""
    t_start = time.perf_counter()
    stats = SearchStats()
    p0, v0, a0 = (np.asarray(x, dtype=float) for x in (p0, v0, a0))
    cands = build_candidates(now, p0, v0, a0, flight, config)
    t_gen = time.perf_counter()
    if cands is None:
        stats.compute_ms = 1e3 * (t_gen - t_start)
        return SearchResult(None, stats, None, None)
    P = cands.primitives
    stats.enumerated = cands.enumerated
    stats.catch_times = int(np.unique(cands.catch_time).size)
    stats.evaluated = len(P)
    codes = P.input_feasibility(config.f_min, config.f_max, config.w_max, config.min_section)
    feasible = codes == InputFeasibility.FEASIBLE
    stats.input_feasible = int(feasible.sum())
    t_input = time.perf_counter()
    ok = P.box_feasible(config.box_lower, config.box_upper, where=feasible)
    survivors = np.flatnonzero(ok)
    stats.survivors = int(survivors.size)
    t_box = time.perf_counter()
    chosen, stop = -1, None
    if survivors.size:
        order = survivors[np.argsort(P.cost[survivors], kind='stable')]
        chunk = order.size if config.stop_search == 'all' else config.stop_chunk
        for lo in range(0, order.size, chunk):
            idx = order[lo:lo + chunk]
            sub = P[idx]
            pe, ve, ae = sub.end_state()
            res = search_stops(pe, ve, ae, config)
            stats.stop_searched += idx.size
            stats.stop_primitives += res.tried
            good = np.flatnonzero(res.feasible())
            if good.size:
                m = int(good[0])                # idx is in cost order
                chosen, stop = int(idx[m]), res.primitive(m)
                break
    t_stop = time.perf_counter()
    plan = None
    if chosen >= 0:
        plan = CatchPlan(start=now, catch_time=float(cands.catch_time[chosen]),
                         catching=P[chosen], stopping=stop, normal=cands.normal[chosen].copy(),
                         thrust=float(cands.thrust[chosen]),
                         ball_position=cands.ball_position[chosen].copy(),
                         cost=float(P.cost[chosen]))
        stats.catch_time = plan.catch_time - now
        stats.cost = plan.cost
    stats.compute_ms = 1e3 * (t_stop - t_start)
    stats.timings_ms = {'generate': 1e3 * (t_gen - t_start), 'input': 1e3 * (t_input - t_gen),
                        'box': 1e3 * (t_box - t_input), 'stopping': 1e3 * (t_stop - t_box)}
    return SearchResult(plan, stats, cands, ok)
