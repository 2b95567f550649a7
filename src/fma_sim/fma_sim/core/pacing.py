"""How many physics steps the arena runs per wall-clock tick (live mode, not lockstep).

Sim time follows wall time x ``rate``. A tick that comes late (the arena's thread waited for a
core, or another node of its process ran a long callback) leaves sim time *owed*; the arena
makes it up at no more than two ticks' worth of steps per tick, so the other nodes see sim time
run at up to twice the rate for a moment instead of a burst of samples all at once. Only what is
owed beyond ``catch_up_s`` is given up: sim time then *slips* (the real-time factor drops), the
schedule is moved back by what was given up, and the total is kept in ``slipped_s`` for the slip
warning and ``/diagnostics``.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class RealTimePacer:
    rate: float                  # target real-time factor (> 0; the arena does not pace <= 0)
    tick_period_s: float         # wall time between ticks
    dt: float                    # one physics step (s)
    catch_up_s: float = 0.1      # sim seconds owed that are made up rather than given up
    wall_start: float = 0.0      # wall time at which sim time ``sim_start`` was due
    sim_start: float = 0.0
    slipped_s: float = 0.0

    def __post_init__(self) -> None:
        if self.tick_period_s <= 0 or self.dt <= 0 or self.catch_up_s < 0:
            raise ValueError(f'RealTimePacer needs tick_period_s and dt > 0 and catch_up_s >= 0, '
                             f'got {self.tick_period_s}, {self.dt}, {self.catch_up_s}')
        rate = max(self.rate, 0.0)
        self.max_steps = max(1, int(round(2 * self.tick_period_s * rate / self.dt)))
        # never slip what one tick may run anyway (two ticks' worth)
        self.max_owed = max(self.max_steps, int(round(self.catch_up_s / self.dt)))

    def start(self, wall_now: float, sim_now: float) -> None:
        self.wall_start, self.sim_start = wall_now, sim_now

    def owed_s(self, wall_now: float, sim_now: float) -> float:
        """Sim seconds the schedule is ahead of the simulation at ``wall_now``."""
        return self.sim_start + (wall_now - self.wall_start) * self.rate - sim_now

    def steps_due(self, wall_now: float, sim_now: float) -> tuple[int, float]:
        """(steps to run now, sim seconds slipped by this tick)."""
        owed = int(self.owed_s(wall_now, sim_now) / self.dt + 1e-9)
        slipped = 0.0
        if owed > self.max_owed:
            slipped = (owed - self.max_owed) * self.dt
            self.slipped_s += slipped
            self.sim_start -= slipped
            owed = self.max_owed
        return max(0, min(owed, self.max_steps)), slipped
