"""Propeller failures as the arena's ``propeller_failures`` parameter spells them.

Each entry is ``<vehicle>:<propeller>`` (1-based, P3 numbering: 1 front, 2 left, 3 rear,
4 right), e.g. ``['cf1:1', 'cf1:3']`` = cf1 lost its front and rear propellers. The list is
the complete set of failed propellers: setting it again replaces the previous set, and an
empty list (or ``['']``) restores every propeller.
"""
from __future__ import annotations

import re

from fma_sim.core.fault_windows import FaultSchedule

_ENTRY = re.compile(r'^([a-z][a-z0-9_]*):([0-9]+)$')


def parse_propeller_failures(entries: list[str], propellers: dict[str, int]
                             ) -> dict[str, set[int]]:
    """``{vehicle: failed propellers}`` for every vehicle of ``propellers`` (name -> count).

    Raises ValueError naming the bad entry (format, unknown vehicle, index out of range).
    """
    failed: dict[str, set[int]] = {name: set() for name in propellers}
    for entry in entries:
        if not entry:
            continue
        match = _ENTRY.match(entry.strip())
        if not match:
            raise ValueError(f'propeller failure {entry!r}: expected <vehicle>:<propeller>, '
                             f'e.g. cf1:2')
        vehicle, index = match.group(1), int(match.group(2))
        if vehicle not in propellers:
            raise ValueError(f'propeller failure {entry!r}: unknown vehicle {vehicle!r} '
                             f'(the arena has: {", ".join(propellers)})')
        if not 1 <= index <= propellers[vehicle]:
            raise ValueError(f'propeller failure {entry!r}: {vehicle} has propellers '
                             f'1..{propellers[vehicle]}')
        failed[vehicle].add(index)
    for vehicle, lost in failed.items():
        if len(lost) == propellers[vehicle]:
            raise ValueError(f'propeller failure: {vehicle} cannot lose all '
                             f'{propellers[vehicle]} propellers')
    return failed


class PropellerSchedule:
    """The arena's failed propellers: the ``propeller_failures`` set and the scheduled
    ``propeller_failure_windows`` (``'cf1:2@12.0..13.0'``, :mod:`fma_sim.core.fault_windows`)."""

    def __init__(self, propellers: dict[str, int]) -> None:
        self.propellers = dict(propellers)
        self.static: list[str] = []
        self.windows = FaultSchedule()

    def set(self, failures: list[str], windows: list[str] | None = None) -> None:
        """Replace the static set and (not None) the windows; ValueError naming the parameter,
        also when a vehicle would lose every propeller with all of its windows at once."""
        schedule = self.windows
        if windows is not None:
            targets = [f'{v}:{i}' for v, n in self.propellers.items() for i in range(1, n + 1)]
            schedule = FaultSchedule.parse(windows, targets, what='propeller_failure_windows')
        try:
            parse_propeller_failures(failures, self.propellers)
        except ValueError as exc:
            raise ValueError(f'propeller_failures: {exc}') from None
        try:
            parse_propeller_failures([*failures, *(w.target for w in schedule.windows)],
                                     self.propellers)
        except ValueError as exc:
            raise ValueError(f'propeller_failure_windows: with propeller_failures, {exc}') \
                from None
        self.static = [f for f in failures if f]
        self.windows = schedule.replacing(self.windows)

    def entries(self, t: float) -> list[str]:
        """Every failed propeller at sim time ``t`` (the static ones and the active windows')."""
        return self.static + [w.target for w in self.windows.active(t)]
