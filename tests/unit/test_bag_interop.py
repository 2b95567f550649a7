"""Interop: bags written by rosbags (as ros2 bag record does) and by the mcap + mcap-ros2
writers are read by fma; fma's bags are read by rosbags' own reader."""
from __future__ import annotations

from mcap_ros2.writer import Writer as McapRos2Writer
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from fma_sim.bag import bag_info, read_messages
from fma_sim.bag.playback import Playback, PlaybackOptions
from fma_sim.bag.source import BagSource
from fma_sim.bag.types import typestore
from test_bag_roundtrip import POSE, pose_cdr, write_sample


def rosbags_bag(path, n: int = 20):
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection('/mocap/cf1/pose', POSE, typestore=typestore())
        for i in range(n):
            w.write(conn, 1_000_000_000 + i * 5_000_000, pose_cdr(1 + i * 0.005, float(i)))


def mcap_ros2_file(path, n: int = 20):
    msgdef = typestore().generate_msgdef(POSE, ros_version=2)[0]
    with path.open('wb') as f:
        w = McapRos2Writer(f)
        schema = w.register_msgdef(POSE, msgdef)
        for i in range(n):
            t = 1_000_000_000 + i * 5_000_000
            w.write_message('/mocap/cf1/pose', schema, {
                'header': {'stamp': {'sec': 1, 'nanosec': i * 5_000_000}, 'frame_id': 'map'},
                'pose': {'position': {'x': float(i), 'y': 0.0, 'z': 1.0},
                         'orientation': {'x': 0.0, 'y': 0.0, 'z': 0.0, 'w': 1.0}}},
                log_time=t, publish_time=t)
        w.finish()


def test_a_rosbags_written_bag_is_read_and_scheduled(tmp_path):
    rosbags_bag(tmp_path / 'rb')
    info = bag_info(tmp_path / 'rb', verify=True)
    assert info.recovery is None and info.topics['/mocap/cf1/pose'].count == 20
    xs = [m.pose.position.x for _, m in read_messages(tmp_path / 'rb')['/mocap/cf1/pose']]
    assert xs == [float(i) for i in range(20)]
    assert len(list(Playback(BagSource(tmp_path / 'rb'), PlaybackOptions()))) == 20


def test_an_mcap_ros2_file_without_metadata_is_read_as_a_complete_bag(tmp_path):
    (tmp_path / 'm').mkdir()
    mcap_ros2_file(tmp_path / 'm' / 'flight.mcap')
    for path in (tmp_path / 'm', tmp_path / 'm' / 'flight.mcap'):
        source = BagSource(path)
        assert source.recovery is None and source.topics['/mocap/cf1/pose'].count == 20
        data = read_messages(path)['/mocap/cf1/pose']
        assert [m.pose.position.x for _, m in data] == [float(i) for i in range(20)]


def test_rosbags_reader_reads_an_fma_bag(tmp_path):
    write_sample(tmp_path / 'bag')
    with Reader(tmp_path / 'bag') as reader:
        assert {c.topic for c in reader.connections} == {'/mocap/cf1/pose', '/fma/events'}
        assert sum(1 for _ in reader.messages()) == 51
