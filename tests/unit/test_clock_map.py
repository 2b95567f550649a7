"""The recorder's receive-time -> sim-time map (fma_sim.bag.clock_map)."""
from __future__ import annotations

from fma_sim.bag.clock_map import ClockMap


def test_newest_clock_received_before_the_message() -> None:
    m = ClockMap()
    assert not m and m.at(5) is None
    for received, sim in ((100, 5_000_000), (200, 10_000_000), (300, 15_000_000)):
        m.add(received, sim)
    assert m
    assert m.at(99) == 5_000_000          # older than every sample kept: the oldest
    assert m.at(100) == 5_000_000
    assert m.at(250) == 10_000_000
    assert m.at(10**9) == 15_000_000


def test_keeps_only_the_recent_past() -> None:
    m = ClockMap(keep=8)
    for i in range(9):
        m.add(i, i * 10)
    assert m.received == [7, 8] and m.sim == [70, 80]
    assert m.at(7) == 70
