"""declare()/runtime_parameters(): start-up-only parameters refuse changes with a reason,
floats have a finite range, runtime parameters still go to the node's own callback."""
from __future__ import annotations

import math

import pytest
import rclpy
from rclpy.node import Node
from rclpy.parameter import Parameter

from fma_msgs_py.node_process import ParameterError, declare, runtime_parameters, string_list


@pytest.fixture
def node():
    context = rclpy.Context()
    rclpy.init(context=context)
    n = Node('guard_test', context=context)
    yield n
    n.destroy_node()
    rclpy.try_shutdown(context=context)


def test_start_up_parameters_refuse_changes_runtime_ones_are_checked(node):
    declare(node, 'gain', 2.0, 'a gain')
    declare(node, 'latency', 0.005, 'a latency', minimum=0.0, maximum=5.0)
    string_list(node, 'occluded', [], 'hidden bodies')
    runtime_parameters(node, ['latency', 'occluded'])
    r = node.set_parameters([Parameter('gain', value=3.0)])[0]
    assert not r.successful and 'read at start-up only' in r.reason
    for bad in (math.nan, math.inf, -1.0, 1e300):
        r = node.set_parameters([Parameter('latency', value=bad)])[0]
        assert not r.successful and r.reason, bad
    assert node.set_parameters([Parameter('latency', value=0.02)])[0].successful
    assert node.set_parameters([Parameter('occluded', value=['cf1'])])[0].successful
    assert node.get_parameter('gain').value == 2.0


def test_non_finite_values_are_refused_at_start_up():
    context = rclpy.Context()
    rclpy.init(context=context, args=['--ros-args', '-p', 'gain:=.nan', '-p', 'v:=[1.0, .inf]'])
    n = Node('guard_start', context=context)
    try:
        with pytest.raises(ParameterError, match='gain'):
            declare(n, 'gain', 2.0, 'a gain')
        with pytest.raises(ParameterError, match='not finite'):
            declare(n, 'v', [0.0, 0.0], 'a vector')
    finally:
        n.destroy_node()
        rclpy.try_shutdown(context=context)
