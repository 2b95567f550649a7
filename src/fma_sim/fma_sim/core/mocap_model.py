"""Motion-capture measurement model (P4 §2.3: 200 Hz, about 0.1 mm and 0.1 deg precision).

Each capture of a body's true pose gets white position noise and a small random
rotation (independent per axis), then travels through a latency delay line.
Bodies can be occluded one by one, the whole system can be out, and single
frames can drop at random; a lost frame is simply never published. Scheduled faults
(:mod:`fma_sim.core.fault_windows`) hide a body or raise its dropout probability for the
frames whose capture time lies inside a window. A realism profile adds occlusion bursts and
marker swaps (:mod:`mocap_artifacts`, :attr:`MocapModel.artifacts`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.quaternion import from_rotvec_xyzw, multiply_xyzw
from fma_sim.core.delay_line import DelayLine
from fma_sim.core.fault_windows import FaultSchedule
from fma_sim.core.mocap_artifacts import MocapArtifacts


@dataclass(frozen=True)
class MocapSample:
    body: str
    stamp: float                         # capture time
    position: NDArray[np.float64]
    quaternion: NDArray[np.float64] | None   # xyzw; None for point markers (balls)


@dataclass
class MocapSettings:
    position_std: float = 1.0e-4         # m
    attitude_std: float = np.deg2rad(0.1)   # rad, per axis
    latency: float = 0.005               # s, capture -> publication
    dropout_probability: float = 0.0    # per frame and body

    def validate(self) -> None:
        for name in ('position_std', 'attitude_std', 'latency'):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise ValueError(f'{name} must be >= 0, got {value}')
        if not 0.0 <= self.dropout_probability <= 1.0:
            raise ValueError(f'dropout_probability must be in [0, 1], got '
                             f'{self.dropout_probability}')


class MocapModel:
    """Noise, dropouts, occlusion, outage and latency of the mocap system."""

    def __init__(self, settings: MocapSettings, rng: np.random.Generator) -> None:
        settings.validate()
        self.settings = settings
        self.rng = rng
        self.occluded: set[str] = set()
        self.outage = False
        self.body_dropout: dict[str, float] = {}    # per-body dropout probability (overrides)
        self.outage_windows = FaultSchedule()        # bodies hidden in a window ('*' = all)
        self.loss_windows = FaultSchedule()          # dropout probability in a window
        self.queue: DelayLine[MocapSample] = DelayLine()
        self.captured = 0
        self.lost = 0
        self.artifacts: MocapArtifacts | None = None   # occlusion bursts, marker swaps

    def visible(self, body: str, stamp: float | None = None) -> bool:
        """Seen by the cameras (at capture time ``stamp``, for the scheduled outages)."""
        if self.outage or body in self.occluded:
            return False
        return stamp is None or not self.outage_windows or \
            not self.outage_windows.covers(body, stamp)

    def capture(self, body: str, stamp: float, position: NDArray[np.float64],
                quaternion: NDArray[np.float64] | None) -> bool:
        """Take one frame of ``body``; True if it will be published (after the latency)."""
        s = self.settings
        dropout = self.body_dropout.get(body, s.dropout_probability)
        if self.loss_windows:
            scheduled = self.loss_windows.value(body, stamp)
            dropout = dropout if scheduled is None else max(dropout, scheduled)
        if not self.visible(body, stamp) or (dropout > 0 and self.rng.random() < dropout):
            self.lost += 1
            return False
        if self.artifacts is not None:
            seen = self.artifacts.apply(body, stamp, position, quaternion)
            if seen is None:
                self.lost += 1
                return False
            position, quaternion = seen
        noisy_p = position + s.position_std * self.rng.standard_normal(3)
        noisy_q = None
        if quaternion is not None:
            kick = from_rotvec_xyzw(s.attitude_std * self.rng.standard_normal(3))
            noisy_q = multiply_xyzw(quaternion, kick)     # error in the body frame
        self.queue.push(stamp + s.latency, MocapSample(body, stamp, noisy_p, noisy_q))
        self.captured += 1
        return True

    def due(self, now: float) -> list[MocapSample]:
        return self.queue.pop_due(now)
