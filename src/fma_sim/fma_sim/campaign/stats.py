"""Statistics of campaign reports."""
from __future__ import annotations


def wilson_interval(successes: int, trials: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (e.g. a catch rate)."""
    from scipy import stats                  # not at import: every `fma` command imports this
    if trials <= 0:
        return float('nan'), float('nan')
    ci = stats.binomtest(int(successes), int(trials)).proportion_ci(confidence, method='wilson')
    return float(ci.low), float(ci.high)
