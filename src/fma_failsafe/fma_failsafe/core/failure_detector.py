"""Propeller-loss detector: motor load monitoring (P3 leaves detection open; notes §10).

Principle: an electronic speed controller measures its motor's load (current ~ reaction
torque ~ thrust); the arena reports it per propeller on ``/<v>/rotors`` (effort = thrust,
200 Hz). While the vehicle flies (total load above ``flying_fraction`` of its weight), the
firmware never commands a working propeller below thrust_min (0.2 N for the Hummingbird),
so a propeller whose load stays below ``load_threshold`` for ``persistence`` consecutive
samples has lost its blade. Latency: persistence x sample period (3 x 5 ms = 15 ms) plus
transport; identification is per propeller, so any combination is found. Detections latch
(a lost propeller does not come back in flight); a later loss extends the set. Propellers the
failsafe switches off itself (the entry of :mod:`fma_failsafe.core.relaxed_hover_design`) are
not judged while off and for ``restart_grace`` after.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from fma_msgs_py.dataclass_params import param


@dataclass(frozen=True)
class DetectorParams:
    load_threshold: float = param(  # N: below the firmware's thrust_min while armed
        0.05, 'motor load (N) below which a flying propeller counts as lost', minimum=0.0)
    persistence: int = param(  # consecutive samples (3 x 5 ms at 200 Hz)
        3, 'consecutive low-load samples (200 Hz) before declaring a loss', minimum=1)
    flying_fraction: float = param(  # total load / weight above which the vehicle flies
        0.15, 'total load / weight above which the vehicle is flying', minimum=0.0, maximum=1.0)
    restart_grace: float = 0.1          # s: a propeller switched back on may spin up meanwhile


class PropellerLossDetector:
    """Feeds on rotor load samples; ``failed`` is the latched set of lost propellers."""

    def __init__(self, num_propellers: int, weight: float, params: DetectorParams | None = None
                 ) -> None:
        self.params = params or DetectorParams()
        self.weight = weight
        self.counts = np.zeros(num_propellers, dtype=int)
        self.failed: tuple[int, ...] = ()
        self.detected_at: float | None = None      # time of the first detection
        self._ignore_until = np.full(num_propellers, -np.inf)

    def update(self, t: float, loads: ArrayLike, switched_off=()) -> bool:
        """One sample of per-propeller loads (N); True when the failed set just grew.

        ``switched_off``: propellers (1-based) the failsafe itself turned off (their low load
        is no loss)."""
        loads = np.asarray(loads, dtype=float)
        if loads.shape != self.counts.shape or not np.all(np.isfinite(loads)):
            raise ValueError(f'expected {len(self.counts)} finite loads, got {loads.tolist()}')
        if loads.sum() < self.params.flying_fraction * self.weight:
            self.counts[:] = 0
            return False
        for i in switched_off:
            self._ignore_until[int(i) - 1] = t + self.params.restart_grace
        low = (loads < self.params.load_threshold) & (t > self._ignore_until)
        self.counts = np.where(low, self.counts + 1, 0)
        lost = {i + 1 for i in np.flatnonzero(self.counts >= self.params.persistence)}
        new = lost - set(self.failed)
        if not new:
            return False
        self.failed = tuple(sorted(int(i) for i in set(self.failed) | new))
        if self.detected_at is None:
            self.detected_at = t
        return True
