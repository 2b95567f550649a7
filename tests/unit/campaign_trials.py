"""Trial functions of the campaign runner's tests (importable by spawned workers)."""
from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np


def noisy_sum(trial) -> dict:
    """A result that depends on nothing but the trial's seed and parameters; logs its pid.
    ``gate``: trials from ``gate_from`` on wait until that file exists (the test decides when
    they may finish, instead of racing them with sleeps)."""
    log = trial.params.get('log')
    if log:
        with open(log, 'a') as f:
            f.write(f'{trial.index} {os.getpid()}\n')
    time.sleep(float(trial.params.get('sleep', 0.0)))
    gate = trial.params.get('gate')
    if gate and trial.index >= trial.params.get('gate_from', 0):
        hang_guard = time.monotonic() + 120          # the test opens the gate long before
        while not os.path.exists(gate) and time.monotonic() < hang_guard:
            time.sleep(0.01)
    if trial.index == trial.params.get('fail_at'):
        raise ValueError('this trial fails on purpose')
    x = np.random.default_rng(trial.seed).standard_normal(4)
    return {'sum': float(x.sum()), 'first': float(x[0]), 'pid_free': True}


def exists(path: str) -> bool:
    return Path(path).exists()
