"""Hover solution + reduced-attitude LQR per failure set, computed once and cached.

Both sides compute the same design from the vehicle model and the set of lost propellers:
the vehicle (onboard attitude loop) and the offboard position loop (which needs the hover
period T_hvr and z_B . n of (3.20)). Nothing but the failed set travels over the radio.
"""
from __future__ import annotations

import threading

import numpy as np

from fma_failsafe.core.attitude_lqr import AttitudeDesign, design_lqr, linearise
from fma_failsafe.core.hover_solution import HoverSolution, solve_hover
from fma_failsafe.core.multicopter import Multicopter


class RelaxedHoverPlanner:
    """Designs for one vehicle, keyed by the sorted tuple of lost propellers (1-based)."""

    def __init__(self, vehicle: Multicopter) -> None:
        self.vehicle = vehicle
        self._designs: dict[tuple[int, ...], AttitudeDesign] = {}
        self._lock = threading.Lock()          # a node may precompute in a background thread

    def design(self, failed) -> AttitudeDesign:
        key = tuple(sorted(set(int(i) for i in failed)))
        design = self._designs.get(key)
        if design is None:
            with self._lock:
                design = self._designs.get(key)
                if design is None:
                    solution = solve_hover(self.vehicle, key)
                    design = self._designs[key] = design_lqr(linearise(self.vehicle, solution))
        return design

    def has(self, failed) -> bool:
        return tuple(sorted(set(int(i) for i in failed))) in self._designs

    def solution(self, failed) -> HoverSolution:
        return self.design(failed).model.solution


# --- entry from a conventional hover [ours; P3 starts its simulations at the relaxed hover] ---
ENTRY_SPIN_FRACTION = 0.85


def entry_failure_set(vehicle: Multicopter, failed) -> tuple[int, ...] | None:
    """Failure set to fly first when a propeller is lost from a conventional hover, or None.

    With three propellers left, the odd one (opposite the lost one) is switched off too and
    the vehicle enters the two-opposing relaxed hover: at zero body rate its remaining pair
    gives no roll torque, so it spins up with almost no tilt (the direct entry tumbles while
    the spin builds up, since the single-failure solution relies on gyroscopic coupling).
    Once spinning (see :func:`entry_complete`) the least-power solution takes over.
    """
    failed = tuple(sorted(set(int(i) for i in failed)))
    working = vehicle.working(failed)
    if len(failed) != 1 or len(working) != 3:
        return None
    lost = vehicle.positions[failed[0] - 1]
    opposite = int(working[np.argmin(np.linalg.norm(vehicle.positions[working] + lost, axis=1))])
    return tuple(sorted(failed + (opposite + 1,)))


def entry_complete(design: AttitudeDesign, body_rates) -> bool:
    """The spin about n has reached ``ENTRY_SPIN_FRACTION`` of the entry solution's."""
    model = design.model
    alpha = model.c_cb @ np.asarray(body_rates, dtype=float)
    return alpha[2] * np.sign(model.spin_rate) >= ENTRY_SPIN_FRACTION * abs(model.spin_rate)


class RelaxedHoverSequence:
    """Which failure set the vehicle flies: the entry set first (if any), then the real one."""

    def __init__(self, planner: RelaxedHoverPlanner, failed, use_entry: bool = True) -> None:
        self.planner = planner
        self.failed = tuple(sorted(set(int(i) for i in failed)))
        entry = entry_failure_set(planner.vehicle, self.failed) if use_entry else None
        self.entering = entry is not None
        self.flying = entry if entry is not None else self.failed

    @property
    def design(self) -> AttitudeDesign:
        return self.planner.design(self.flying)

    def update(self, body_rates) -> bool:
        """Estimated body rates; True when the entry just ended (the flown set changed)."""
        if self.entering and entry_complete(self.design, body_rates):
            self.entering, self.flying = False, self.failed
            return True
        return False
