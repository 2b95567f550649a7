"""The ``mocap_estimator`` node's work as an estimator part of the in-process closed loop
(:class:`fma_sim.closed_loop.ClosedLoopHarness`): one mocap sample in, maybe one estimate out;
registered as ``mocap_estimator`` in the entry-point group ``fma_sim.closed_loop_parts``."""
from __future__ import annotations

from fma_estimator.core.mocap_filter import MocapFilter, MocapFilterParams
from fma_msgs_py.dataclass_params import dataclass_from_params


class MocapFilterEstimator:
    """The mocap filter with the ``mocap_estimator`` node's parameters (``{}``: the defaults)."""

    def __init__(self, params: dict) -> None:
        self.filter = MocapFilter(dataclass_from_params(MocapFilterParams, params))

    def update(self, sample):
        """``sample``: stamp, position, quaternion (a mocap capture); the estimate or None."""
        return self.filter.update(sample.stamp, sample.position, sample.quaternion)[1]
