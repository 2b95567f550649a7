"""Stopping primitives after a catch (P1 §9): from the catch state to rest (zero velocity and
acceleration, position free: row "v, a" on every axis), trying each of ``stop_durations`` in
the given order (longest first by default); the first one that passes the input test and
the safe-box test is the candidate's stopping primitive.

From a catch with a large end acceleration a long stop travels far (the "v, a" stop moves
v0 T/2 + a0 T^2/12: 4 m up for a0 = 12 m/s^2 over 2 s). ``stop_max_distance`` > 0 (the
project's option, not P1's) also requires the stop's position at T/4, T/2, 3T/4 and T to stay
that close to the catch point."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.catcher.config import CatcherConfig
from fma_planner.core.primitives import InputFeasibility, Primitives, generate


@dataclass(frozen=True)
class StopResult:
    """Per catch state: index of the first feasible duration (-1: none), and per duration the
    batch of stopping primitives tried with it (only the states still without a stop)."""

    choice: NDArray[np.int64]
    batches: tuple[Primitives | None, ...]      # per duration
    rows: NDArray[np.int64]                     # (M,) row of the chosen one in its batch
    tried: int                                  # stopping primitives generated and tested

    def feasible(self) -> NDArray[np.bool_]:
        return self.choice >= 0

    def primitive(self, m: int) -> Primitives:
        """The chosen stopping primitive of catch state ``m`` (it must have one)."""
        d = int(self.choice[m])
        if d < 0:
            raise ValueError(f'catch state {m} has no feasible stopping primitive')
        return self.batches[d][int(self.rows[m])]


def search_stops(position: NDArray, velocity: NDArray, acceleration: NDArray,
                 config: CatcherConfig) -> StopResult:
    """Stopping search for M catch states (each (M, 3)): every duration in order, each tried
    only for the states that have no feasible stop yet."""
    position, velocity, acceleration = (np.asarray(x, dtype=float)
                                        for x in (position, velocity, acceleration))
    M = position.shape[0]
    choice = np.full(M, -1, dtype=np.int64)
    rows = np.full(M, -1, dtype=np.int64)
    batches: list[Primitives | None] = []
    todo = np.arange(M)
    tried = 0
    zeros = np.zeros((1, 3))
    for d, T in enumerate(config.stop_durations):
        if todo.size == 0:
            batches.append(None)
            continue
        P = generate(position[todo], velocity[todo], acceleration[todo], float(T), vel=zeros,
                     acc=zeros, gravity=config.gravity)
        tried += len(P)
        codes = P.input_feasibility(config.f_min, config.f_max, config.w_max,
                                    config.min_section)
        ok = P.box_feasible(config.box_lower, config.box_upper,
                            where=codes == InputFeasibility.FEASIBLE)
        if config.stop_max_distance > 0.0 and ok.any():
            steps = np.array([0.25, 0.5, 0.75, 1.0]) * float(T)
            travel = np.linalg.norm(P.position(steps) - position[todo][:, None, :], axis=-1)
            ok &= travel.max(axis=1) <= config.stop_max_distance
        won = np.flatnonzero(ok)
        choice[todo[won]] = d
        rows[todo[won]] = won
        batches.append(P)
        todo = todo[~ok]
    return StopResult(choice=choice, batches=tuple(batches), rows=rows, tried=tried)
