"""fma_sim.bag: write a bag, read it back with rosbags and with the independent mcap reader."""
from __future__ import annotations

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from fma_sim.bag import BagWriter, QosSpec, bag_info, read_messages
from fma_sim.bag.reader import BagError
from fma_sim.bag.types import typestore
from fma_sim.bag.writer import SIM_END, SIM_START, WALL_END, WALL_START

POSE = 'geometry_msgs/msg/PoseStamped'
EVENTS = 'diagnostic_msgs/msg/DiagnosticArray'


def pose_cdr(stamp_s: float, x: float) -> bytes:
    store = typestore()
    T = store.types
    msg = T[POSE](header=T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=int(stamp_s), nanosec=int(stamp_s % 1 * 1e9)),
        frame_id='map'),
        pose=T['geometry_msgs/msg/Pose'](position=T['geometry_msgs/msg/Point'](x=x, y=2.0, z=3.0),
                                          orientation=T['geometry_msgs/msg/Quaternion'](
                                              x=0.0, y=0.0, z=0.0, w=1.0)))
    return bytes(store.serialize_cdr(msg, POSE))


def event_cdr(name: str, vehicle: str) -> bytes:
    store = typestore()
    T = store.types
    status = T['diagnostic_msgs/msg/DiagnosticStatus'](level=0, name=name, message='',
                                                      hardware_id=vehicle, values=[])
    msg = T[EVENTS](header=T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=1, nanosec=0), frame_id=''), status=[status])
    return bytes(store.serialize_cdr(msg, EVENTS))


def write_sample(path):
    bag = BagWriter(path)
    bag.add_topic('/mocap/cf1/pose', POSE, [QosSpec(reliability=2, durability=2)])
    bag.add_topic('/fma/events', EVENTS, [QosSpec(reliability=1, durability=1, depth=100),
                                          QosSpec(reliability=1, durability=1)])
    bag.add_topic('/mocap/cf1/pose', POSE)          # second add is a no-op
    for i in range(50):
        sim_ns = 1_000_000_000 + i * 5_000_000
        bag.write('/mocap/cf1/pose', sim_ns, pose_cdr(sim_ns * 1e-9, float(i)))
        bag.span.add(10**18 + i * 10_000_000, sim_ns)        # wall runs at half speed
    bag.write('/fma/events', 1_000_000_000, event_cdr('mission/hover', 'cf1'))
    return bag.close()


def test_round_trip_with_rosbags_reader(tmp_path):
    counts = write_sample(tmp_path / 'bag')
    assert counts == {'/mocap/cf1/pose': 50, '/fma/events': 1}
    data = read_messages(tmp_path / 'bag')
    poses = data['/mocap/cf1/pose']
    assert [m.pose.position.x for _, m in poses] == [float(i) for i in range(50)]
    assert poses[3][0] == 1_015_000_000
    assert poses[3][1].header.stamp.nanosec == 15_000_000 and poses[3][1].header.frame_id == 'map'
    event = data['/fma/events'][0][1].status[0]
    assert (event.name, event.hardware_id) == ('mission/hover', 'cf1')
    assert list(read_messages(tmp_path / 'bag', ['/fma/events'])) == ['/fma/events']
    assert read_messages(tmp_path / 'bag', ['/nothing']) == {}


