"""The sample bags under bags/ stay readable (by our reader and the independent mcap reader)
and still describe what they claim: a take-off to 1 m and a hover."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from fma_sim.bag.reader import bag_info, read_messages
from fma_sim.cli import flight_metrics as fm

BAG = Path(__file__).resolve().parents[2] / 'bags' / 'takeoff_hover'
TOPICS = {'/cf1/truth/odom', '/mocap/cf1/pose', '/cf1/cmd', '/cf1/setpoint',
          '/cf1/controller/reference', '/fma/events'}


def test_metadata_lists_the_recorded_topics():
    info = bag_info(BAG)
    assert info.version == 9 and info.storage == 'mcap'
    assert set(info.topics) == TOPICS
    assert info.topics['/cf1/truth/odom'].msgtype == 'nav_msgs/msg/Odometry'
    assert info.message_count == sum(t.count for t in info.topics.values())


def test_take_off_to_one_metre_and_hover():
    msgs = read_messages(BAG, ['/cf1/truth/odom', '/fma/events'])
    z = np.array([m.pose.pose.position.z for _, m in msgs['/cf1/truth/odom']])
    assert z[0] < 0.1 and abs(z[-100:].mean() - 1.0) < 0.03
    names = {s.name for _, m in msgs['/fma/events'] for s in m.status}
    assert {'mission/takeoff', 'mission/hover', 'arena/start'} <= names


def test_independent_mcap_reader_decodes_every_message():
    counts: dict[str, int] = {}
    with (BAG / 'takeoff_hover.mcap').open('rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            assert msg is not None
    info = bag_info(BAG)
    assert counts == {name: t.count for name, t in info.topics.items()}


def test_hover_error_of_the_sample_is_below_two_centimetres():
    msgs = read_messages(BAG, ['/cf1/truth/odom', '/cf1/setpoint', '/fma/events'])
    t = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in msgs['/cf1/truth/odom']]
    p = [[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
         for _, m in msgs['/cf1/truth/odom']]
    sp_t = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for _, m in msgs['/cf1/setpoint']]
    sp_p = [[m.pose.position.x, m.pose.position.y, m.pose.position.z]
            for _, m in msgs['/cf1/setpoint']]
    events = [(e.header.stamp.sec + e.header.stamp.nanosec * 1e-9, s.name, s.hardware_id)
              for _, e in msgs['/fma/events'] for s in e.status]
    phases = fm.phases_from_events(events)['cf1']
    m = fm.vehicle_metrics('cf1', t, p, sp_t, sp_p, [], np.zeros((0, 3)), phases)
    assert m.hover.samples > 400 and m.hover.rms_3d < 0.02


def test_blind_hover_sample_shows_the_p4_sequence():
    """bags/blind_hover_outage: mocap out at 8 s for 5 s -> blind hover 2 s, crash landing,
    motors off, hand-back when mocap returns (P4 §4.3), all on /fma/events."""
    bag = BAG.parent / 'blind_hover_outage'
    msgs = read_messages(bag, ['/fma/events', '/cf1/truth/odom'])
    seq = [(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, s.name.split('/')[1])
           for _, m in msgs['/fma/events'] for s in m.status if s.name.startswith('blind_hover/')]
    kinds = [k for _, k in seq]
    start = kinds.index('emergency_hover')
    assert kinds[start:start + 4] == ['emergency_hover', 'crash_landing', 'idle', 'normal']
    t = {k: s for s, k in seq[start:start + 4]}
    assert t['crash_landing'] - t['emergency_hover'] == pytest.approx(2.0, abs=2.5e-3)
    assert 8.0 < t['emergency_hover'] < 8.3 and 13.0 <= t['normal'] < 13.3
    z = [(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, m.pose.pose.position.z)
         for _, m in msgs['/cf1/truth/odom']]
    assert min(h for s, h in z if s > t['idle'] + 0.5) < 0.1        # on the floor, motors off


@pytest.mark.parametrize('bag', sorted(p.name for p in BAG.parent.iterdir()
                                       if (p / 'metadata.yaml').is_file()))
def test_every_sample_bag_is_in_sim_time(bag):
    """Log times on the arena's clock (seconds from 0), never wall time."""
    info = bag_info(BAG.parent / bag)
    assert info.custom_data.get('fma.time_base') == 'sim', bag
    assert 0 <= info.start_ns < 3_600 * 10**9, bag
