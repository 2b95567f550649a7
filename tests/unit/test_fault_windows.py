"""Fault windows timed by their owner: window -> per-frame / per-slot / per-step decision,
validation of the entries, and the plans `fma inject` and scenarios send."""
from __future__ import annotations

import math

import numpy as np
import pytest

from fma_sim.cli import faults as fl
from fma_sim.core.fault_windows import (FaultSchedule, WindowError, add_windows, parse_window,
                                        window_events)
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.propeller_faults import PropellerSchedule
from fma_sim.core.radio_link import ChannelSettings, RadioChannel

BODIES = ['cf1', 'cf2', 'ball1']
FRAME = 0.005                         # 200 Hz mocap (P4 §2.3)


def frames(start: float, seconds: float) -> np.ndarray:
    """Capture stamps of a 200 Hz stream, as integer-ns stamps give them."""
    k0 = round(start / FRAME)
    return np.array([(k0 + k) * 5_000_000 for k in range(round(seconds / FRAME))]) * 1e-9


def test_a_window_of_one_second_hides_exactly_200_mocap_frames():
    model = MocapModel(MocapSettings(latency=0.0), np.random.default_rng(0))
    model.outage_windows = FaultSchedule.parse(['cf1@12.345..13.345'], BODIES)
    seen = [t for t in frames(10.0, 5.0) if model.capture('cf1', t, np.zeros(3), None)]
    lost = round(5.0 / FRAME) - len(seen)
    assert lost == 200
    gap = np.diff(seen).max()
    assert gap == pytest.approx(1.0 + FRAME, abs=1e-9)     # last frame before, first after
    assert min(t for t in seen if t > 12.345) == pytest.approx(13.345, abs=1e-9)
    # cf2 is not in the window; '*' hides everybody
    assert all(model.capture('cf2', t, np.zeros(3), None) for t in frames(12.4, 0.5))
    model.outage_windows = FaultSchedule.parse(['*@20..20.5'], BODIES)
    assert not any(model.capture('ball1', t, np.zeros(3), None) for t in frames(20.0, 0.5))


def test_start_is_inside_and_end_outside_at_frame_stamps_in_nanoseconds():
    s = FaultSchedule.parse(['cf1@1.005..1.010'], BODIES)
    # float stamps a hair off the grid (1.005 is not exact in binary) decide like their ns
    assert s.covers('cf1', 1.0049999999999999) and s.covers('cf1', 1.005)
    assert not s.covers('cf1', 1.0099999999999998) and not s.covers('cf1', 1.0)
    assert not s.covers('cf2', 1.006)


def test_loss_window_raises_the_dropout_probability_inside_it_only():
    model = MocapModel(MocapSettings(latency=0.0), np.random.default_rng(1))
    model.loss_windows = FaultSchedule.parse(['cf1@1..2=1', 'cf1@1.5..3=0.25'], BODIES,
                                             valued=True)
    assert model.loss_windows.value('cf1', 1.6) == 1.0
    assert model.loss_windows.value('cf1', 0.9) is None
    inside = [model.capture('cf1', t, np.zeros(3), None) for t in frames(1.0, 1.0)]
    assert not any(inside)
    later = [model.capture('cf1', t, np.zeros(3), None) for t in frames(2.0, 1.0)]
    assert 0.6 < np.mean(later) < 0.9


def test_radio_slots_inside_a_down_window_send_nothing_for_that_vehicle_only():
    rng = np.random.default_rng(0)
    settings = ChannelSettings(rate_hz=50.0, latency=0.0)
    links = {v: RadioChannel(f'{v} command', settings, rng, target=v) for v in ('cf1', 'cf2')}
    schedule = FaultSchedule.parse(['cf1@1.0..1.5'], ['cf1', 'cf2'])
    for link in links.values():
        link.down_windows = schedule
    got = {v: [] for v in links}
    for k in range(1000):                  # 1 kHz updates, a command offered every ms
        t = k * 1e-3 + 0.9
        for v, link in links.items():
            link.offer(t)
            got[v] += link.update(t)
    cf1 = np.array(got['cf1'])
    assert not np.any((cf1 >= 1.0) & (cf1 < 1.5)) and np.any(cf1 >= 1.5)
    assert np.any((np.array(got['cf2']) >= 1.0) & (np.array(got['cf2']) < 1.5))


def test_propeller_windows_add_to_the_static_set_at_their_step():
    p = PropellerSchedule({'cf1': 4, 'cf2': 4})
    p.set(['cf2:4'], ['cf1:1@2.0..3.0', 'cf1:3@2.5..3.0'])
    assert p.entries(1.99875) == ['cf2:4']
    assert p.entries(2.0) == ['cf2:4', 'cf1:1']
    assert p.entries(2.75) == ['cf2:4', 'cf1:1', 'cf1:3'] and p.entries(3.0) == ['cf2:4']
    with pytest.raises(ValueError, match='propeller_failure_windows: with propeller_failures, '
                                         'propeller failure: cf1 cannot lose all 4'):
        p.set(['cf1:4'], ['cf1:1@2..3', 'cf1:2@2..3', 'cf1:3@5..6'])
    with pytest.raises(ValueError, match="unknown 'cf1:5'"):
        p.set([], ['cf1:5@2..3'])
    assert p.static == ['cf2:4']                      # a refused change leaves it as it was


