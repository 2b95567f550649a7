"""UWB two-way ranging between a vehicle tag and fixed anchors, simulated per timestamp (P6 §5).

The exchange of P6 §5 with a repeated reply: the tag sends M0 (its timestamp ``Q0``), the
anchor answers with M1 after a fixed delay ``delta`` of its own clock and repeats the answer
as M2 another ``delta`` later; the tag timestamps both replies (``Q1``, ``Q2``). Every device
runs its own clock (offset and a rate error that drifts as a random walk), every timestamp
carries white noise, so

* ``z_dQ = Q2 - Q1`` is the anchor's delay seen in the tag's clock, (6.19); a first-order
  low-pass over successive exchanges with the same anchor gives ``dQ_hat``;
* ``z_TOF = (Q1 - Q0 - dQ_hat) / 2`` (6.20) and the range ``c z_TOF`` (6.21).

With the paper's 0.17 ns standard deviation of ``n2 - n1`` (two timestamps), each timestamp
has ``0.17 / sqrt(2)`` ns, so ``n1 - n0`` has 0.17 ns and the range noise is
``c 0.17 ns / 2 = 25 mm``, the paper's number. Without the ``dQ`` compensation a 10 ppm clock
mismatch would add ``c delta 10e-6 / 2 = 1.5 m``.

Faults: non-line-of-sight outliers (with ``nlos_probability`` the signal takes a longer path,
an exponentially distributed positive extra length of mean ``nlos_bias_mean``), exchanges
lost at random (``dropout_probability``, per anchor in ``anchor_dropout``) and a complete
outage. The anchors are polled round robin at ``rate_hz`` (200 Hz, 40 Hz per anchor with 5).
A realism profile adds systematic errors (anchor and antenna-orientation biases, multipath drift,
NLOS bursts: :mod:`uwb_bias`, :attr:`TwoWayRanging.bias`) as extra signal path.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.anchors import Anchor
from fma_sim.core.uwb_bias import UwbBiasModel

SPEED_OF_LIGHT = 299_792_458.0            # m/s
P6_TIMING_NOISE = 0.17e-9                 # s, std of n2 - n1 (P6 §5)
Array = NDArray[np.float64]


@dataclass
class RangingSettings:
    """Radio, clock and fault parameters of :class:`TwoWayRanging` (SI units)."""

    rate_hz: float = 200.0                    # range exchanges per second, all anchors together
    reply_delay: float = 1.0e-3               # delta, anchor turnaround and repeat delay (s)
    timing_noise: float = P6_TIMING_NOISE     # std of the difference of two timestamps (s)
    clock_rate_std_ppm: float = 10.0          # initial rate error of each clock (ppm)
    clock_drift_ppm_per_sqrt_s: float = 0.05  # random walk of the rate error
    delay_filter_gain: float = 0.05           # low-pass gain of dQ_hat per exchange
    nlos_probability: float = 0.0             # chance of an outlier per exchange
    nlos_bias_mean: float = 0.5               # mean extra path of an outlier (m)
    dropout_probability: float = 0.0          # chance that an exchange is lost
    anchor_dropout: dict[int, float] = field(default_factory=dict)   # per-anchor loss chance
    outage: bool = False                      # no ranges at all

    def check(self) -> None:
        """Raise ``ValueError`` naming the first unusable setting."""
        positive = ('rate_hz', 'reply_delay')
        for name in positive:
            if not getattr(self, name) > 0.0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)}')
        for name in ('timing_noise', 'clock_rate_std_ppm', 'clock_drift_ppm_per_sqrt_s',
                     'nlos_bias_mean'):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f'{name} must be >= 0, got {getattr(self, name)}')
        for name in ('delay_filter_gain', 'nlos_probability', 'dropout_probability'):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f'{name} must be in [0, 1], got {getattr(self, name)}')
        if self.delay_filter_gain == 0.0:
            raise ValueError('delay_filter_gain must be > 0')
        for ident, p in self.anchor_dropout.items():
            if not 0.0 <= p <= 1.0:
                raise ValueError(f'anchor_dropout[{ident}] must be in [0, 1], got {p}')

    @property
    def range_std(self) -> float:
        """Nominal line-of-sight range noise ``c sigma(n1 - n0) / 2`` (P6 §5: 25 mm)."""
        return SPEED_OF_LIGHT * self.timing_noise / 2.0


@dataclass(frozen=True)
class RangeSample:
    """One range measurement: anchor, the tag's M0 time (sim s), range and nominal variance."""

    stamp: float
    anchor_id: int
    anchor_position: tuple[float, float, float]
    range: float
    variance: float
    true_range: float
    nlos: bool
    delay_estimate: float          # dQ_hat after this exchange (s, tag clock)


