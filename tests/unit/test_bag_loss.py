"""Loss counting from DDS publication sequence numbers (fma_sim.bag.loss)."""
from __future__ import annotations

import numpy as np

from fma_sim.bag.loss import LossCounter, SequenceTracker


def test_one_writer_gaps_are_counted_exactly() -> None:
    t = SequenceTracker()
    for s in [1, 2, 3, 7, 8, 10]:
        t.add(s)
    assert (t.lost, t.received, t.streams, t.before_start) == (4, 6, 1, 0)


def test_a_stream_joined_late_is_not_loss() -> None:
    t = SequenceTracker()
    for s in [40, 41, 43]:
        t.add(s)
    assert (t.lost, t.before_start) == (1, 39)


def test_interleaved_writers_at_the_same_rate() -> None:
    """Three writers numbering in step (1 Hz diagnostics of three nodes): lost samples of
    any of them add up exactly, even though every number arrives three times."""
    rng = np.random.default_rng(3)
    sent = {w: list(range(1, 201)) for w in 'abc'}
    kept = {w: [s for s in seqs if rng.random() > 0.1] for w, seqs in sent.items()}
    arrivals = sorted(((s + 0.3 * k, s) for k, w in enumerate('abc') for s in kept[w]))
    t = SequenceTracker()
    for _, s in arrivals:
        t.add(s)
    # a writer that lost its own first samples looks like one that started late
    first_missing = sum(min(kept[w]) - 1 for w in 'abc')
    assert t.streams == 3
    assert t.lost + t.before_start == sum(200 - len(kept[w]) for w in 'abc')
    assert t.before_start == first_missing


def test_restarted_writer_is_a_new_stream() -> None:
    t = SequenceTracker()
    for s in [1, 2, 3, 4, 5, 1, 2, 4]:           # a node restarted after 5, then lost 3
        t.add(s)
    assert (t.streams, t.lost) == (2, 1)


def test_counter_per_topic_and_missing_numbers() -> None:
    c = LossCounter()
    for s in (1, 3):
        c.add('/a', s)
    c.add('/b', None)                            # an RMW without sequence numbers: no claim
    assert c.lost() == {'/a': 1, '/b': 0} and c.total_lost == 1
