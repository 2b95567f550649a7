"""Hover solution + reduced-attitude LQR per failure set, computed once and cached.

Both sides compute the same design from the vehicle model and the set of lost propellers:
the vehicle (onboard attitude loop) and the offboard position loop (which needs the hover
period T_hvr and z_B . n of (3.20)). Nothing but the failed set travels over the radio.
"""
from __future__ import annotations

from fma_failsafe.core.attitude_lqr import AttitudeDesign, design_lqr, linearise
from fma_failsafe.core.hover_solution import HoverSolution, solve_hover
from fma_failsafe.core.multicopter import Multicopter


class RelaxedHoverPlanner:
    """Designs for one vehicle, keyed by the sorted tuple of lost propellers (1-based)."""

    def __init__(self, vehicle: Multicopter) -> None:
        self.vehicle = vehicle
        self._designs: dict[tuple[int, ...], AttitudeDesign] = {}

    def design(self, failed) -> AttitudeDesign:
        key = tuple(sorted(set(int(i) for i in failed)))
        design = self._designs.get(key)
        if design is None:
            solution = solve_hover(self.vehicle, key)
            design = self._designs[key] = design_lqr(linearise(self.vehicle, solution))
        return design

    def solution(self, failed) -> HoverSolution:
        return self.design(failed).model.solution
