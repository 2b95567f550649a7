"""The ``controller`` node's work as the controller part of the in-process closed loop
(:class:`fma_sim.closed_loop.ClosedLoopHarness`): :class:`ManagerController` around a flight
manager; :class:`FlightManagerController`, built from the node's parameters, is registered as
``controller`` in the entry-point group ``fma_sim.closed_loop_parts``."""
from __future__ import annotations

import math

import numpy as np

from fma_msgs_py.dataclass_params import dataclass_from_params
from fma_msgs_py.records import RadioCommand
from fma_planner.core.flight_manager import FlightManager, FlightParams
from fma_planner.core.reference_shaper import ShaperLimits
from fma_planner.core.tracking_controller import ControllerGains


def _float32(x: float) -> float:
    return float(np.float32(x))


class ManagerController:
    """Estimates into ``manager``, its rate commands out; ``float32``: rounded as the node's Joy
    message carries them."""

    def __init__(self, manager: FlightManager, float32: bool = False) -> None:
        self.manager = manager
        self.float32 = float32

    def on_estimate(self, t: float, est) -> None:
        self.manager.set_estimate(t, est.position, est.velocity, est.quaternion, stamp=est.stamp)

    def command(self, t: float) -> RadioCommand:
        c = self.manager.step(t)
        if self.float32:
            return RadioCommand(stamp=t, thrust=_float32(c.thrust),
                                rates=tuple(map(_float32, c.rates)), armed=c.armed,
                                mocap_lost=c.mocap_lost)
        return RadioCommand(stamp=t, thrust=c.thrust, rates=c.rates, armed=c.armed,
                            mocap_lost=c.mocap_lost)


class FlightManagerController(ManagerController):
    """The ``controller`` node: its parameters in, 50 Hz float32 rate commands out."""

    def __init__(self, params: dict) -> None:
        extra = {'max_tilt': math.radians(params['max_tilt_deg'])} if 'max_tilt_deg' in params \
            else {}
        super().__init__(FlightManager(dataclass_from_params(ControllerGains, params, **extra),
                                       dataclass_from_params(ShaperLimits, params),
                                       dataclass_from_params(FlightParams, params)), float32=True)
