"""Monte Carlo NEES / NIS runs of the attitude filters on the spinning body.

Each run draws a truth trajectory (:func:`.spinning_body.simulate_truth`), runs one filter
on its measurements and records the NEES of the full 6-state error after every
measurement reset and the NIS of every direction measurement.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_estimator.experiments.consistency_stats import nees
from fma_estimator.core.attitude.ekf_attitude import EKFA
from fma_estimator.core.attitude.mekf import MEKF
from fma_estimator.core.attitude.ukf_attitude import UKFA
from fma_estimator.experiments.spinning_body import (DirectionMeasurement, SpinningBodyProcess, SpinningScenario,
                                                     estimation_error, initial_covariance, simulate_truth)

Array = NDArray[np.float64]

FILTERS = ('ekf_none', 'ekf_first_order', 'ekf_unscented', 'ukf_unscented', 'ukf_first_order', 'mekf')


def make_filter(name: str, x0: Array, P0: Array, R0: Array):
    """A filter by name: ``ekf_<reset>``, ``ukf_<reset>`` or ``mekf``."""
    if name not in FILTERS:
        raise ValueError(f'unknown filter {name!r} (known: {", ".join(FILTERS)})')
    if name == 'mekf':
        return MEKF(x0, P0, R0)
    kind, mode = name.split('_', 1)
    return (EKFA if kind == 'ekf' else UKFA)(x0, P0, R0, reset_mode=mode)


@dataclass
class MonteCarloResult:
    """NEES ``(runs, steps)`` and NIS ``(runs, steps * directions)`` of one filter."""

    name: str
    nees: Array
    nis: Array


def run_once(names: list[str], sc: SpinningScenario, rng: np.random.Generator
             ) -> dict[str, tuple[Array, Array]]:
    """One truth trajectory drawn from ``rng``, every filter in ``names`` on it: NEES
    ``(steps,)`` and NIS ``(steps * directions,)`` per filter."""
    process = SpinningBodyProcess(sc.rate_noise_sd ** 2)
    meas = [DirectionMeasurement(u, s) for u, s in zip(sc.directions, sc.sigmas)]
    P0 = initial_covariance(sc)
    n_updates = len(range(0, sc.steps, sc.measure_every)) * len(meas)
    truth, omega0, R0 = simulate_truth(sc, rng)
    x0 = np.concatenate([omega0, np.zeros(3)])
    out = {}
    for name in names:
        nees_row, nis_row = np.empty(sc.steps), np.full(n_updates, np.nan)
        f = make_filter(name, x0, P0, R0)
        j = 0
        for k in range(1, sc.steps + 1):
            if name == 'mekf':
                f.predict(sc.dt, process.q)
            else:
                f.predict(process, sc.dt)
            if (k - 1) % sc.measure_every == 0:
                for m, z in zip(meas, truth.z[k - 1]):
                    f.update(m, z)
                    nis_row[j] = f.last_nis
                    j += 1
            nees_row[k - 1] = nees(estimation_error(f, truth.omega[k], truth.R[k]), f.P)
        out[name] = (nees_row, nis_row)
    return out


def run_monte_carlo(names: list[str], sc: SpinningScenario, n_runs: int, seed: int = 0,
                    progress: Callable[[int, int], None] | None = None) -> dict[str, MonteCarloResult]:
    """Run every filter in ``names`` on the same ``n_runs`` truth trajectories (one generator)."""
    rng = np.random.default_rng(seed)
    runs = []
    for r in range(n_runs):
        runs.append(run_once(names, sc, rng))
        if progress is not None:
            progress(r + 1, n_runs)
    return collect(names, runs)


def collect(names: list[str], runs: list[dict[str, tuple]]) -> dict[str, MonteCarloResult]:
    """Stack per-run rows (:func:`run_once`) into one result per filter."""
    return {n: MonteCarloResult(n, np.array([r[n][0] for r in runs], dtype=float),
                                np.array([r[n][1] for r in runs], dtype=float)) for n in names}
