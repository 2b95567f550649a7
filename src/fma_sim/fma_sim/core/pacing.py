"""How many physics steps the arena runs per wall-clock tick (live mode, not lockstep).

Sim time follows wall time x ``rate``. When the CPU cannot keep up, sim time *slips* (the
real-time factor drops) rather than bursting ahead of the other nodes: a tick runs at most two
ticks' worth of steps, and the schedule is moved back by what was skipped, which is added up in
``slipped_s`` for the slip warning and ``/diagnostics``.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass
class RealTimePacer:
    rate: float                  # target real-time factor (> 0)
    tick_period_s: float         # wall time between ticks
    dt: float                    # one physics step (s)
    wall_start: float = 0.0      # wall time at which sim time ``sim_start`` was due
    sim_start: float = 0.0
    slipped_s: float = 0.0

    def start(self, wall_now: float, sim_now: float) -> None:
        self.wall_start, self.sim_start = wall_now, sim_now

    def steps_due(self, wall_now: float, sim_now: float) -> tuple[int, float]:
        """(steps to run now, sim seconds slipped by this tick)."""
        target = self.sim_start + (wall_now - self.wall_start) * self.rate
        steps = int((target - sim_now) / self.dt + 1e-9)
        max_steps = max(1, int(round(2 * self.tick_period_s * self.rate / self.dt)))
        if steps <= max_steps:
            return max(steps, 0), 0.0
        slipped = (steps - max_steps) * self.dt
        self.slipped_s += slipped
        self.sim_start -= slipped
        return max_steps, slipped
