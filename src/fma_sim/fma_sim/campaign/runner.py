"""Run a campaign's trials in this process, on local worker processes or on a Ray cluster.

Every finished trial goes to the results file at once (see :mod:`.results_file`); the rows are
handed back in trial order, each as it reads back from that file, so the report built from them
is the same for any worker count, any finish order and any number of resumes. A worker that
dies takes its unfinished trials with it: they run again on a fresh pool, the finished ones are
already on disk and are never run (or counted) twice.
"""
from __future__ import annotations

import multiprocessing
import os
import signal
import threading
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

from fma_sim.campaign.options import CampaignOptions
from fma_sim.campaign.progress import CampaignProgress
from fma_sim.campaign.results_file import ResultsFileError, ResultsWriter, header, read_results
from fma_sim.campaign.trials import CampaignError, Trial, execute_trial

TrialFunction = Callable[[Trial], dict]
MAX_POOL_RESTARTS = 3            # worker deaths in a row without any trial finishing


def run_campaign(name: str, trials: list[Trial], fn: TrialFunction, results_path: Path,
                 options: CampaignOptions, settings: dict | None = None,
                 summary: Callable[[list[dict]], str] | None = None,
                 graph: bool = False) -> list[dict]:
    """Run ``fn`` on every trial; rows ``{index, seed, params, result}`` in trial order.

    ``settings`` (JSON) name the campaign in the results file's header together with the trial
    list: ``--resume`` refuses a file of another campaign. ``summary(rows so far)`` is the
    running line beside the progress bar. ``graph`` trials start node graphs: each worker
    process gets its own ROS_DOMAIN_ID (``options.domains``).
    """
    head = header(name, settings or {}, trials)
    done: dict[int, dict] = {}
    if options.resume and results_path.is_file():
        try:
            done = read_results(results_path, head)
        except ResultsFileError as exc:
            raise CampaignError(str(exc)) from None
    pending = [t for t in trials if t.index not in done]
    writer = ResultsWriter(results_path, head, done)
    progress = CampaignProgress(name, len(trials), len(done), options.progress)
    rows = dict(done)

    def finished(trial: Trial, result: dict) -> None:
        rows[trial.index] = writer.append(trial, result)
        progress.advance(summary(list(rows.values())) if summary else '')

    previous = _terminate_as_interrupt()
    try:
        if options.ray:
            from fma_sim.campaign.ray_backend import run_on_ray
            run_on_ray(options.ray, pending, fn, finished, options.domains, graph)
        elif options.workers == 1 or len(pending) <= 1:
            for trial in pending:
                finished(trial, _guarded(fn, trial))
        else:
            _run_on_pool(pending, fn, finished, options, graph)
    except KeyboardInterrupt:
        raise CampaignError(f'interrupted: {len(rows)} of {len(trials)} trials kept in '
                            f'{results_path}; --resume runs the rest') from None
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)
        progress.close()
        writer.close()
    return [rows[t.index] for t in trials]


def _terminate_as_interrupt():
    """SIGTERM (kill, a batch system) stops the campaign like Ctrl-C: the pool is shut down
    and the finished trials are kept. Returns the previous handler (None off the main thread)."""
    if threading.current_thread() is not threading.main_thread():
        return None

    def interrupt(_signum, _frame):
        raise KeyboardInterrupt
    return signal.signal(signal.SIGTERM, interrupt)


def _exit_with_parent(parent: int) -> None:
    """Worker initializer: leave when the campaign's process is gone (killed without cleanup),
    instead of waiting forever on its queue."""
    import time

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(1.0)
        os._exit(1)
    threading.Thread(target=watch, daemon=True).start()


def _guarded(fn: TrialFunction, trial: Trial) -> dict:
    try:
        return fn(trial)
    except (KeyboardInterrupt, CampaignError):
        raise
    except Exception as exc:                             # noqa: BLE001 - named in one line
        raise CampaignError(_failed(trial, exc)) from None


def _failed(trial: Trial, exc: BaseException) -> str:
    return (f'trial {trial.index} (seed {trial.seed}) failed: {type(exc).__name__}: {exc}; '
            f'the finished trials are kept (--resume)')


def _run_on_pool(pending: list[Trial], fn: TrialFunction,
                 finished: Callable[[Trial, dict], None], options: CampaignOptions,
                 graph: bool) -> None:
    """A pool of spawned workers (no fork: parents may hold DDS or MuJoCo threads)."""
    context = multiprocessing.get_context('spawn')
    left = list(pending)
    restarts = 0
    while left:
        pool = ProcessPoolExecutor(max_workers=min(options.workers, len(left)),
                                   mp_context=context, initializer=_exit_with_parent,
                                   initargs=(os.getpid(),))
        futures = {pool.submit(execute_trial, fn, t, options.domains, graph): t for t in left}
        broken = False
        try:
            while futures:
                ready, _ = wait(futures, return_when=FIRST_COMPLETED)
                for future in ready:
                    trial = futures.pop(future)
                    try:
                        result = future.result()
                    except BrokenProcessPool:
                        broken = True
                        continue
                    except Exception as exc:             # noqa: BLE001 - the trial's own error
                        raise CampaignError(_failed(trial, exc)) from None
                    left.remove(trial)
                    restarts = 0
                    finished(trial, result)
                if broken:
                    break
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        if broken:
            restarts += 1
            if restarts > MAX_POOL_RESTARTS:
                raise CampaignError(f'workers died {restarts} times in a row without finishing a '
                                    f'trial ({len(left)} left); the finished trials are kept '
                                    f'(--resume)')
