"""NewestReader (fma_msgs_py.newest_first): a 200 Hz stream read at a slower loop's tick from
the DDS history of a hidden taps node, newest first, with no executor dispatch per message."""
from __future__ import annotations

import time

import pytest
import rclpy
from nav_msgs.msg import Odometry
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.serialization import serialize_message

from fma_msgs_py import topics
from fma_msgs_py.newest_first import NewestReader


@pytest.fixture
def pair():
    context = rclpy.Context()
    rclpy.init(context=context)
    reader_node = Node('controller', namespace='/cf1', context=context)
    source = Node('source', context=context)
    pub = topics.create_publisher(source, topics.ESTIMATE_ODOM, vehicle='cf1')
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(reader_node)
    executor.add_node(source)
    yield reader_node, pub, executor
    executor.shutdown()
    reader_node.destroy_node()
    source.destroy_node()
    rclpy.try_shutdown(context=context)


def _now(node: Node):
    return lambda: node.get_clock().now().nanoseconds * 1e-9


def _estimate(sec: int) -> Odometry:
    msg = Odometry()
    msg.header.stamp.sec = sec
    return msg


def _stamps(reader: NewestReader, accept_from: int = 0) -> list[tuple[int, float]]:
    """(stamp sec, received) of what take() offers, newest first; accepts stamp <= accept_from."""
    seen: list[tuple[int, float]] = []

    def accept(data: bytes, received: float) -> bool:
        sec = int.from_bytes(data[4:8], 'little')
        seen.append((sec, received))
        return sec <= accept_from
    reader.take(accept)
    return seen


def _publish_and_wait(pub, executor, secs: list[int]) -> None:
    for s in secs:
        pub.publish(_estimate(s))
    time.sleep(0.2)                              # delivery into the reader's history
    executor.spin_once(timeout_sec=0.01)


def _wait_matched(pub, executor) -> None:
    deadline = time.monotonic() + 10.0
    while pub.get_subscription_count() < 1:
        assert time.monotonic() < deadline, 'the reader never matched the publisher'
        executor.spin_once(timeout_sec=0.02)


def test_newest_first_from_the_history_without_a_callback(pair):
    reader_node, pub, executor = pair
    reader = NewestReader(reader_node, topics.ESTIMATE_ODOM, _now(reader_node), depth=4,
                          vehicle='cf1')
    assert reader.polled
    assert '/cf1/estimate/odom' not in [s.topic_name for s in reader_node.subscriptions]
    _wait_matched(pub, executor)
    assert ('_controller_taps', '/cf1') in reader_node.get_node_names_and_namespaces()
    before = _now(reader_node)()
    _publish_and_wait(pub, executor, [1, 2, 3, 4, 5, 6])
    seen = _stamps(reader, accept_from=4)                 # 6 and 5 refused, 4 taken
    assert [s for s, _ in seen] == [6, 5, 4]              # depth 4: 1 and 2 are gone
    now = _now(reader_node)()
    assert all(before - 1.0 <= r <= now for _, r in seen)
    assert _stamps(reader) == []                          # taken once: the rest was dropped


def test_close_and_open_again(pair):
    reader_node, pub, executor = pair
    reader = NewestReader(reader_node, topics.ESTIMATE_ODOM, _now(reader_node), depth=1,
                          vehicle='cf1')
    _wait_matched(pub, executor)
    reader.close()
    _publish_and_wait(pub, executor, [7])
    assert _stamps(reader) == []
    reader.open()
    _wait_matched(pub, executor)
    _publish_and_wait(pub, executor, [8, 9])
    assert [s for s, _ in _stamps(reader, accept_from=99)] == [9]
    reader.clear()
    assert _stamps(reader) == []


def test_the_stamp_offset_used_above_is_the_cdr_layout():
    data = serialize_message(_estimate(42))
    assert int.from_bytes(data[4:8], 'little') == 42       # 4-byte encapsulation header first