def test_independent_mcap_reader_decodes_the_bag(tmp_path):
    write_sample(tmp_path / 'bag')
    with open(tmp_path / 'bag' / 'bag.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert {s.encoding for s in summary.schemas.values()} == {'ros2msg'}
        decoded = [(c.topic, m.log_time, d) for _, c, m, d in reader.iter_decoded_messages()]
    xs = [d.pose.position.x for topic, _, d in decoded if topic == '/mocap/cf1/pose']
    assert xs == [float(i) for i in range(50)]
    assert [d.status[0].name for t, _, d in decoded if t == '/fma/events'] == ['mission/hover']


def test_metadata_has_what_ros2_bag_info_needs(tmp_path):
    write_sample(tmp_path / 'bag')
    meta = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    info = meta['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['relative_file_paths'] == ['bag.mcap']
    assert info['message_count'] == 51
    assert info['starting_time']['nanoseconds_since_epoch'] == 1_000_000_000
    assert info['duration']['nanoseconds'] == 49 * 5_000_000
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    pose = topics['/mocap/cf1/pose']
    assert pose['message_count'] == 50
    assert pose['topic_metadata']['type'] == POSE
    assert pose['topic_metadata']['serialization_format'] == 'cdr'
    assert pose['topic_metadata']['type_description_hash'].startswith('RIHS01_')
    qos = pose['topic_metadata']['offered_qos_profiles']
    assert qos[0]['reliability'] == 'best_effort' and qos[0]['durability'] == 'volatile'
    assert qos[0]['deadline'] == {'sec': 9223372036, 'nsec': 854775807}   # rosbag2's infinite
    ev = topics['/fma/events']['topic_metadata']['offered_qos_profiles']
    assert len(ev) == 2 and ev[0]['durability'] == 'transient_local' and ev[0]['depth'] == 100
    assert info['files'][0]['message_count'] == 51
    custom = info['custom_data']
    assert int(custom[SIM_START]) == 1_000_000_000 and int(custom[SIM_END]) == 1_245_000_000
    assert int(custom[WALL_END]) - int(custom[WALL_START]) == 490_000_000


def test_bag_info_gives_topics_and_the_real_time_factor(tmp_path):
    write_sample(tmp_path / 'bag')
    info = bag_info(tmp_path / 'bag')
    assert info.version == 9 and info.message_count == 51
    assert info.topics['/fma/events'].count == 1
    assert info.topics['/mocap/cf1/pose'].offered_qos[0]['reliability'] == 'best_effort'
    assert info.sim_duration_s == pytest.approx(0.245)
    assert info.real_time_factor == pytest.approx(0.5)


def test_the_span_ends_at_the_last_sim_time_not_at_the_shutdown_tail():
    from fma_sim.bag.writer import TimeSpan
    span = TimeSpan()
    span.add(5_000, None)                          # wall-time message: not part of the span
    for i in range(11):                            # 10 ms of sim time in 20 ms of wall time
        span.add(10_000_000 + 2_000_000 * i, 1_000_000 * i)
    span.add(900_000_000, 10_000_000)              # shutdown: sim time stands, wall goes on
    span.add(950_000_000, 4_000_000)               # a late message with an older sim time
    assert (span.wall_start, span.wall_end) == (10_000_000, 30_000_000)
    assert (span.sim_start, span.sim_end) == (0, 10_000_000)


def test_writer_refuses_existing_output_and_reader_reports_bad_bags(tmp_path):
    (tmp_path / 'taken').mkdir()
    with pytest.raises(FileExistsError, match='exists already'):
        BagWriter(tmp_path / 'taken')
    with pytest.raises(BagError, match='no metadata.yaml'):
        bag_info(tmp_path / 'taken')
    with pytest.raises(BagError, match='no such bag'):
        read_messages(tmp_path / 'missing')
    bag = BagWriter(tmp_path / 'b')
    with pytest.raises(KeyError, match='no message definition'):
        bag.add_topic('/x', 'no_such_pkg/msg/Thing')
    bag.close()
    assert bag_info(tmp_path / 'b').real_time_factor is None


def test_types_outside_the_jazzy_store_are_read_from_msg_files(tmp_path, monkeypatch):
    share = tmp_path / 'prefix' / 'share' / 'fma_test_msgs' / 'msg'
    share.mkdir(parents=True)
    (share / 'Sample.msg').write_text('float64 value\nstring label\n')
    monkeypatch.setenv('AMENT_PREFIX_PATH', str(tmp_path / 'prefix'))
    bag = BagWriter(tmp_path / 'b')
    bag.add_topic('/s', 'fma_test_msgs/msg/Sample')
    store = typestore()
    msg = store.types['fma_test_msgs/msg/Sample'](value=np.float64(2.5), label='x')
    bag.write('/s', 5, bytes(store.serialize_cdr(msg, 'fma_test_msgs/msg/Sample')))
    bag.close()
    assert read_messages(tmp_path / 'b')['/s'][0][1].value == 2.5
