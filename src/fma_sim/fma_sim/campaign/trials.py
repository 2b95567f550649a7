"""Trials of a campaign, their seeds, and what a worker runs of one."""
from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np


class CampaignError(RuntimeError):
    """A campaign that cannot go on; the message is one line and says what was kept."""


@dataclass(frozen=True)
class Trial:
    """One independent run: its place in the campaign, its seed and its parameters (JSON)."""

    index: int
    seed: int
    params: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {'index': self.index, 'seed': self.seed, 'params': self.params}


def trial_seed(campaign_seed: int, index: int) -> int:
    """A 63-bit seed of trial ``index``: ``SeedSequence(campaign_seed).spawn()``'s ``index``-th
    child, computed directly, so it depends on nothing but the two numbers."""
    child = np.random.SeedSequence(campaign_seed, spawn_key=(index,))
    return int(child.generate_state(1, np.uint64)[0] >> np.uint64(1))


def make_trials(campaign_seed: int, params: Iterable[dict]) -> list[Trial]:
    """One trial per parameter set, seeded by :func:`trial_seed`."""
    return [Trial(i, trial_seed(campaign_seed, i), dict(p)) for i, p in enumerate(params)]


def execute_trial(fn: Callable[[Trial], dict], trial: Trial, domains: tuple[int, int] | None,
                  graph: bool) -> dict:
    """What a worker runs: claim a ROS domain for a graph trial (once per process), run."""
    if graph:
        from fma_sim.campaign.worker_domains import claim_domain
        claim_domain(domains)
    return fn(trial)
