"""An in-test rclpy node that records topics and publishes/calls on behalf of a test."""
from __future__ import annotations

import threading
import time
from typing import Any, Callable

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node

from fma_msgs_py import topics


class Probe:
    """Spins its own node in a thread; ``records[topic]`` collects (wall time, msg)."""

    def __init__(self, name: str = 'test_probe') -> None:
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = Node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.records: dict[str, list[tuple[float, Any]]] = {}
        self.lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while not self._stop.is_set():
            self.executor.spin_once(timeout_sec=0.05)

    def record(self, spec: topics.TopicSpec, **names: str) -> str:
        topic = spec.name(**names) if names else spec.pattern
        self.records[topic] = []

        def store(msg: Any) -> None:
            with self.lock:
                self.records[topic].append((time.monotonic(), msg))
        qos = topics.qos_profile(spec.qos)
        qos.depth = max(qos.depth, 1000)    # a probe starved of CPU catches up, loses nothing
        self.node.create_subscription(topics.message_class(spec.msg_type), topic, store, qos)
        return topic

    def messages(self, topic: str) -> list[Any]:
        with self.lock:
            return [m for _, m in self.records[topic]]

    def publisher(self, spec: topics.TopicSpec, **names: str):
        return self.node.create_publisher(topics.message_class(spec.msg_type),
                                          spec.name(**names), topics.qos_profile(spec.qos))

    def wait_for(self, condition: Callable[[], bool], timeout: float, what: str,
                 poll: float = 0.05) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return
            time.sleep(poll)
        raise AssertionError(f'timed out after {timeout:g} s waiting for {what}')

    def call(self, srv_type: Any, name: str, request: Any, timeout: float = 10.0) -> Any:
        client = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=timeout):
            raise AssertionError(f'service {name} not available')
        future = client.call_async(request)
        self.wait_for(future.done, timeout, f'reply of {name}')
        return future.result()

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2.0)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
