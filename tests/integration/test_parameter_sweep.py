"""Every parameter of every node, set at run time to NaN, +-Inf, a negative, an empty and a huge
value (and a wrong type): refused with a reason, or accepted with a meaning documented below.
One process per node, many SetParameters calls; the nodes must survive all of them."""
from __future__ import annotations

import math

import pytest
import yaml
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, ListParameters, SetParameters

from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = pytest.mark.integration

# node -> executable package
NODES = {'arena': 'fma_sim', 'mocap': 'fma_sim', 'radio': 'fma_sim', 'uwb': 'fma_sim',
         'mocap_estimator': 'fma_estimator', 'uwb_ekf': 'fma_estimator',
         'controller': 'fma_planner', 'mission': 'fma_planner', 'catcher': 'fma_planner',
         'mpc': 'fma_planner', 'blind_hover_watchdog': 'fma_failsafe',
         'relaxed_hover': 'fma_failsafe'}
PARAMS = ['sim.yaml', 'catch_sim.yaml', 'uwb.yaml', 'control.yaml', 'catcher.yaml', 'mpc.yaml',
          'failsafe.yaml', 'failsafe_blind_hover.yaml']
T = ParameterType
HUGE_TEXT = 'x' * 5000
BAD = {
    T.PARAMETER_DOUBLE: [math.nan, math.inf, -math.inf, -1.0, 1e300, 'fast'],
    T.PARAMETER_INTEGER: [-1, -2 ** 62, 2 ** 62, math.nan],
    T.PARAMETER_STRING: ['', HUGE_TEXT, 'cf9', '../../no/such/file.yaml', math.nan],
    T.PARAMETER_BOOL: [math.nan, 'yes'],
    T.PARAMETER_DOUBLE_ARRAY: [[], [math.nan], [math.inf, 0.0, 0.0], [-1.0, -1.0, -1.0],
                               [1e300, 1e300, 1e300]],
    T.PARAMETER_STRING_ARRAY: [[], [''], ['cf9'], [HUGE_TEXT]],
    T.PARAMETER_INTEGER_ARRAY: [[], [-1]],
    T.PARAMETER_BOOL_ARRAY: [[]],
}
# (node, parameter, value) accepted on purpose, with the meaning the docs give
DOCUMENTED = {
    ('arena', 'throw_ball', ''): "'' = the world's first ball",
    ('arena', 'throw_vehicle', ''): "'' = the first vehicle",
    ('arena', 'throw_seed', -1): "-1 = the next seed of the arena seed's sequence",
    ('arena', 'throw_velocity', (-1.0, -1.0, -1.0)): 'a launch velocity of (-1, -1, -1) m/s',
    ('arena', 'propeller_failures', ()): '[] restores every propeller',
    ('arena', 'propeller_failures', ('',)): "[''] = none lost (as in parameter files)",
    ('mocap', 'occluded', ()): '[] = nobody hidden',
    ('mocap', 'occluded', ('',)): "[''] = nobody hidden",
    ('uwb', 'anchor_dropout', ()): '[] = no anchor loses exchanges',
    ('uwb', 'anchor_dropout', ('',)): "[''] = no anchor loses exchanges",
}
SKIP = {'use_sim_time', 'start_type_description_service'}


def _value(ptype: int, v) -> ParameterValue:
    """``v`` as the parameter type it suits (a mismatching one tests the type check)."""
    if isinstance(v, list):
        field = {T.PARAMETER_DOUBLE_ARRAY: 'double_array_value',
                 T.PARAMETER_STRING_ARRAY: 'string_array_value',
                 T.PARAMETER_INTEGER_ARRAY: 'integer_array_value',
                 T.PARAMETER_BOOL_ARRAY: 'bool_array_value'}[ptype]
        return ParameterValue(type=ptype, **{field: v})
    if isinstance(v, str):
        return ParameterValue(type=T.PARAMETER_STRING, string_value=v)
    if isinstance(v, int):
        return ParameterValue(type=T.PARAMETER_INTEGER, integer_value=v)
    return ParameterValue(type=T.PARAMETER_DOUBLE, double_value=v)


def _key(v):
    return tuple(v) if isinstance(v, list) else v


def test_every_parameter_refuses_bad_values(repo_root, tmp_path):
    launch = tmp_path / 'all_nodes.yaml'
    launch.write_text(yaml.safe_dump({
        'params': [str(repo_root / 'config/params' / p) for p in PARAMS],
        'nodes': [{'package': pkg, 'executable': n} for n, pkg in NODES.items()]}))
    accepted, refused, calls = [], 0, 0
    with NodeGraph.from_launch_file(launch, list(NODES), ready_timeout=120,
                                    workdir=repo_root) as graph:
        probe = Probe('parameter_sweep_probe')
        try:
            for node in NODES:
                names = probe.call(ListParameters, f'/{node}/list_parameters',
                                   ListParameters.Request(), timeout=20).result.names
                names = [n for n in names if n not in SKIP and not n.startswith('qos_')]
                values = probe.call(GetParameters, f'/{node}/get_parameters',
                                    GetParameters.Request(names=names), timeout=20).values
                client = probe.node.create_client(SetParameters, f'/{node}/set_parameters')
                assert client.wait_for_service(timeout_sec=20)
                # round k sets every parameter to the k-th bad value of its type; the service
                # sets (and answers for) each parameter of a request on its own
                for k in range(max(len(v) for v in BAD.values())):
                    batch = [(name, BAD[cur.type][k]) for name, cur in zip(names, values)
                             if k < len(BAD.get(cur.type, []))]
                    types = {name: cur.type for name, cur in zip(names, values)}
                    future = client.call_async(SetParameters.Request(parameters=[
                        Parameter(name=name, value=_value(types[name], bad))
                        for name, bad in batch]))
                    probe.wait_for(future.done, 30, f'/{node}/set_parameters')
                    for (name, bad), result in zip(batch, future.result().results):
                        calls += 1
                        if result.successful:
                            accepted.append((node, name, _key(bad)))
                        else:
                            refused += 1
                            assert result.reason, (node, name, bad)
        finally:
            probe.close()
        output = graph.output()
        assert graph.proc.poll() is None, output[-3000:]
    undocumented = [a for a in accepted if a not in DOCUMENTED]
    assert not undocumented, f'accepted without a documented meaning: {undocumented}'
    assert 'Traceback' not in output, output[-3000:]
    assert calls > 400 and refused >= calls - len(DOCUMENTED)
    print(f'{calls} bad parameter values: {refused} refused, {len(accepted)} accepted '
          f'with a documented meaning')
