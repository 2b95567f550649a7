"""Losses that come in bursts: a two-state Gilbert-Elliott channel, and on/off burst processes.

A radio link loses packets in bursts (fading, interference), a mocap body is occluded for a
while, a UWB anchor is in non-line-of-sight for a while. :class:`GilbertElliott` is the classic
two-state Markov channel: in the *good* state a packet is lost with ``loss_good``, in the *bad*
state with ``loss_bad``; per slot the state flips good->bad with ``p_good_to_bad`` and bad->good
with ``p_bad_to_good`` (mean burst length ``1 / p_bad_to_good`` slots). :class:`BurstProcess`
is the same in continuous time, given as a start rate and a mean duration (for processes that
are polled at irregular times).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class GilbertElliottSettings:
    p_good_to_bad: float = 0.0     # per slot
    p_bad_to_good: float = 1.0     # per slot
    loss_good: float = 0.0
    loss_bad: float = 1.0

    @property
    def active(self) -> bool:
        return self.p_good_to_bad > 0.0 or self.loss_good > 0.0

    @property
    def mean_loss(self) -> float:
        """Stationary loss rate ``pi_b loss_bad + pi_g loss_good``."""
        total = self.p_good_to_bad + self.p_bad_to_good
        bad = self.p_good_to_bad / total if total > 0 else 0.0
        return bad * self.loss_bad + (1.0 - bad) * self.loss_good

    def check(self, where: str) -> None:
        for name in ('p_good_to_bad', 'p_bad_to_good', 'loss_good', 'loss_bad'):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f'{where}.{name} must be in [0, 1], got {v}')
        if self.p_good_to_bad > 0 and self.p_bad_to_good == 0:
            raise ValueError(f'{where}.p_bad_to_good must be > 0 (a burst has to end)')


class GilbertElliott:
    """One channel's state; :meth:`lost` is called once per slot."""

    def __init__(self, settings: GilbertElliottSettings, rng: np.random.Generator) -> None:
        self.settings, self.rng = settings, rng
        self.bad = False

    def lost(self) -> bool:
        s, r = self.settings, self.rng
        self.bad = (r.random() >= s.p_bad_to_good) if self.bad else (r.random() < s.p_good_to_bad)
        return r.random() < (s.loss_bad if self.bad else s.loss_good)


@dataclass(frozen=True)
class BurstSettings:
    rate_hz: float = 0.0          # bursts started per second (while not in one)
    mean_duration: float = 0.0    # s, exponentially distributed

    @property
    def active(self) -> bool:
        return self.rate_hz > 0.0 and self.mean_duration > 0.0

    def check(self, where: str) -> None:
        if self.rate_hz < 0 or self.mean_duration < 0:
            raise ValueError(f'{where}: rate_hz and mean_duration must be >= 0')


class BurstProcess:
    """On/off process in continuous time: :meth:`on` at (non-decreasing) times ``t``."""

    def __init__(self, settings: BurstSettings, rng: np.random.Generator) -> None:
        self.settings, self.rng = settings, rng
        self.t = None
        self.until = -math.inf       # end of the current burst

    def on(self, t: float) -> bool:
        s = self.settings
        if not s.active:
            return False
        if self.t is not None and t > self.t and t >= self.until:
            dt = t - max(self.t, self.until)
            if self.rng.random() < 1.0 - math.exp(-s.rate_hz * dt):
                self.until = t + float(self.rng.exponential(s.mean_duration))
        self.t = t
        return t < self.until
