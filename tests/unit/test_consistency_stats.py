"""NEES / NIS statistics, the spinning-body Monte Carlo (P5 filters) and the consistency CLI."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from fma_estimator.experiments.consistency_stats import chi2_band, nees, nis, summarize
from fma_estimator.experiments.spinning_body import SpinningScenario
from fma_estimator.experiments.spinning_monte_carlo import run_monte_carlo


def test_chi2_band_covers_95_percent_of_simulated_averages():
    rng = np.random.default_rng(0)
    lo, hi = chi2_band(6, 10)
    e = rng.standard_normal((20000, 10, 6))
    averages = (e ** 2).sum(axis=2).mean(axis=1)                   # ANEES of 10 consistent runs
    inside = np.mean((averages >= lo) & (averages <= hi))
    assert 0.94 < inside < 0.96
    P = np.diag([1.0, 4.0])
    assert nees([1.0, 2.0], P) == pytest.approx(2.0) and nis([2.0, 0.0], P) == pytest.approx(4.0)
    with pytest.raises(ValueError, match='confidence'):
        chi2_band(3, 5, 1.5)


def test_summarize_flags_overconfidence():
    rng = np.random.default_rng(1)
    good = (rng.standard_normal((30, 200, 3)) ** 2).sum(axis=2)
    s = summarize(good, 3)
    assert s.consistent and s.fraction_inside > 0.9
    assert not summarize(2.0 * good, 3).consistent
    with pytest.raises(ValueError, match='steps'):
        summarize(good, 3, skip=500)


@pytest.fixture(scope='module')
def spinning():
    names = ['ekf_none', 'ekf_first_order', 'ekf_unscented', 'ukf_unscented']
    return run_monte_carlo(names, SpinningScenario(steps=120), n_runs=12, seed=3)


def test_first_order_and_unscented_filters_are_consistent_on_a_spinning_body(spinning):
    for name in ('ekf_first_order', 'ekf_unscented', 'ukf_unscented'):
        s = summarize(spinning[name].nees, 6, skip=10)
        assert s.consistent, (name, s.as_dict())
        assert s.fraction_inside > 0.85, (name, s.as_dict())
        assert summarize(spinning[name].nis, 3, skip=20).consistent


def test_reset_without_covariance_rotation_is_measurably_inconsistent(spinning):
    s = summarize(spinning['ekf_none'].nees, 6, skip=10)
    assert s.mean_anees > 2.0 * s.band[1], s.as_dict()
    assert s.fraction_inside < 0.1
    good = summarize(spinning['ekf_first_order'].nees, 6, skip=10)
    assert s.mean_anees > 3.0 * good.mean_anees


def test_cli_filters_writes_json_and_png(tmp_path):
    png = tmp_path / 'f.png'
    out = subprocess.run([sys.executable, '-m', 'fma_estimator.experiments.consistency', 'filters',
                          '--runs', '2', '--steps', '15', '--skip', '2', '--filters', 'ekf_first_order',
                          'mekf', '--png', str(png)],
                         capture_output=True, text=True, timeout=120, check=True)
    data = json.loads(out.stdout)
    assert set(data['filters']) == {'ekf_first_order', 'mekf'}
    assert data['filters']['mekf']['nees']['runs'] == 2
    assert png.stat().st_size > 10_000 and 'monte carlo runs' not in out.stderr   # no tty: quiet
    rows = png.with_suffix('.results.jsonl').read_text().splitlines()
    assert len(rows) == 1 + 2                                    # campaign header + one per run
    bad = subprocess.run([sys.executable, '-m', 'fma_estimator.experiments.consistency', 'filters', '--runs', '1'],
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and '--runs must be at least 2' in bad.stderr
