"""A minimal Foxglove WebSocket client (protocol ``foxglove.sdk.v1``) on ``websockets``.

It reads the server's channel advertisements, subscribes to chosen topics and yields
decoded messages. What the tests and the CPU benchmark use to watch the live scene;
the Foxglove app speaks the same protocol.
"""
from __future__ import annotations

import base64
import json
import struct
import time
from dataclasses import dataclass
from typing import Any, Iterator

from websockets.sync.client import ClientConnection, connect

from fma_sim.viz.decode import decode

SUBPROTOCOLS = ['foxglove.sdk.v1', 'foxglove.websocket.v1']
OP_MESSAGE_DATA, OP_TIME = 1, 2


@dataclass(frozen=True)
class Advertised:
    id: int
    topic: str
    encoding: str
    schema_name: str
    schema: bytes
    schema_encoding: str


@dataclass(frozen=True)
class Received:
    topic: str
    schema_name: str
    log_time_ns: int
    message: dict[str, Any]
    size: int
    received_at: float = 0.0        # time.monotonic() when the frame arrived


class FoxgloveClient:
    """Connect, subscribe, receive. Use as a context manager."""

    def __init__(self, url: str, timeout: float = 10.0) -> None:
        self._connection = connect(url, subprotocols=SUBPROTOCOLS, open_timeout=timeout,
                                   max_size=None)
        self.ws: ClientConnection = self._connection.__enter__()
        self.channels: dict[int, Advertised] = {}
        self.server_info: dict[str, Any] = {}
        self.server_time_ns: int | None = None
        self._subs: dict[int, Advertised] = {}
        self._next_sub = 1

    def __enter__(self) -> FoxgloveClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        self._connection.__exit__(None, None, None)

    def _handle_text(self, text: str) -> None:
        msg = json.loads(text)
        op = msg.get('op')
        if op == 'serverInfo':
            self.server_info = msg
        elif op == 'advertise':
            for c in msg.get('channels', []):
                raw = c.get('schema', '')
                enc = c.get('schemaEncoding', '')
                data = base64.b64decode(raw) if enc == 'protobuf' else raw.encode()
                self.channels[c['id']] = Advertised(c['id'], c['topic'], c['encoding'],
                                                    c.get('schemaName', ''), data, enc)
        elif op == 'unadvertise':
            for cid in msg.get('channelIds', []):
                self.channels.pop(cid, None)

    def wait_for_topics(self, topics: list[str], timeout: float = 10.0) -> dict[str, Advertised]:
        """Read until every topic is advertised; returns topic -> channel."""
        deadline = time.monotonic() + timeout
        while True:
            have = {c.topic: c for c in self.channels.values()}
            if all(t in have for t in topics):
                return {t: have[t] for t in topics}
            left = deadline - time.monotonic()
            if left <= 0:
                missing = sorted(set(topics) - set(have))
                raise TimeoutError(f'not advertised within {timeout:g} s: {", ".join(missing)} '
                                   f'(advertised: {", ".join(sorted(have)) or "none"})')
            try:
                frame = self.ws.recv(timeout=left)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                self._handle_text(frame)

    def subscribe(self, topics: list[str], timeout: float = 10.0) -> None:
        chans = self.wait_for_topics(topics, timeout)
        subs = []
        for topic in topics:
            sid = self._next_sub
            self._next_sub += 1
            self._subs[sid] = chans[topic]
            subs.append({'id': sid, 'channelId': chans[topic].id})
        self.ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))

    def messages(self, duration: float, decode_payload: bool = True) -> Iterator[Received]:
        """Messages of the subscribed topics for ``duration`` seconds (wall)."""
        deadline = time.monotonic() + duration
        while (left := deadline - time.monotonic()) > 0:
            try:
                frame = self.ws.recv(timeout=left)
            except TimeoutError:
                return
            if isinstance(frame, str):
                self._handle_text(frame)
                continue
            if frame[0] == OP_TIME and len(frame) >= 9:
                self.server_time_ns = struct.unpack_from('<Q', frame, 1)[0]
                continue
            if frame[0] != OP_MESSAGE_DATA or len(frame) < 13:
                continue
            sid, log_time = struct.unpack_from('<IQ', frame, 1)
            chan = self._subs.get(sid)
            if chan is None:
                continue
            payload = frame[13:]
            body = (decode(chan.encoding, chan.schema_name, chan.schema, payload)
                    if decode_payload else {})
            yield Received(chan.topic, chan.schema_name, log_time, body, len(payload),
                           time.monotonic())
