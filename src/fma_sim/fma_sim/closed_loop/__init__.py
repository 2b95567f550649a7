"""The node graph's parts in one process, no DDS: arena simulation, mocap model, command radio,
an estimator, a controller, an onboard part and tasks at their rates (a planner, a catcher), at
the rates of the same parameter files the graph's nodes read. See :mod:`.harness`,
:mod:`.parameters` and :mod:`.parts`."""
from fma_sim.closed_loop.harness import ClosedLoopHarness
from fma_sim.closed_loop.parameters import LoopRates, launch_parameters, loop_rates

__all__ = ['ClosedLoopHarness', 'LoopRates', 'launch_parameters', 'loop_rates']
