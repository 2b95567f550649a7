"""Filter consistency statistics: NEES / NIS and their chi-square bands (Bar-Shalom et al.,
Estimation with applications to tracking and navigation, §5.4, the reference [5.8] of P5).

For a consistent filter the normalised estimation error squared
``NEES = e^T P^-1 e`` of an ``n``-state filter is chi-square with ``n`` degrees of freedom;
the average over ``M`` independent Monte Carlo runs at one time step, ``ANEES``, times ``M``
is chi-square with ``n M`` degrees of freedom, which gives the two-sided band
``[chi2.ppf(a/2, nM) / M, chi2.ppf(1 - a/2, nM) / M]``. The same holds for the normalised
innovation squared ``NIS = y^T S^-1 y`` with the measurement dimension.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def nees(error: ArrayLike, cov: ArrayLike) -> float:
    """``e^T P^-1 e`` (normalised estimation error squared)."""
    e = np.asarray(error, dtype=float).reshape(-1)
    return float(e @ np.linalg.solve(np.asarray(cov, dtype=float), e))


def nis(innovation: ArrayLike, innovation_cov: ArrayLike) -> float:
    """``y^T S^-1 y`` (normalised innovation squared)."""
    return nees(innovation, innovation_cov)


def chi2_band(dof: int, n_runs: int, confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided band of the average of ``n_runs`` chi-square(``dof``) values."""
    from scipy import stats              # here: importing scipy.stats costs 0.4 s
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must be in (0, 1), got {confidence}')
    a = 1.0 - confidence
    return (float(stats.chi2.ppf(a / 2.0, dof * n_runs)) / n_runs,
            float(stats.chi2.ppf(1.0 - a / 2.0, dof * n_runs)) / n_runs)


@dataclass(frozen=True)
class ConsistencySummary:
    """Average NEES over runs per time step, checked against its band."""

    dof: int
    n_runs: int
    band: tuple[float, float]
    mean_anees: float              # time average of the per-step ANEES
    fraction_inside: float         # share of time steps whose ANEES is inside the band
    anees: Array                   # per step

    @property
    def consistent(self) -> bool:
        """Mean ANEES inside the band (the acceptance criterion)."""
        return self.band[0] <= self.mean_anees <= self.band[1]

    def as_dict(self) -> dict:
        """JSON-friendly summary."""
        return {'dof': self.dof, 'runs': self.n_runs, 'band': list(self.band),
                'mean_anees': self.mean_anees, 'fraction_inside': self.fraction_inside,
                'consistent': self.consistent}


def summarize(values: ArrayLike, dof: int, confidence: float = 0.95, skip: int = 0) -> ConsistencySummary:
    """Summary of a ``(runs, steps)`` array of NEES (or NIS) values; the first ``skip``
    steps are left out of the time averages (transient)."""
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape[1] <= skip:
        raise ValueError(f'need a (runs, steps) array with more than {skip} steps, got shape {v.shape}')
    anees = v.mean(axis=0)
    band = chi2_band(dof, v.shape[0], confidence)
    tail = anees[skip:]
    inside = float(np.mean((tail >= band[0]) & (tail <= band[1])))
    return ConsistencySummary(dof, v.shape[0], band, float(tail.mean()), inside, anees)
