"""The command radio and the data channel of the arena (P4 §2.2).

The command channel is slotted: at every slot (50 Hz by default) the newest
command not yet sent goes on air, is lost with a probability, and arrives after
the latency. A channel that is down sends nothing, which is what the vehicle sees
when the radio fails. The data channel works the same way at its own rate and
carries the offboard state estimate to the vehicle (10 Hz in P4 §5.1). The settings are
shared by every vehicle's channel; one vehicle's channel can also be down on its own
(:attr:`RadioChannel.down`) or lose packets at its own rate (:attr:`RadioChannel.loss_probability`),
and scheduled fault windows (:mod:`fma_sim.core.fault_windows`) take it down or make it lossy
for the slots inside a window, the slot's time decides. A realism profile adds a Gilbert-Elliott
burst channel (:attr:`RadioChannel.burst`, :mod:`burst_loss`) whose losses come on top of the
independent ones.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from fma_sim.core.burst_loss import GilbertElliott
from fma_sim.core.delay_line import DelayLine
from fma_sim.core.fault_windows import FaultSchedule

T = TypeVar('T')


@dataclass
class ChannelSettings:
    rate_hz: float = 50.0
    latency: float = 0.005              # s
    loss_probability: float = 0.0
    down: bool = False

    def validate(self, name: str) -> None:
        if not np.isfinite(self.rate_hz) or self.rate_hz <= 0:
            raise ValueError(f'{name} rate must be > 0 Hz, got {self.rate_hz}')
        if not np.isfinite(self.latency) or self.latency < 0:
            raise ValueError(f'{name} latency must be >= 0 s, got {self.latency}')
        if not 0.0 <= self.loss_probability <= 1.0:
            raise ValueError(f'{name} loss probability must be in [0, 1], got '
                             f'{self.loss_probability}')


class RadioChannel(Generic[T]):
    """One slotted, lossy, delayed simplex channel."""

    def __init__(self, name: str, settings: ChannelSettings, rng: np.random.Generator,
                 target: str = '') -> None:
        settings.validate(name)
        self.name = name
        self.target = target                        # the vehicle the windows name
        self.settings = settings
        self.rng = rng
        self._pending: T | None = None
        self._next_slot = -np.inf
        self.queue: DelayLine[T] = DelayLine()
        self.sent = 0
        self.lost = 0
        self.down = False                           # this channel only, beside settings.down
        self.loss_probability: float | None = None  # this channel's own; None = the settings'
        self.down_windows = FaultSchedule()
        self.loss_windows = FaultSchedule()
        self.burst: GilbertElliott | None = None    # bursty losses on top (realism profile)
        self.burst_lost = 0

    def offer(self, item: T) -> None:
        """The newest item to send; replaces an older one not sent yet."""
        self._pending = item

    def update(self, now: float) -> list[T]:
        """Run the slots due by ``now``; return the items that arrive by ``now``."""
        if now >= self._next_slot:
            period = 1.0 / self.settings.rate_hz
            # align slots to the rate grid; skip slots missed while the clock jumped
            self._next_slot = (np.floor(now / period + 1e-9) + 1.0) * period
            item, self._pending = self._pending, None
            loss = self.settings.loss_probability if self.loss_probability is None \
                else self.loss_probability
            scheduled = self.loss_windows.value(self.target, now) if self.loss_windows else None
            loss = loss if scheduled is None else max(loss, scheduled)
            down = self.settings.down or self.down or (
                bool(self.down_windows) and self.down_windows.covers(self.target, now))
            if item is not None and not down:
                if self.burst is not None and self.burst.lost():
                    self.lost += 1
                    self.burst_lost += 1
                elif self.rng.random() < loss:
                    self.lost += 1
                else:
                    self.queue.push(now + self.settings.latency, item)
                    self.sent += 1
        return self.queue.pop_due(now)


_REFUSED_FIELDS = (('command thrust', 'thrust'), ('command rates', 'rates'),
                   ('command stamp', 'stamp'), ('buttons', 'buttons'), ('command mode', 'mode'),
                   ('axes', 'axes'), ('relaxed-hover', 'relaxed_hover'))


def refusal_kind(reason: str) -> str:
    """The kind of a refused command from the decoder's reason, for the radio's /diagnostics
    (``refused_command_<kind>``): the field, and for numbers whether it was non-finite or out of
    range, e.g. ``thrust_non_finite``, ``rates_range``, ``buttons``."""
    field = next((kind for text, kind in _REFUSED_FIELDS if text in reason), 'other')
    if field in ('thrust', 'rates', 'stamp', 'relaxed_hover'):
        return f'{field}_{"non_finite" if "finite" in reason else "range"}'
    return field
