"""Systematic UWB ranging errors: anchor and antenna-orientation biases, multipath drift, NLOS bursts.

P6 §6 reports mean estimate errors (50 mm horizontal, 244 mm vertical in hover) far larger than
their spread and blames systematic ranging errors: antenna group delay that depends on the
antenna orientation (not occlusion), errors that vary with position. The ideal ranging model
(:mod:`uwb_ranging`) has only white timestamp noise and independent outliers. This model adds an
extra signal path length (m) to each exchange:

* a fixed bias per anchor (a table, or drawn once per anchor from a normal);
* the tag antenna's group delay as a function of ``c = cos`` of the angle between the tag's
  antenna axis (body z) and the line of sight to the anchor: ``b_lin c + b_quad c^2``;
* multipath drift: a first-order Gauss-Markov process per anchor (std ``drift_std``, time
  constant ``drift_time_constant``), slowly varying like the position-dependent errors of P6;
* NLOS bursts per anchor (:class:`~fma_sim.core.burst_loss.BurstProcess`): during a burst the
  signal takes a longer path, an extra length drawn once per burst (exponential, mean
  ``nlos_bias_mean``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from fma_msgs_py.quaternion import rotate_xyzw
from fma_sim.core.burst_loss import BurstProcess, BurstSettings


@dataclass(frozen=True)
class UwbBiasSettings:
    anchor_bias: dict[int, float] = field(default_factory=dict)   # m, fixed table by anchor id
    anchor_bias_std: float = 0.0           # m, drawn for anchors not in the table
    orientation_linear: float = 0.0        # m per unit cos(tag axis, line of sight)
    orientation_quadratic: float = 0.0     # m per unit cos^2
    drift_std: float = 0.0                 # m, stationary std of the multipath drift
    drift_time_constant: float = 5.0       # s
    nlos: BurstSettings = field(default_factory=BurstSettings)
    nlos_bias_mean: float = 0.3            # m, mean extra path during an NLOS burst

    @property
    def active(self) -> bool:
        return bool(self.anchor_bias) or any((self.anchor_bias_std, self.orientation_linear,
                                              self.orientation_quadratic, self.drift_std,
                                              self.nlos.active))

    def check(self) -> None:
        for name in ('anchor_bias_std', 'drift_std', 'nlos_bias_mean'):
            if getattr(self, name) < 0:
                raise ValueError(f'uwb.{name} must be >= 0, got {getattr(self, name)}')
        if self.drift_time_constant <= 0:
            raise ValueError('uwb.drift_time_constant must be > 0')
        self.nlos.check('uwb.nlos')


class UwbBiasModel:
    """Extra path length of each exchange (module docstring); one instance per tag."""

    def __init__(self, settings: UwbBiasSettings, anchor_ids, rng: np.random.Generator) -> None:
        settings.check()
        self.settings, self.rng = settings, rng
        ids = list(anchor_ids)
        unknown = sorted(set(settings.anchor_bias) - set(ids))
        if unknown:
            raise ValueError(f'uwb.anchor_bias: unknown anchor id {unknown} (anchors: {ids})')
        self.fixed = {i: settings.anchor_bias.get(i, settings.anchor_bias_std
                                                  * float(rng.standard_normal())) for i in ids}
        self.drift = {i: settings.drift_std * float(rng.standard_normal()) for i in ids}
        self._drift_t = {i: 0.0 for i in ids}
        self._nlos = {i: BurstProcess(settings.nlos, rng) for i in ids}
        self._nlos_extra = {i: 0.0 for i in ids}
        self.nlos_exchanges = 0

    def orientation_bias(self, line_of_sight_world: np.ndarray, quaternion: ArrayLike) -> float:
        s = self.settings
        los_body = rotate_xyzw(quaternion, line_of_sight_world, inverse=True)
        c = float(los_body[2] / max(np.linalg.norm(los_body), 1e-9))
        return s.orientation_linear * c + s.orientation_quadratic * c * c

    def extra_path(self, anchor_id: int, t: float, tag_position: ArrayLike,
                   anchor_position: ArrayLike, quaternion: ArrayLike | None) -> tuple[float, bool]:
        """``(extra path length m, in NLOS)`` of one exchange at sim time ``t``."""
        s = self.settings
        bias = self.fixed[anchor_id]
        if quaternion is not None and (s.orientation_linear or s.orientation_quadratic):
            los = np.asarray(anchor_position, float) - np.asarray(tag_position, float)
            bias += self.orientation_bias(los, quaternion)
        if s.drift_std > 0:
            dt = max(t - self._drift_t[anchor_id], 0.0)
            a = math.exp(-dt / s.drift_time_constant)
            self.drift[anchor_id] = (a * self.drift[anchor_id] + s.drift_std * math.sqrt(1 - a * a)
                                     * float(self.rng.standard_normal()))
            self._drift_t[anchor_id] = t
            bias += self.drift[anchor_id]
        burst = self._nlos[anchor_id]
        was = t < burst.until
        nlos = burst.on(t)
        if nlos:
            if not was:
                self._nlos_extra[anchor_id] = float(self.rng.exponential(s.nlos_bias_mean))
            bias += self._nlos_extra[anchor_id]
            self.nlos_exchanges += 1
        return bias, nlos
