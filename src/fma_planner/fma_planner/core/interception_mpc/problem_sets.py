"""The P2 §3.2 / §3.3 test problems, shared by the benchmark, the tests and the experiment.

* Solve-time set (§3.2): 1-D, from rest, N = 10 ... 200 steps of 20 ms (T = 0.2 ... 4 s,
  191 horizons), per horizon random end states x_f in [-3, 3] m, v_f in [-2, 2] m/s,
  a_f in [-5, 5] m/s^2; limits |a| <= 7 m/s^2, |j| <= 70 m/s^3.
* Completeness set (§3.3): 1-D, from rest to x_f in [0, 3.5] m, v_f in [0, 5] m/s, a_f = 0
  in T = 1 s (N = 50), same limits, 10 000 end states (a 100 x 100 grid).
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .limits import AxisLimits
from .solvers import AxisBackend, SolveStatus

PAPER_AXIS_LIMITS = AxisLimits(-7.0, 7.0, 70.0)
PAPER_HORIZONS = tuple(range(10, 201))          # 191 horizons, T = 0.2 ... 4 s
PAPER_DT = 0.02
REST = np.zeros(3)


def solve_time_ends(rng: np.random.Generator, count: int) -> NDArray[np.float64]:
    """(count, 3) random end states (position, velocity, acceleration) of P2 §3.2."""
    return np.column_stack([rng.uniform(-3.0, 3.0, count), rng.uniform(-2.0, 2.0, count),
                            rng.uniform(-5.0, 5.0, count)])


def completeness_grid(side: int = 100) -> NDArray[np.float64]:
    """(side^2, 3) end states of P2 §3.3: x_f x v_f grid on [0, 3.5] x [0, 5], a_f = 0."""
    p, v = np.meshgrid(np.linspace(0.0, 3.5, side), np.linspace(0.0, 5.0, side), indexing='ij')
    return np.column_stack([p.ravel(), v.ravel(), np.zeros(p.size)])


@dataclass(frozen=True)
class SweepResult:
    """Per-problem statuses and wall times of one backend over a list of problems."""

    horizons: NDArray[np.int64]
    status: NDArray[np.object_]
    seconds: NDArray[np.float64]           # wall time around the whole backend call
    cpu_seconds: NDArray[np.float64]       # CPU time of this thread in the same call

    @property
    def solved(self) -> NDArray[np.bool_]:
        return np.array([s is SolveStatus.SOLVED for s in self.status])


def sweep(backend: AxisBackend, horizons: NDArray[np.int64], ends: NDArray[np.float64],
          limits: AxisLimits = PAPER_AXIS_LIMITS, dt: float = PAPER_DT,
          progress: object = None) -> SweepResult:
    """Solve problem i (from rest, ``horizons[i]`` steps, end ``ends[i]``) with ``backend``."""
    status = np.empty(len(ends), dtype=object)
    seconds = np.empty(len(ends))
    cpu = np.empty(len(ends))
    for i, (n, end) in enumerate(zip(horizons, ends)):
        c0 = time.thread_time()
        t0 = time.perf_counter()
        sol = backend.solve(int(n), dt, REST, end, limits)
        seconds[i] = time.perf_counter() - t0
        cpu[i] = time.thread_time() - c0
        status[i] = sol.status
        if progress is not None and (i + 1) % 1000 == 0:
            progress(i + 1, len(ends))          # type: ignore[operator]
    return SweepResult(np.asarray(horizons), status, seconds, cpu)


def primitive_box_feasible(ends: NDArray[np.float64], duration: float,
                           limits: AxisLimits = PAPER_AXIS_LIMITS) -> NDArray[np.bool_]:
    """Is the P1 primitive (1.21)-(1.25) from rest to each end state inside the same limits?

    Exact in continuous time: |j| peaks at t = 0, T or the vertex of the quadratic jerk;
    the cubic acceleration at t = 0, T or the jerk roots.
    """
    from fma_planner.core.primitives import generate

    m = len(ends)
    pos = np.zeros((m, 3))
    vel = np.zeros((m, 3))
    acc = np.zeros((m, 3))
    pos[:, 0], vel[:, 0], acc[:, 0] = ends[:, 0], ends[:, 1], ends[:, 2]
    prim = generate(np.zeros((m, 3)), np.zeros((m, 3)), np.zeros((m, 3)), np.full(m, duration),
                    pos=pos, vel=vel, acc=acc)
    al, be, ga = prim.alpha[:, 0], prim.beta[:, 0], prim.gamma[:, 0]
    T = duration
    with np.errstate(divide='ignore', invalid='ignore'):
        vertex = np.where(al != 0.0, -be / al, 0.0)
        disc = be * be - 2.0 * al * ga
        sq = np.sqrt(np.maximum(disc, 0.0))
        r1 = np.where(al != 0.0, (-be + sq) / al, np.where(be != 0.0, -ga / be, 0.0))
        r2 = np.where(al != 0.0, (-be - sq) / al, r1)
    cand = np.column_stack([np.zeros(m), np.full(m, T), np.clip(vertex, 0, T),
                            np.clip(r1, 0, T), np.clip(r2, 0, T)])
    jerk = al[:, None] * cand**2 / 2 + be[:, None] * cand + ga[:, None]
    accel = al[:, None] * cand**3 / 6 + be[:, None] * cand**2 / 2 + ga[:, None] * cand
    return ((np.max(np.abs(jerk[:, :3]), axis=1) <= limits.jerk_max + 1e-9)
            & (np.max(accel, axis=1) <= limits.acc_max + 1e-9)
            & (np.min(accel, axis=1) >= limits.acc_min - 1e-9))
