"""Per-vehicle faults: fault plans with --vehicle, per-body values, the radio and mocap cores."""
from __future__ import annotations

import re

import numpy as np
import pytest

from fma_sim.cli import faults as fl
from fma_sim.core.body_values import format_body_probabilities, parse_body_probabilities
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.radio_link import ChannelSettings, RadioChannel

MOCAP = {'vehicles': ['cf1', 'cf2', 'cf3'], 'points': [''], 'occluded': [''], 'outage': False,
         'dropout_probability': 0.0, 'dropout_bodies': ['cf3:0.1']}
RADIO = {'vehicles': ['cf1', 'cf2', 'cf3'], 'command_down': False, 'data_down': False,
         'command_loss_probability': 0.0, 'data_loss_probability': 0.0,
         'command_down_vehicles': ['cf1'], 'data_down_vehicles': [''],
         'command_loss_vehicles': [''], 'data_loss_vehicles': None}


def test_mocap_outage_of_one_vehicle_occludes_it_only():
    f = fl.plan_fault('mocap-outage', MOCAP, vehicles=['cf2'])
    assert f.start == {'occluded': ['cf2']} and f.restore == {'occluded': ['']}
    assert f.vehicles == ('cf2',) and f.kind == 'mocap_outage'
    assert fl.plan_fault('mocap-outage', MOCAP).start == {'outage': True}


def test_mocap_loss_of_one_vehicle_sets_its_own_probability():
    f = fl.plan_fault('mocap-loss', MOCAP, vehicles=['cf2'], probability=0.5)
    assert f.start == {'dropout_bodies': ['cf2:0.5', 'cf3:0.1']}
    assert f.restore == {'dropout_bodies': ['cf3:0.1']}
    with pytest.raises(fl.FaultError, match="unknown vehicle 'cf7'"):
        fl.plan_fault('mocap-loss', MOCAP, vehicles=['cf7'], probability=0.5)


def test_radio_faults_of_one_vehicle_use_its_own_link():
    f = fl.plan_fault('radio-dropout', RADIO, vehicles=['cf3'], channel='both')
    assert f.start == {'command_down_vehicles': ['cf1', 'cf3'], 'data_down_vehicles': ['cf3']}
    assert f.restore == {'command_down_vehicles': ['cf1'], 'data_down_vehicles': ['']}
    loss = fl.plan_fault('radio-loss', RADIO, vehicles=['cf2'], probability=0.25, channel='data')
    assert loss.start == {'data_loss_vehicles': ['cf2:0.25']}
    assert loss.restore == {'data_loss_vehicles': ['']}
    assert fl.plan_fault('radio-dropout', RADIO).start == {'command_down': True}


def test_body_values_parse_and_refuse_bad_entries():
    assert parse_body_probabilities(['cf2:0.3', '', 'cf1:1'], ['cf1', 'cf2'], 'x') == {
        'cf2': 0.3, 'cf1': 1.0}
    assert format_body_probabilities({'cf2': 0.3, 'cf1': 1.0}) == ['cf1:1', 'cf2:0.3']
    assert format_body_probabilities({}) == ['']
    for entry, message in (('cf2', 'expected <name>:<probability>'), ('cf9:0.1', "unknown 'cf9'"),
                           ('cf2:x', "'x' is not a number"), ('cf2:1.5', 'must be in [0, 1]'),
                           ('cf2:nan', 'must be in [0, 1]')):
        with pytest.raises(ValueError, match=re.escape(message)):
            parse_body_probabilities([entry], ['cf1', 'cf2'], 'dropout_bodies')


def test_one_radio_link_down_or_lossy_leaves_the_others_alone():
    settings = ChannelSettings(rate_hz=50.0, latency=0.0)
    rng = np.random.default_rng(0)
    links = {v: RadioChannel(v, settings, rng) for v in ('cf1', 'cf2', 'cf3')}
    links['cf2'].down = True
    links['cf3'].loss_probability = 0.5
    got = {v: 0 for v in links}
    for k in range(1000):
        t = k * 0.02 + 1e-4
        for v, link in links.items():
            link.offer(k)
            got[v] += len(link.update(t))
    assert got['cf1'] == 1000 and got['cf2'] == 0
    assert 430 < got['cf3'] < 570


def test_one_body_drops_frames_at_its_own_probability():
    model = MocapModel(MocapSettings(), np.random.default_rng(1))
    model.body_dropout = {'cf2': 1.0}
    assert model.capture('cf1', 0.0, np.zeros(3), np.array([0, 0, 0, 1.0]))
    assert not model.capture('cf2', 0.0, np.zeros(3), np.array([0, 0, 0, 1.0]))
