"""Parsing helpers of the uwb and uwb_ekf nodes, and the experiments' settings loader."""
from __future__ import annotations

import pytest

from fma_estimator.experiments.uwb_runs import load_settings, rectangle_trajectory
from fma_estimator.nodes.uwb_ekf import anchor_id_of
from fma_msgs_py.node_process import ParameterError
from fma_sim.nodes.uwb import parse_anchor_dropout


def test_anchor_id_of_frame() -> None:
    assert anchor_id_of('uwb/anchor3') == 3
    assert anchor_id_of('uwb/anchor12') == 12
    for bad in ('uwb/anchor', 'uwb/anchorx', 'anchor3', '', 'uwb/anchor-1'):
        assert anchor_id_of(bad) is None


def test_anchor_dropout_parameter() -> None:
    assert parse_anchor_dropout(['2:0.5', '', '0:1'], {0, 1, 2}) == {2: 0.5, 0: 1.0}
    with pytest.raises(ParameterError, match='unknown anchor id 7'):
        parse_anchor_dropout(['7:0.5'], {0, 1})
    with pytest.raises(ParameterError, match="'x' is not"):
        parse_anchor_dropout(['x'], {0})
    with pytest.raises(ParameterError, match='must be in'):
        parse_anchor_dropout(['0:1.5'], {0})


def test_experiments_use_the_node_parameter_file() -> None:
    anchors, ranging, est = load_settings('.')
    assert len(anchors) == 5 and ranging.rate_hz == 200.0
    assert est.range_variance == 0.0625 and est.gate_threshold == 3.0 and est.reset_mode == 'first_order'
    assert est.vehicle.mass == 0.5 and est.vehicle.kappa_perp == 0.0
    _, _, est = load_settings('.', reset_mode='none')
    assert est.reset_mode == 'none'


def test_rectangle_is_the_papers() -> None:
    traj = rectangle_trajectory(0.0, laps=1)
    assert traj.points[-1].time == pytest.approx(2 * (2.2 + 1.9))
    vmax = max((p.velocity[0] ** 2 + p.velocity[1] ** 2) ** 0.5 for p in traj.points)
    assert 3.3 < vmax < 3.5                                  # P6: up to 3.4 m/s
