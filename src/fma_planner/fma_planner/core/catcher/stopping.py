"""Stopping primitives after a catch (P1 §9): from the catch state to rest (zero velocity and
acceleration, position free: row "v, a" on every axis), trying each of ``stop_durations`` in
the given order (longest first by default); the first one that passes the input test and
the safe-box test is the candidate's stopping primitive."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.catcher.config import CatcherConfig
from fma_planner.core.primitives import InputFeasibility, Primitives, generate


@dataclass(frozen=True)
class StopResult:
    """Per catch state: index of the first feasible duration (-1: none) and the batch of
    every stopping primitive tried, (M * D,) with row ``m * D + d``."""

    choice: NDArray[np.int64]
    primitives: Primitives

    def feasible(self) -> NDArray[np.bool_]:
        return self.choice >= 0

    def primitive(self, m: int) -> Primitives:
        """The chosen stopping primitive of catch state ``m`` (it must have one)."""
        d = int(self.choice[m])
        if d < 0:
            raise ValueError(f'catch state {m} has no feasible stopping primitive')
        return self.primitives[m * (len(self.primitives) // len(self.choice)) + d]


def search_stops(position: NDArray, velocity: NDArray, acceleration: NDArray,
                 config: CatcherConfig) -> StopResult:
    """Stopping search for M catch states (each (M, 3))."""
    durations = np.asarray(config.stop_durations, dtype=float)
    M, D = position.shape[0], durations.size
    rep = lambda x: np.repeat(np.asarray(x, dtype=float), D, axis=0)     # noqa: E731
    zeros = np.zeros((1, 3))
    P = generate(rep(position), rep(velocity), rep(acceleration), np.tile(durations, M),
                 vel=zeros, acc=zeros, gravity=config.gravity)
    codes = P.input_feasibility(config.f_min, config.f_max, config.w_max, config.min_section)
    ok = P.box_feasible(config.box_lower, config.box_upper,
                        where=codes == InputFeasibility.FEASIBLE).reshape(M, D)
    choice = np.where(ok.any(axis=1), np.argmax(ok, axis=1), -1)
    return StopResult(choice=choice.astype(np.int64), primitives=P)
