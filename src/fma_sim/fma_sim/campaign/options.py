"""Command-line options shared by every campaign: ``--workers``, ``--ray``, ``--resume``."""
from __future__ import annotations

import argparse
import os
from dataclasses import dataclass


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                     # not on Linux
        return os.cpu_count() or 1


@dataclass(frozen=True)
class CampaignOptions:
    """How to run a campaign's trials (none of it changes the report)."""

    workers: int = 1                           # local worker processes (1 = in this process)
    ray: str | None = None                     # 'auto' or a Ray cluster address
    resume: bool = False                       # skip the trials the results file already has
    domains: tuple[int, int] | None = None     # ROS_DOMAIN_ID range of graph workers
    progress: bool | None = None               # progress bar; None = when stderr is a terminal

    def __post_init__(self) -> None:
        if self.workers < 1:
            raise ValueError(f'--workers must be >= 1, got {self.workers}')
        if self.domains is not None:
            lo, hi = self.domains
            if not 0 <= lo <= hi <= 232:
                raise ValueError(f'--domains must be A-B with 0 <= A <= B <= 232, got {lo}-{hi}')


def _domain_range(text: str) -> tuple[int, int]:
    lo, sep, hi = text.partition('-')
    try:
        return (int(lo), int(hi if sep else lo))
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected A-B (e.g. 201-209), got {text!r}') from None


def add_campaign_arguments(parser: argparse.ArgumentParser, graph: bool = False) -> None:
    """``--workers N``, ``--ray auto|ADDRESS``, ``--resume`` (and ``--domains`` for trials that
    start node graphs)."""
    g = parser.add_argument_group('campaign (where the trials run; the report is the same)')
    g.add_argument('--workers', type=int, default=default_workers(), metavar='N',
                   help=f'local worker processes (default: the cores, {default_workers()}; '
                   '1 = one after another in this process)')
    g.add_argument('--ray', metavar='auto|ADDRESS', default=None,
                   help="send the trials to a running Ray cluster ('auto' or host:port; "
                   'needs the ray extra: pip install -r requirements-ray.txt)')
    g.add_argument('--resume', action='store_true',
                   help='keep the finished trials of the results file beside the report and '
                   'run only the others')
    if graph:
        g.add_argument('--domains', type=_domain_range, default=None, metavar='A-B',
                       help='ROS_DOMAIN_ID range for the worker graphs (one free id each, '
                       'default 102-232; with --workers 1 the graph uses ROS_DOMAIN_ID)')


def options_from_args(args: argparse.Namespace) -> CampaignOptions:
    """Raises ValueError with a one-line message for unusable values."""
    return CampaignOptions(workers=args.workers, ray=args.ray, resume=args.resume,
                           domains=getattr(args, 'domains', None))
