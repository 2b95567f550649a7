"""Unit tests of the mocap model, the radio channels and the delay line."""
from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from fma_sim.core.delay_line import DelayLine
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.radio_link import ChannelSettings, RadioChannel


def test_delay_line_releases_in_order_after_latency():
    line: DelayLine[int] = DelayLine()
    line.push(0.3, 3)
    line.push(0.1, 1)
    line.push(0.1, 2)
    assert line.pop_due(0.05) == []
    assert line.pop_due(0.1) == [1, 2]
    assert line.pop_due(1.0) == [3]


def test_mocap_noise_levels_and_latency():
    model = MocapModel(MocapSettings(latency=0.01), np.random.default_rng(0))
    q = Rotation.from_euler('z', 30, degrees=True).as_quat()
    p = np.array([1.0, 2.0, 3.0])
    for k in range(3000):
        model.capture('cf1', k * 0.005, p, q)
    assert model.due(0.005) == []                       # nothing before capture + latency
    out = model.due(100.0)
    pos = np.array([s.position for s in out])
    assert pos.std(axis=0) == pytest.approx([1e-4] * 3, rel=0.1)
    angles = np.array([(Rotation.from_quat(q).inv() * Rotation.from_quat(s.quaternion)).as_rotvec()
                       for s in out])
    assert np.rad2deg(angles.std(axis=0)) == pytest.approx([0.1] * 3, rel=0.1)


def test_mocap_occlusion_outage_and_dropouts():
    model = MocapModel(MocapSettings(dropout_probability=0.2), np.random.default_rng(1))
    model.occluded = {'cf1'}
    assert not model.capture('cf1', 0.0, np.zeros(3), np.array([0, 0, 0, 1.0]))
    assert model.capture('cf2', 0.0, np.zeros(3), None) in (True, False)
    model.occluded = set()
    model.outage = True
    assert not model.capture('cf2', 0.0, np.zeros(3), None)
    model.outage = False
    kept = sum(model.capture('cf2', k * 0.005, np.zeros(3), None) for k in range(5000))
    assert kept / 5000 == pytest.approx(0.8, abs=0.02)
    with pytest.raises(ValueError, match='dropout_probability'):
        MocapSettings(dropout_probability=1.5).validate()


def test_radio_slots_commands_at_its_rate_with_latency():
    ch: RadioChannel[int] = RadioChannel('cmd', ChannelSettings(rate_hz=50.0, latency=0.004),
                                         np.random.default_rng(2))
    arrived = []
    for k in range(1, 1001):                             # 1 s offered at 1 kHz
        now = k * 0.001
        ch.offer(k)
        arrived += [(now, item) for item in ch.update(now)]
    assert len(arrived) == pytest.approx(50, abs=1)
    delays = [now - item * 0.001 for now, item in arrived]
    assert min(delays) == pytest.approx(0.004, abs=1.1e-3)


def test_radio_loss_and_channel_down():
    settings = ChannelSettings(rate_hz=100.0, latency=0.0, loss_probability=0.3)
    ch: RadioChannel[int] = RadioChannel('cmd', settings, np.random.default_rng(3))
    got = 0
    for k in range(1, 20001):
        ch.offer(k)
        got += len(ch.update(k * 0.001))
    assert got / 2000 == pytest.approx(0.7, abs=0.03)
    settings.down = True
    ch.offer(1)
    assert ch.update(30.0) == [] and ch.update(31.0) == []
    with pytest.raises(ValueError, match='loss probability'):
        ChannelSettings(loss_probability=-0.1).validate('command')
