"""The arena's live pacing (fma_sim.core.pacing): make up short stalls, give up long ones."""
from __future__ import annotations

import pytest

from fma_sim.core.pacing import RealTimePacer

DT = 1 / 800
TICK = 0.005


def run(pacer: RealTimePacer, ticks: list[float]) -> tuple[float, list[int]]:
    """Tick at the given wall times from sim time 0; (sim time reached, steps per tick)."""
    sim, steps = 0.0, []
    for wall in ticks:
        n, _ = pacer.steps_due(wall, sim)
        sim += n * DT
        steps.append(n)
    return sim, steps


def test_on_schedule_one_tick_of_steps_per_tick() -> None:
    pacer = RealTimePacer(1.0, TICK, DT)
    sim, steps = run(pacer, [TICK * (i + 1) for i in range(200)])
    assert steps == [4] * 200
    assert sim == pytest.approx(1.0)
    assert pacer.slipped_s == 0.0


def test_short_stall_is_made_up_at_twice_the_rate() -> None:
    pacer = RealTimePacer(1.0, TICK, DT, catch_up_s=0.1)
    walls = [TICK * (i + 1) for i in range(10)] + [0.05 + 0.03 + TICK * i for i in range(40)]
    sim, steps = run(pacer, walls)
    assert max(steps) == 8                         # never more than two ticks' worth at once
    assert pacer.slipped_s == 0.0
    assert sim == pytest.approx(walls[-1], abs=DT)  # back on the wall schedule


def test_long_stall_slips_what_is_beyond_the_window() -> None:
    pacer = RealTimePacer(1.0, TICK, DT, catch_up_s=0.1)
    walls = [TICK, 2 * TICK, 0.5 + 2 * TICK] + [0.5 + TICK * (i + 3) for i in range(60)]
    sim, _ = run(pacer, walls)
    assert pacer.slipped_s == pytest.approx(0.4, abs=DT)
    assert sim == pytest.approx(walls[-1] - pacer.slipped_s, abs=DT)


def test_no_window_slips_beyond_two_ticks() -> None:
    pacer = RealTimePacer(1.0, TICK, DT, catch_up_s=0.0)
    n, slipped = pacer.steps_due(0.03, 0.0)       # 24 steps owed, 8 run, 16 given up
    assert (n, slipped) == (8, pytest.approx(16 * DT))


def test_rate_scales_the_schedule() -> None:
    pacer = RealTimePacer(2.0, TICK, DT)
    sim, steps = run(pacer, [TICK * (i + 1) for i in range(100)])
    assert steps == [8] * 100 and sim == pytest.approx(1.0)


@pytest.mark.parametrize('kwargs', [{'tick_period_s': 0.0}, {'dt': -1.0}, {'catch_up_s': -0.1}])
def test_bad_settings_are_refused(kwargs: dict) -> None:
    args = {'rate': 1.0, 'tick_period_s': TICK, 'dt': DT} | kwargs
    with pytest.raises(ValueError, match='RealTimePacer'):
        RealTimePacer(**args)