@pytest.mark.parametrize('entry, text', [
    ('cf1@13..12', 'ends before it starts'),
    ('cf1@nan..13', 'start must be a finite number'),
    ('cf1@12..nan', 'end must be a finite number of sim seconds (or inf)'),
    ('cf1@-1..13', 'start must be >= 0'),
    ('cf1@12..-1', 'end must be >= 0'),
    ('cf1@inf..inf', 'start must be a finite number'),
    ('cf9@1..2', "unknown 'cf9'"),
    ('cf1@a..2', "'a' is not a number"),
    ('cf1', 'expected <target>@<start>..<end>'),
    ('cf1@1..2=0.5', 'takes no =<value>'),
])
def test_bad_windows_are_refused_with_a_reason(entry, text):
    with pytest.raises(WindowError, match=text.replace('(', r'\(').replace(')', r'\)')):
        parse_window(entry, BODIES)


@pytest.mark.parametrize('entry, text', [('cf1@1..2', 'give the probability'),
                                         ('cf1@1..2=1.5', r'in \[0, 1\]'),
                                         ('cf1@1..2=nan', r'in \[0, 1\]')])
def test_loss_windows_need_a_probability(entry, text):
    with pytest.raises(WindowError, match=text):
        parse_window(entry, BODIES, valued=True)


def test_texts_round_trip_and_open_windows_last():
    for entry in ('cf1@12.345..13.345', '*@0..inf', 'cf2@1.5..2=0.3'):
        w = parse_window(entry, BODIES, valued='=' in entry)
        assert w.text() == entry and parse_window(w.text(), BODIES, '=' in entry) == w
    assert FaultSchedule.parse(['*@5..inf'], BODIES).covers('cf1', 1e6)
    assert FaultSchedule.parse(['', ''], BODIES).windows == ()
    assert add_windows(['cf1@1..2', 'cf1@5..6', 'odd'], [parse_window('cf2@7..8', BODIES)],
                       now=3.0) == ['cf1@5..6', 'odd', 'cf2@7..8']


def test_owner_announces_each_start_and_end_once_at_the_window_times():
    s = FaultSchedule.parse(['cf1@1..2'], BODIES)
    assert window_events('mocap', 'outage_windows', s, 0.5) == []
    (start,) = window_events('mocap', 'outage_windows', s, 1.004)
    assert (start.kind, start.stamp, start.values['phase'], start.body) == \
        ('outage_window', 1.0, 'start', 'cf1')
    assert start.values['noticed_at'] == '1.004'
    assert window_events('mocap', 'outage_windows', s, 1.5) == []
    # a new list that keeps the window does not announce it again; removing it ends it
    kept = FaultSchedule.parse(['cf1@1..2', 'cf2@5..6'], BODIES).replacing(s)
    assert window_events('mocap', 'outage_windows', kept, 1.6) == []
    gone = FaultSchedule().replacing(kept)
    assert gone.watching
    (end,) = window_events('mocap', 'outage_windows', gone, 1.7)
    assert end.values['phase'] == 'end' and not gone.watching


MOCAP = {'vehicles': ['cf1', 'cf2'], 'points': [], 'occluded': [], 'outage': False,
         'outage_windows': ['cf2@1..2'], 'loss_windows': None}
RADIO = {'vehicles': ['cf1', 'cf2'], 'command_down_windows': [''], 'data_down_windows': None}


def test_inject_plans_one_call_with_the_window_per_vehicle_or_for_all():
    f = fl.plan_fault('mocap-dropout', MOCAP, vehicles=['cf1'])
    assert f.window_values(10.0, 11.0, now=9.8) == {'outage_windows': ['cf1@10..11']}
    f = fl.plan_fault('mocap-outage', MOCAP)
    assert f.window_values(1.5, 3.0, now=1.0) == {'outage_windows': ['cf2@1..2', '*@1.5..3']}
    f = fl.plan_fault('mocap-loss', MOCAP, vehicles=['cf2'], probability=0.3)
    assert f.window_values(4, 5, now=3.9) == {'loss_windows': ['cf2@4..5=0.3']}
    f = fl.plan_fault('radio-dropout', RADIO, vehicles=['cf2'], channel='both')
    assert f.window_values(4, 4.25, now=3.9) == {'command_down_windows': ['cf2@4..4.25'],
                                                 'data_down_windows': ['cf2@4..4.25']}
    f = fl.plan_fault('propeller-failure', {'propeller_failures': []}, vehicles=['cf1'],
                      props=[3, 1])
    assert f.window_values(4, 5, now=3.9) == {
        'propeller_failure_windows': ['cf1:1@4..5', 'cf1:3@4..5']}
    f = fl.plan_fault('uwb-outage', {'vehicles': ['cf1'], 'outage': False}, vehicles=['cf1'])
    assert f.start == {} and f.window_values(4, 5, 3.9) == {'outage_windows': ['cf1@4..5']}
    assert f.window_values(4, math.inf, 3.9) == {'outage_windows': ['cf1@4..inf']}
    with pytest.raises(fl.FaultError, match='has no window'):
        fl.plan_fault('propeller-restore', {'propeller_failures': []}).window_values(4, 5, 3)


def test_propeller_restore_clears_the_vehicles_windows_and_takes_no_duration():
    current = {'propeller_failures': ['cf1:2'],
               'propeller_failure_windows': ['cf1:1@4..5', 'cf2:1@4..5']}
    f = fl.plan_fault('propeller-restore', current, vehicles=['cf1'])
    assert f.start == {'propeller_failures': [''], 'propeller_failure_windows': ['cf2:1@4..5']}
    with pytest.raises(fl.FaultError, match='propeller-restore takes no --duration'):
        fl.check_arguments('propeller-restore', ['cf1'], duration=1.0)


def test_window_times_that_are_not_numbers_are_refused_before_any_node():
    for bad in (math.nan, -1.0, math.inf):
        with pytest.raises(fl.FaultError, match='finite number of seconds >= 0'):
            fl.check_arguments('mocap-outage', duration=bad)
