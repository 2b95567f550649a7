"""The campaign runner (fma_sim.campaign): seeds, worker counts, resume, dead workers."""
from __future__ import annotations

import json
import os
import signal
import threading
import time

import psutil
import pytest

from campaign_trials import noisy_sum
from fma_sim.campaign import (CampaignError, CampaignOptions, make_trials, run_campaign,
                              trial_seed, wilson_interval)


def _trials(n: int, **params) -> list:
    return make_trials(7, [dict(params) for _ in range(n)])


def test_trial_seeds_depend_on_the_campaign_seed_and_index_only():
    assert trial_seed(7, 3) == trial_seed(7, 3)
    seeds = {trial_seed(7, i) for i in range(1000)}
    assert len(seeds) == 1000 and trial_seed(8, 0) not in seeds
    assert [t.seed for t in make_trials(7, [{}] * 5)] == [trial_seed(7, i) for i in range(5)]


def test_wilson_interval_of_a_catch_rate():
    lo, hi = wilson_interval(45, 50)
    assert lo == pytest.approx(0.7864, abs=1e-3) and hi == pytest.approx(0.9565, abs=1e-3)
    assert wilson_interval(0, 0) != wilson_interval(0, 0)          # nan


def test_same_rows_for_one_and_two_workers_and_the_file_holds_each_once(tmp_path):
    trials = _trials(8, sleep=0.05)
    one = run_campaign('t', trials, noisy_sum, tmp_path / 'a.jsonl', CampaignOptions(workers=1))
    two = run_campaign('t', trials, noisy_sum, tmp_path / 'b.jsonl', CampaignOptions(workers=2))
    assert one == two and [r['index'] for r in one] == list(range(8))
    lines = (tmp_path / 'b.jsonl').read_text().splitlines()
    assert json.loads(lines[0])['trials'] == 8
    assert sorted(json.loads(x)['index'] for x in lines[1:]) == list(range(8))


def test_a_failed_trial_keeps_the_finished_ones_and_resume_runs_only_the_rest(tmp_path):
    log = tmp_path / 'calls.log'
    path = tmp_path / 'r.jsonl'
    trials = make_trials(7, [{'log': str(log), 'fail_at': 5}] * 8)
    with pytest.raises(CampaignError, match=r'trial 5 .* failed: ValueError: this trial fails'):
        run_campaign('t', trials, noisy_sum, path, CampaignOptions(workers=1))
    assert len(path.read_text().splitlines()) == 1 + 5
    with path.open('a') as f:
        f.write('{"index": 5, "se')                                # a torn last line
    # the same campaign (same trials), this time the trial function does not fail
    fixed = [t.__class__(t.index, t.seed, {**t.params, 'fail_at': -1}) for t in trials]
    with pytest.raises(CampaignError, match='belongs to another campaign'):
        run_campaign('t', fixed, noisy_sum, path, CampaignOptions(resume=True))
    log.write_text('')
    import campaign_trials
    original = campaign_trials.noisy_sum

    def no_fail(trial):
        return original(trial.__class__(trial.index, trial.seed, {**trial.params, 'fail_at': -1}))
    rows = run_campaign('t', trials, no_fail, path, CampaignOptions(workers=1, resume=True))
    assert sorted(int(x.split()[0]) for x in log.read_text().splitlines()) == [5, 6, 7]
    full = run_campaign('t', fixed, noisy_sum, tmp_path / 'full.jsonl', CampaignOptions())
    assert [r['result'] for r in rows] == [r['result'] for r in full]


def test_a_killed_worker_loses_no_trial_and_counts_none_twice(tmp_path):
    log = tmp_path / 'calls.log'
    path = tmp_path / 'k.jsonl'
    gate = tmp_path / 'gate'
    # trials 0-2 finish at once, the others wait at the gate: when three rows are on disk both
    # workers are certainly busy, whatever the machine's speed; the gate opens after the kill
    trials = make_trials(7, [{'log': str(log), 'gate': str(gate), 'gate_from': 3}] * 12)
    killed: list[int] = []

    def killer() -> None:
        hang_guard = time.monotonic() + 120
        try:
            while time.monotonic() < hang_guard:
                rows = path.read_text().splitlines()[1:] if path.exists() else []
                calls = [x.split() for x in log.read_text().splitlines()] if log.exists() else []
                gated = {int(pid) for index, pid in calls if int(index) >= 3}
                workers = [p for p in psutil.Process().children()
                           if 'multiprocessing' in ' '.join(p.cmdline())]
                victims = [p for p in workers if p.pid in gated]
                if len(rows) >= 3 and victims:
                    os.kill(victims[0].pid, signal.SIGKILL)
                    killed.append(victims[0].pid)
                    return
                time.sleep(0.02)
        finally:
            gate.touch()
    thread = threading.Thread(target=killer)
    thread.start()
    rows = run_campaign('k', trials, noisy_sum, path, CampaignOptions(workers=2))
    thread.join()
    assert killed, 'no worker was killed'
    calls = [x.split() for x in log.read_text().splitlines()]
    assert any(int(pid) == killed[0] for _, pid in calls)
    assert len(calls) > 12                                     # some trials ran again
    lines = [json.loads(x) for x in path.read_text().splitlines()[1:]]
    assert sorted(r['index'] for r in lines) == list(range(12))  # each exactly once
    reference = run_campaign('k', trials, noisy_sum, tmp_path / 'ref.jsonl', CampaignOptions())
    assert [r['result'] for r in rows] == [r['result'] for r in reference]


def test_bad_options_are_one_line_errors():
    with pytest.raises(ValueError, match='--workers must be >= 1'):
        CampaignOptions(workers=0)
    with pytest.raises(ValueError, match='--domains'):
        CampaignOptions(domains=(300, 310))
