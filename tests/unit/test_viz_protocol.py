"""Which Foxglove clients the viz server accepts: the SDK's subprotocol ``foxglove.sdk.v1`` only.

A real foxglove-sdk server in this process (no ROS graph needed); clients are ``websockets``.
"""
from __future__ import annotations

import json

import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from fma_sim.viz.channels import SceneChannels, start_server


@pytest.fixture
def server():
    srv = start_server(SceneChannels(['cf1']), '127.0.0.1', 0)
    try:
        yield f'ws://127.0.0.1:{srv.port}'
    finally:
        srv.stop()


def test_a_client_offering_foxglove_sdk_v1_connects(server):
    with connect(server, subprotocols=['foxglove.sdk.v1'], open_timeout=10) as ws:
        assert ws.subprotocol == 'foxglove.sdk.v1'
        info = json.loads(ws.recv(timeout=10))
        assert info['op'] == 'serverInfo' and info['name'] == 'fma arena'


@pytest.mark.parametrize('offered', [['foxglove.websocket.v1'], None],
                         ids=['classic-protocol-only', 'no-subprotocol'])
def test_a_client_offering_only_the_classic_protocol_is_refused_with_400(server, offered):
    with pytest.raises(InvalidStatus) as info:
        with connect(server, subprotocols=offered, open_timeout=10):
            pass
    response = info.value.response
    assert response.status_code == 400
    assert b'Missing expected sec-websocket-protocol header' in response.body
