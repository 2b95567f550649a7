"""Services between the nodes of a lockstep graph, counted by the barrier like topics.

A request and its response travel over DDS like any message, outside the executor's order
once the barrier's own messages go over datagrams (``lockstep_protocol.Channel``): so they are
counted too. For the barrier a service ``/a/b`` is two topics: ``rq:/a/b`` (a client's
requests; the server "subscribes") and ``rr:/a/b`` (the server's responses; the client
"subscribes"). Both ends are real rclpy objects on the member's never-spun readers node, so
``ros2 service call`` still reaches the server (an outside request is handed over by its
publication time, as an outside message is); the member takes them round by round:

- :class:`LockstepService` takes the requests the go counts, calls the node's callback and
  sends the response (counted under ``rr:``);
- :class:`LockstepClient` counts ``call_async`` under ``rq:`` and takes the responses the go
  counts, completing the future (its done callbacks run then, inside the round).

The server cannot tell a graph client's request from an outside one, so it counts every
response; a client takes at most as many responses as it has requests pending (the rest were
not for it).
"""
from __future__ import annotations

import struct
from typing import Any, Callable

REQUEST, RESPONSE = 'rq:', 'rr:'


def is_service_key(topic: str) -> bool:
    """True for the barrier's ``rq:`` / ``rr:`` keys (not ROS topic names)."""
    return topic.startswith((REQUEST, RESPONSE))


_TOKEN = struct.Struct('<qq')        # (sequence number, source timestamp): a batch sort key


class _Unmatched:
    """The publisher side of a service key in the hello: its matching is not checked (a
    client asks ``service_is_ready`` before it calls)."""

    def get_subscription_count(self) -> int:
        return -1


class _Counted:
    """What :meth:`LockstepMember._dispatch` needs of a subscription (see LockstepSubscription)."""

    raw = True

    def __init__(self, member: Any, key: str, index: int) -> None:
        self.member, self.topic_name, self.index = member, key, index
        self.active = True
        self.base = member.last_totals.get(key, 0) if member.started else 0
        self.joined_late = member.started
        self.taken = 0
        self._held: dict[bytes, tuple] = {}

    def publisher_count(self) -> int:
        return -1

    def _hold(self, sequence: int, stamp: int, item: tuple) -> tuple[int, bytes, int]:
        token = _TOKEN.pack(sequence, stamp)
        self._held[token] = item
        return sequence, token, stamp

    def destroy(self) -> None:
        self.active = False


class LockstepService(_Counted):
    def __init__(self, member: Any, srv_type: type, name: str, callback: Callable,
                 qos: Any, index: int) -> None:
        super().__init__(member, REQUEST + name, index)
        self.srv_type, self.srv_name, self.user_callback = srv_type, name, callback
        self.service = member.taps.create_service(srv_type, name, _never_called, qos_profile=qos)
        self.reply_key = RESPONSE + name
        member.publishers.setdefault(self.reply_key, []).append(_Unmatched())

    def take(self) -> tuple[int, bytes, int] | None:
        with self.service.handle:
            request, header = self.service.handle.service_take_request(self.srv_type.Request)
        if header is None:
            return None
        return self._hold(header.request_id.sequence_number, header.source_timestamp,
                          (request, header))

    def callback(self, token: bytes) -> None:
        request, header = self._held.pop(token)
        response = self.user_callback(request, self.srv_type.Response())
        self.service.send_response(response, header)
        sent = self.member.sent
        sent[self.reply_key] = sent.get(self.reply_key, 0) + 1


class LockstepClient(_Counted):
    def __init__(self, member: Any, srv_type: type, name: str, qos: Any, index: int) -> None:
        super().__init__(member, RESPONSE + name, index)
        self.srv_type = srv_type
        self.client = member.taps.create_client(srv_type, name, qos_profile=qos)
        self.request_key = REQUEST + name
        member.publishers.setdefault(self.request_key, []).append(_Unmatched())
        self._pending = 0

    # --- what the node calls (rclpy.client.Client's API as fma's nodes use it) ---------------
    @property
    def srv_name(self) -> str:
        return self.client.srv_name

    def service_is_ready(self) -> bool:
        return self.client.service_is_ready()

    def wait_for_service(self, timeout_sec: float | None = None) -> bool:
        return self.client.wait_for_service(timeout_sec)

    def call_async(self, request: Any) -> Any:
        future = self.client.call_async(request)
        sent = self.member.sent
        sent[self.request_key] = sent.get(self.request_key, 0) + 1
        self._pending += 1
        return future

    # --- what the member calls --------------------------------------------------------------
    def wanted(self, want: int) -> int:
        """Responses to take of the ``want`` the totals count: only its own are for it."""
        return min(want, self._pending)

    def take(self) -> tuple[int, bytes, int] | None:
        with self.client.handle:
            header, response = self.client.handle.take_response(self.srv_type.Response)
        if header is None:
            return None
        return self._hold(header.request_id.sequence_number, header.source_timestamp,
                          (header, response))

    def callback(self, token: bytes) -> None:
        header, response = self._held.pop(token)
        self._pending = max(0, self._pending - 1)    # answered, whether still wanted or not
        try:
            future = self.client.get_pending_request(header.request_id.sequence_number)
        except KeyError:
            return                               # cancelled by the node
        future.set_result(response)              # no executor: its callbacks run now

    def destroy(self) -> None:
        super().destroy()
        self.member.taps.destroy_client(self.client)


def _never_called(_request: Any, _response: Any) -> Any:  # pragma: no cover
    raise RuntimeError('a lockstep service was dispatched by an executor')
