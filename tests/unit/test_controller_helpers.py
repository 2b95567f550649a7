"""The controller node's ROS-free helpers: the idle timer of ``sleep_when_idle`` and the
newest-first buffer of raw estimates."""
from __future__ import annotations

from fma_msgs_py.newest_first import NewestFirst
from fma_planner.idle_sleep import IdleTimer


def test_idle_timer_sleeps_after_the_idle_time_and_restarts_on_a_clock_jump():
    t = IdleTimer(1.0)
    assert not t.update(0.0, True) and not t.update(0.99, True) and t.update(1.0, True)
    assert not t.update(1.5, False) and not t.update(2.0, True) and t.update(3.0, True)
    assert not t.update(0.5, True)                      # clock went back: count from there
    assert not IdleTimer(0.0).update(100.0, True)       # 0 = never


def test_newest_first_hands_out_newest_until_accepted_and_keeps_at_most_depth():
    now = iter(range(100))
    buf = NewestFirst(lambda: float(next(now)), depth=3)
    for b in (b'a', b'b', b'c', b'd'):
        buf.keep(b)
    seen = []
    buf.take(lambda data, t: seen.append((data, t)) or data == b'c')
    assert seen == [(b'd', 3.0), (b'c', 2.0)]           # b'a' fell out, b'b' never looked at
    buf.take(lambda data, t: seen.append(data))
    assert len(seen) == 2                                # emptied by the first take
