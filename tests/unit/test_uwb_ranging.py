"""UWB two-way ranging model (P6 §5) and anchor layouts."""
from __future__ import annotations

import numpy as np
import pytest

from fma_msgs_py.anchors import load_anchors, parse_anchors
from fma_msgs_py.config import ConfigError
from fma_sim.core.uwb_ranging import SPEED_OF_LIGHT, RangingSettings, TwoWayRanging

ANCHORS = load_anchors('config/uwb/p6_default.yaml')


def _ranges(settings: RangingSettings, n: int = 4000, seed: int = 3, position=(0.5, -0.3, 1.2)):
    r = TwoWayRanging(ANCHORS, settings, np.random.default_rng(seed))
    out = []
    t = 0.0
    while len(out) < n and t < 1000.0:
        if r.due(t):
            s = r.exchange(t, position)
            if s is not None:
                out.append(s)
        t += 0.005
    return out


def test_default_layout_is_the_papers_five_anchors() -> None:
    assert len(ANCHORS) == 5
    heights = sorted(a.position[2] for a in ANCHORS)
    assert heights == [0.0, 0.0, 0.0, 1.7, 1.7]


def test_range_noise_is_the_papers_25_mm() -> None:
    samples = _ranges(RangingSettings())[200:]                    # after the delay filter settles
    err = np.array([s.range - s.true_range for s in samples])
    assert 0.020 < err.std() < 0.031                               # c 0.17 ns / 2 = 25.5 mm
    assert abs(err.mean()) < 0.01


def test_round_robin_and_rate() -> None:
    samples = _ranges(RangingSettings(), n=50)
    ids = [s.anchor_id for s in samples]
    assert ids[:10] == [0, 1, 2, 3, 4, 0, 1, 2, 3, 4]
    stamps = np.array([s.stamp for s in samples])
    assert np.allclose(np.diff(stamps), 0.005)


def test_delay_compensation_removes_clock_drift() -> None:
    """Without the dQ estimate a 10 ppm clock error would cost metres (notes §3.8)."""
    s = RangingSettings(clock_rate_std_ppm=20.0)
    samples = _ranges(s, n=1000)[200:]
    err = np.array([x.range - x.true_range for x in samples])
    assert abs(err.mean()) < 0.02
    r = TwoWayRanging(ANCHORS, s, np.random.default_rng(3))
    rates = [c.rate_error for c in r.anchor_clocks.values()]
    assert max(abs(np.array(rates) - r.tag_clock.rate_error)) * SPEED_OF_LIGHT * 1e-3 / 2 > 0.3


def test_nlos_outliers_are_positive_and_dropout_loses_exchanges() -> None:
    samples = _ranges(RangingSettings(nlos_probability=0.2, nlos_bias_mean=0.5), n=2000)[200:]
    nlos = np.array([s.range - s.true_range for s in samples if s.nlos])
    assert 0.1 < len(nlos) / len(samples) < 0.3
    assert nlos.mean() > 0.3 and (nlos > -0.1).all()
    r = TwoWayRanging(ANCHORS, RangingSettings(anchor_dropout={2: 1.0}), np.random.default_rng(0))
    got = [r.exchange(0.005 * i, (0, 0, 1)) for i in range(50)]
    assert all(g is None for g in got[2::5]) and all(g is not None for g in got[0::5])
    r.settings.outage = True
    assert r.exchange(1.0, (0, 0, 1)) is None


@pytest.mark.parametrize('data, problem', [
    ({'anchors': [{'id': 0, 'position': [0, 0, 0]}] * 4}, 'duplicate id 0'),
    ({'anchors': [{'id': i, 'position': [i, 0, 0]} for i in range(4)]}, 'one plane'),
    ({'anchors': [{'id': 0, 'position': [0, 0]}]}, 'anchors[0].position'),
    ({'anchors': [{'id': -1, 'position': [0, 0, 0]}]}, 'anchors[0].id'),
    ({'anchors': [{'id': 0, 'pos': [0, 0, 0]}]}, 'position: missing'),
    ({'anchor': []}, 'anchors: missing'),
])
def test_bad_layouts_are_refused_with_the_key(data, problem) -> None:
    with pytest.raises(ConfigError, match=problem.replace('[', r'\[').replace(']', r'\]')):
        parse_anchors(data, 'layout.yaml')


def test_bad_settings_are_refused() -> None:
    with pytest.raises(ValueError, match='nlos_probability'):
        TwoWayRanging(ANCHORS, RangingSettings(nlos_probability=2.0))
    with pytest.raises(ValueError, match='unknown anchor id'):
        TwoWayRanging(ANCHORS, RangingSettings(anchor_dropout={9: 0.5}))
