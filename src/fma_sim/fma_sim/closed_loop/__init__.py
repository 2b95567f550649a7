"""The node graph's parts in one process, no DDS: arena simulation, mocap model, command radio,
an estimator, a controller and any number of periodic parts (a planner, a catcher), at the rates
of the same parameter files the graph's nodes read. See :mod:`.harness` and :mod:`.parts`."""
from fma_sim.closed_loop.harness import ClosedLoopHarness
from fma_sim.closed_loop.parameters import launch_parameters

__all__ = ['ClosedLoopHarness', 'launch_parameters']
