"""Fault plans of `fma inject` / scenarios: parameter values to start and to undo, validation."""
from __future__ import annotations

import pytest

from fma_sim.cli import faults as fl
from fma_sim.cli.main import main

MOCAP = {'vehicles': ['cf1', 'cf2'], 'points': ['ball1'], 'occluded': ['cf2'], 'outage': False,
         'dropout_probability': 0.0}
RADIO = {'vehicles': ['cf1'], 'command_down': False, 'data_down': True,
         'command_loss_probability': 0.1, 'data_loss_probability': 0.0}


def test_mocap_dropout_adds_to_the_occluded_set_and_restores_it():
    f = fl.plan_fault('mocap-dropout', MOCAP, vehicles=['cf1', 'ball1'])
    assert f.node == 'mocap'
    assert f.start == {'occluded': ['ball1', 'cf1', 'cf2']}
    assert f.restore == {'occluded': ['cf2']}
    nobody = fl.plan_fault('mocap-dropout', {**MOCAP, 'occluded': None}, vehicles=['cf1'])
    assert nobody.restore == {'occluded': ['']}          # [''] = nobody, as the node accepts


def test_unknown_vehicle_lists_the_known_ones():
    with pytest.raises(fl.FaultError, match=r"unknown vehicle 'cf9' \(mocap tracks: cf1, cf2, ball1\)"):
        fl.plan_fault('mocap-dropout', MOCAP, vehicles=['cf9'])
    with pytest.raises(fl.FaultError, match="the radio serves: cf1"):
        fl.plan_fault('radio-dropout', RADIO, vehicles=['cf2'])
    with pytest.raises(fl.FaultError, match='at least one --vehicle'):
        fl.plan_fault('mocap-dropout', MOCAP, vehicles=[])


def test_radio_faults_restore_each_channel_to_its_own_previous_value():
    f = fl.plan_fault('radio-dropout', RADIO, channel='both')
    assert f.start == {'command_down': True, 'data_down': True}
    assert f.restore == {'command_down': False, 'data_down': True}
    loss = fl.plan_fault('radio-loss', RADIO, probability=0.3)
    assert loss.start == {'command_loss_probability': 0.3}
    assert loss.restore == {'command_loss_probability': 0.1}


@pytest.mark.parametrize('p', [-0.1, 1.5, float('nan'), None])
def test_probability_outside_0_1_is_refused(p):
    with pytest.raises(fl.FaultError, match='probability'):
        fl.plan_fault('radio-loss', RADIO, probability=p)
    with pytest.raises(fl.FaultError, match='probability'):
        fl.plan_fault('mocap-loss', MOCAP, probability=p)


def test_propeller_failure_merges_with_the_current_set():
    current = {'propeller_failures': ['cf2:4']}
    f = fl.plan_fault('propeller-failure', current, vehicles=['cf1'], props=[3, 1])
    assert f.start == {'propeller_failures': ['cf1:1', 'cf1:3', 'cf2:4']}
    assert f.restore == {'propeller_failures': ['cf2:4']}
    assert f.details == {'props': '1,3'} and f.kind == 'propeller_failure'
    back = fl.plan_fault('propeller-restore', f.start, vehicles=['cf1'])
    assert back.start == {'propeller_failures': ['cf2:4']}
    assert fl.plan_fault('propeller-restore', f.start).start == {'propeller_failures': ['']}
    with pytest.raises(fl.FaultError, match='propellers 1..4'):
        fl.plan_fault('propeller-failure', current, vehicles=['cf1'], props=[5])
    with pytest.raises(fl.FaultError, match='cannot lose all 4'):
        fl.plan_fault('propeller-failure', {'propeller_failures': ['cf1:1']}, vehicles=['cf1'],
                      props=[2, 3, 4])
    with pytest.raises(fl.FaultError, match='unknown vehicle'):
        fl.plan_fault('propeller-failure', current, vehicles=['cf9'], props=[1],
                      propeller_counts={'cf1': 4})


@pytest.mark.parametrize('argv, text', [
    (['inject', 'mocap-dropout', '--vehicle', 'cf1', '--duration', '-1'], '--duration must be >= 0'),
    (['inject', 'mocap-outage', '--start-in', '-0.5'], '--start-in must be >= 0'),
    (['inject', 'mocap-outage', '--duration', 'inf'], 'finite number of seconds'),
    (['inject', 'mocap-loss', '--probability', '1.5'], '--probability must be a number in [0, 1]'),
    (['inject', 'mocap-loss', '--probability', 'nan'], '--probability must be a number in [0, 1]'),
    (['inject', 'propeller-failure', '--vehicle', 'cf1', '--props', '0'], '--props must be'),
    (['inject', 'propeller-failure', '--vehicle', 'cf1', '--props', '-3'], '--props must be'),
])
def test_inject_rejects_a_negative_window_before_touching_ros(argv, text, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:              # argparse's own refusal (usage + one error line)
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert text in err and 'Traceback' not in err


def test_parameter_values_cover_the_array_types() -> None:
    from rcl_interfaces.msg import ParameterType

    from fma_sim.cli.param_client import from_parameter_value, to_parameter_value

    cases = {ParameterType.PARAMETER_DOUBLE_ARRAY: [1.0, 2, -3.5],
             ParameterType.PARAMETER_INTEGER_ARRAY: [1, 2],
             ParameterType.PARAMETER_BOOL_ARRAY: [True, False],
             ParameterType.PARAMETER_STRING_ARRAY: ['ball1']}
    for kind, value in cases.items():
        v = to_parameter_value(value)
        assert v.type == kind and from_parameter_value(v) == [type(value[0])(x) for x in value]
    for bad in ([], [1, 'a'], [None], {'a': 1}):
        with pytest.raises(TypeError, match='unsupported parameter value'):
            to_parameter_value(bad)
