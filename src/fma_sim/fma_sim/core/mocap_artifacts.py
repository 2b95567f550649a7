"""Motion-capture artifacts of a real system: occlusion bursts and marker swaps.

The ideal mocap model (:mod:`mocap_model`) loses single frames independently. A real camera
system loses a body for a stretch of frames when its markers are hidden (a burst), and now and
then labels the markers of a body wrongly, so that the fitted pose is off by a rotation about the
body's z axis and a jump of its position for as long as the mislabelling lasts. Both are on/off
burst processes per body (:class:`~fma_sim.core.burst_loss.BurstProcess`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.quaternion import from_rotvec_xyzw, multiply_xyzw, rotate_xyzw
from fma_sim.core.burst_loss import BurstProcess, BurstSettings


@dataclass(frozen=True)
class MocapArtifactSettings:
    occlusion: BurstSettings = field(default_factory=BurstSettings)    # per body
    marker_swap: BurstSettings = field(default_factory=BurstSettings)  # per body
    swap_yaw: float = math.radians(90.0)     # rad, pose rotation about body z while swapped
    swap_offset: float = 0.03                # m, position jump along body x while swapped

    @property
    def active(self) -> bool:
        return self.occlusion.active or self.marker_swap.active


class MocapArtifacts:
    """Per-body burst state; :meth:`apply` is called for every capture."""

    def __init__(self, settings: MocapArtifactSettings, rng: np.random.Generator) -> None:
        self.settings, self.rng = settings, rng
        self._occlusion: dict[str, BurstProcess] = {}
        self._swap: dict[str, BurstProcess] = {}
        self.occluded_frames = 0
        self.swapped_frames = 0

    def _process(self, table: dict, body: str, settings: BurstSettings) -> BurstProcess:
        if body not in table:
            table[body] = BurstProcess(settings, self.rng)
        return table[body]

    def apply(self, body: str, t: float, position: NDArray[np.float64],
              quaternion: NDArray[np.float64] | None):
        """``None`` if the frame is occluded, else ``(position, quaternion)`` as measured."""
        s = self.settings
        if self._process(self._occlusion, body, s.occlusion).on(t):
            self.occluded_frames += 1
            return None
        if quaternion is None or not self._process(self._swap, body, s.marker_swap).on(t):
            return position, quaternion
        self.swapped_frames += 1
        shift = rotate_xyzw(quaternion, np.array([s.swap_offset, 0.0, 0.0]))
        turn = from_rotvec_xyzw(np.array([0.0, 0.0, s.swap_yaw]))
        return position + shift, multiply_xyzw(quaternion, turn)
