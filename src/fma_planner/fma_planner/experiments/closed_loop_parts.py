"""The ``controller`` node's work as the controller part of the in-process closed loop
(:class:`fma_sim.closed_loop.ClosedLoopHarness`); registered as ``controller`` in the entry-point
group ``fma_sim.closed_loop_parts``."""
from __future__ import annotations

import math

import numpy as np

from fma_msgs_py.dataclass_params import dataclass_from_params
from fma_msgs_py.records import RadioCommand
from fma_planner.core.flight_manager import FlightManager, FlightParams
from fma_planner.core.reference_shaper import ShaperLimits
from fma_planner.core.tracking_controller import ControllerGains


class FlightManagerController:
    """The ``controller`` node: estimates in, 50 Hz rate commands out (float32 on the wire,
    as the node's Joy message carries them)."""

    def __init__(self, params: dict) -> None:
        extra = {'max_tilt': math.radians(params['max_tilt_deg'])} if 'max_tilt_deg' in params \
            else {}
        self.manager = FlightManager(dataclass_from_params(ControllerGains, params, **extra),
                                     dataclass_from_params(ShaperLimits, params),
                                     dataclass_from_params(FlightParams, params))

    def on_estimate(self, t: float, est) -> None:
        self.manager.set_estimate(t, est.position, est.velocity, est.quaternion, stamp=est.stamp)

    def command(self, t: float) -> RadioCommand:
        c = self.manager.step(t)
        f32 = lambda x: float(np.float32(x))
        return RadioCommand(stamp=t, thrust=f32(c.thrust), rates=tuple(map(f32, c.rates)),
                            armed=c.armed, mocap_lost=c.mocap_lost)
