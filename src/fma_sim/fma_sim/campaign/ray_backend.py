"""Trials on a Ray cluster (``--ray auto`` or ``--ray host:port``); the optional ``ray`` extra.

Every trial is one Ray task; Ray reruns a task whose worker process or node died (up to
``MAX_RETRIES`` times), and a trial is written to the results file only when its result is back,
so none is lost or counted twice.
"""
from __future__ import annotations

from collections.abc import Callable

from fma_sim.campaign.trials import CampaignError, Trial, execute_trial

MAX_RETRIES = 3


def _ray():
    try:
        import ray
    except ImportError:
        raise CampaignError('--ray needs the ray package: pip install -r requirements-ray.txt '
                            '(or pip install "fma_sim[ray]")') from None
    return ray


def run_on_ray(address: str, trials: list[Trial], fn: Callable[[Trial], dict],
               finished: Callable[[Trial, dict], None], domains: tuple[int, int] | None,
               graph: bool) -> None:
    ray = _ray()
    try:
        ray.init(address=address, ignore_reinit_error=True, log_to_driver=False,
                 logging_level='ERROR', configure_logging=True)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise CampaignError(f'cannot connect to the Ray cluster at {address!r}: '
                            f'{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}'
                            ) from None
    task = ray.remote(max_retries=MAX_RETRIES, retry_exceptions=False)(execute_trial)
    refs = {task.remote(fn, t, domains, graph): t for t in trials}
    try:
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                trial = refs.pop(ref)
                try:
                    result = ray.get(ref)
                except ray.exceptions.RayTaskError as exc:
                    cause = exc.cause if getattr(exc, 'cause', None) is not None else exc
                    raise CampaignError(f'trial {trial.index} (seed {trial.seed}) failed on Ray: '
                                        f'{type(cause).__name__}: {cause}') from None
                except ray.exceptions.RayError as exc:
                    raise CampaignError(f'trial {trial.index} lost on Ray after {MAX_RETRIES} '
                                        f'retries: {type(exc).__name__}; the finished trials are '
                                        f'kept (--resume)') from None
                finished(trial, result)
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)
        ray.shutdown()