class _Clock:
    """A device clock ``Q(t) = offset + t + integral of its rate error``."""

    def __init__(self, rng: np.random.Generator, rate_std: float) -> None:
        self.offset = float(rng.uniform(0.0, 1.0))
        self.rate_error = float(rng.normal(0.0, rate_std))
        self.t = 0.0

    def advance(self, t: float, rng: np.random.Generator, walk: float) -> None:
        """Random walk of the rate error up to sim time ``t`` (the offset integrates it)."""
        dt = t - self.t
        if dt > 0.0:
            self.offset += self.rate_error * dt
            if walk > 0.0:
                self.rate_error += walk * math.sqrt(dt) * float(rng.standard_normal())
            self.t = t

    def read(self, t: float) -> float:
        return self.offset + (t - self.t) * (1.0 + self.rate_error) + self.t


class TwoWayRanging:
    """Round-robin two-way ranging from one tag to every anchor (module docstring)."""

    def __init__(self, anchors: tuple[Anchor, ...], settings: RangingSettings | None = None,
                 rng: np.random.Generator | None = None) -> None:
        self.settings = settings or RangingSettings()
        self.settings.check()
        if not anchors:
            raise ValueError('no anchors')
        self.anchors = tuple(anchors)
        self.by_id = {a.id: a for a in self.anchors}
        unknown = set(self.settings.anchor_dropout) - set(self.by_id)
        if unknown:
            raise ValueError(f'anchor_dropout: unknown anchor id {sorted(unknown)} '
                             f'(anchors: {sorted(self.by_id)})')
        self.rng = rng or np.random.default_rng()
        rate_std = self.settings.clock_rate_std_ppm * 1e-6
        self.tag_clock = _Clock(self.rng, rate_std)
        self.anchor_clocks = {a.id: _Clock(self.rng, rate_std) for a in self.anchors}
        self.delay_estimate: dict[int, float] = {}
        self.next_index = 0
        self.next_time = 0.0
        self.exchanges = 0
        self.bias: UwbBiasModel | None = None    # systematic errors (realism profile)

    def due(self, t: float) -> bool:
        """Is an exchange due at sim time ``t``?"""
        return t + 1e-9 >= self.next_time

    def exchange(self, t: float, tag_position: ArrayLike,
                 tag_quaternion: ArrayLike | None = None, out: bool = False) -> RangeSample | None:
        """Run the exchange of the next anchor in turn at sim time ``t`` with the tag at
        ``tag_position`` (attitude ``tag_quaternion``, xyzw, for the orientation bias);
        ``None`` when it is lost (dropout, outage, ``out``: a scheduled outage window covers
        ``t``). Advances the schedule."""
        s = self.settings
        anchor = self.anchors[self.next_index]
        self.next_index = (self.next_index + 1) % len(self.anchors)
        period = 1.0 / s.rate_hz
        self.next_time = max(self.next_time + period, t + 0.5 * period)
        self.exchanges += 1
        walk = s.clock_drift_ppm_per_sqrt_s * 1e-6
        self.tag_clock.advance(t, self.rng, walk)
        a_clock = self.anchor_clocks[anchor.id]
        a_clock.advance(t, self.rng, walk)
        lost = s.dropout_probability + s.anchor_dropout.get(anchor.id, 0.0)
        if s.outage or out or (lost > 0.0 and self.rng.random() < lost):
            return None
        true_range = float(np.linalg.norm(np.asarray(tag_position, dtype=float)
                                          - np.asarray(anchor.position)))
        nlos = s.nlos_probability > 0.0 and self.rng.random() < s.nlos_probability
        path = true_range + (float(self.rng.exponential(s.nlos_bias_mean)) if nlos else 0.0)
        if self.bias is not None:
            extra, burst = self.bias.extra_path(anchor.id, t, tag_position, anchor.position,
                                                tag_quaternion)
            path, nlos = path + extra, nlos or burst
        tof = path / SPEED_OF_LIGHT
        # the anchor's delta in its own clock lasts delta / (1 + rate error) of sim time
        turnaround = s.reply_delay / (1.0 + a_clock.rate_error)
        t1 = t + 2.0 * tof + turnaround
        t2 = t1 + turnaround
        sigma = s.timing_noise / math.sqrt(2.0)                   # per timestamp
        n0, n1, n2 = (sigma * self.rng.standard_normal(3)).tolist()
        clock = self.tag_clock
        q0 = clock.read(t) + n0
        q1 = clock.read(t1) + n1
        q2 = clock.read(t2) + n2
        z_dq = q2 - q1                                                   # (6.19)
        est = self.delay_estimate.get(anchor.id)
        est = z_dq if est is None else est + s.delay_filter_gain * (z_dq - est)
        self.delay_estimate[anchor.id] = est
        z_tof = 0.5 * (q1 - q0 - est)                                    # (6.20)
        return RangeSample(stamp=t, anchor_id=anchor.id, anchor_position=anchor.position,
                           range=SPEED_OF_LIGHT * z_tof, variance=s.range_std ** 2,  # (6.21)
                           true_range=true_range, nlos=nlos, delay_estimate=est)
