"""Experiment campaigns: independent trials (a seed and parameters each) run on local worker
processes or a Ray cluster, appended to a JSON-lines results file as they finish, and reduced to
the experiment's report in trial order (the same report for any worker count or finish order).

An experiment builds its :class:`Trial` list with :func:`make_trials`, names a module-level
trial function ``fn(trial) -> dict`` (JSON-serialisable) and calls :func:`run_campaign`;
:func:`add_campaign_arguments` gives its parser ``--workers``, ``--ray`` and ``--resume``.
No rclpy here: a trial that starts a node graph imports it itself.
"""
from fma_sim.campaign.options import CampaignOptions, add_campaign_arguments, options_from_args
from fma_sim.campaign.runner import CampaignError, run_campaign
from fma_sim.campaign.stats import wilson_interval
from fma_sim.campaign.trials import Trial, make_trials, trial_seed

__all__ = ['CampaignError', 'CampaignOptions', 'Trial', 'add_campaign_arguments', 'make_trials',
           'options_from_args', 'run_campaign', 'trial_seed', 'wilson_interval']
