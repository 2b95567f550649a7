"""Replay schedule: timing at a rate, start offset, topic choice, remaps, loops, QoS, errors."""
from __future__ import annotations

import pytest

from fma_sim.bag import BagWriter, QosSpec
from fma_sim.bag.playback import (Playback, PlaybackError, PlaybackOptions, parse_remaps,
                                  publisher_qos)
from fma_sim.bag.source import BagSource
from test_bag_roundtrip import EVENTS, POSE, event_cdr, pose_cdr


@pytest.fixture
def source(tmp_path):
    bag = BagWriter(tmp_path / 'b')
    bag.add_topic('/mocap/cf1/pose', POSE, [QosSpec(reliability=2)])
    bag.add_topic('/fma/events', EVENTS, [QosSpec(reliability=1, durability=1, depth=100)])
    for i in range(11):                                   # 10 Hz for 1 s, from t = 5 s
        bag.write('/mocap/cf1/pose', 5_000_000_000 + i * 100_000_000, pose_cdr(5 + i / 10, i))
    bag.write('/fma/events', 5_500_000_000, event_cdr('inject/mocap_dropout', 'cf1'))
    bag.close()
    return BagSource(tmp_path / 'b')


def test_due_times_follow_the_log_times_scaled_by_the_rate(source):
    items = list(Playback(source, PlaybackOptions(rate=2.0)))
    assert len(items) == 12
    poses = [(due, ns) for due, ns, topic, _ in items if topic == '/mocap/cf1/pose']
    assert [round(d, 6) for d, _ in poses] == [round(i * 0.05, 6) for i in range(11)]
    event = [due for due, _, topic, _ in items if topic == '/fma/events']
    assert event == [pytest.approx(0.25)]


def test_start_offset_topics_and_remap(source):
    pb = Playback(source, PlaybackOptions(start_offset_s=0.55, topics=['/mocap/cf1/pose'],
                                          remap={'/mocap/cf1/pose': '/replayed/pose'}))
    items = list(pb)
    assert {t for _, _, t, _ in items} == {'/replayed/pose'}
    assert len(items) == 5 and items[0][0] == pytest.approx(0.05)
    assert pb.bag_time_ns(0.0) == 5_550_000_000
    excluded = Playback(source, PlaybackOptions(exclude='^/fma/'))
    assert set(excluded.topics) == {'/mocap/cf1/pose'}


def test_loop_repeats_after_the_bag_duration(source):
    pb = iter(Playback(source, PlaybackOptions(loop=True, topics=['/mocap/cf1/pose'])))
    first = [next(pb) for _ in range(22)]
    assert first[11][0] == pytest.approx(1.0, abs=2e-3)        # second pass starts at the end
    assert first[11][3] == first[0][3]


def test_bad_options_are_refused_with_the_reason(source):
    with pytest.raises(PlaybackError, match='not in the bag: /nope'):
        Playback(source, PlaybackOptions(topics=['/nope']))
    with pytest.raises(PlaybackError, match='rate must be > 0'):
        Playback(source, PlaybackOptions(rate=0.0))
    with pytest.raises(PlaybackError, match='expected /old/topic:=/new/topic'):
        parse_remaps(['/a=/b'])
    assert parse_remaps(['/a:=/b']) == {'/a': '/b'}


def test_publisher_qos_keeps_the_recorded_offer(source):
    pose = publisher_qos(source.topics['/mocap/cf1/pose'].offered_qos)
    events = publisher_qos(source.topics['/fma/events'].offered_qos)
    assert (pose.reliable, pose.transient_local) == (False, False)
    assert (events.reliable, events.transient_local, events.depth) == (True, True, 100)
    assert publisher_qos([]).reliable
