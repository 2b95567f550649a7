"""Propeller failures as the arena's ``propeller_failures`` parameter spells them.

Each entry is ``<vehicle>:<propeller>`` (1-based, P3 numbering: 1 front, 2 left, 3 rear,
4 right), e.g. ``['cf1:1', 'cf1:3']`` = cf1 lost its front and rear propellers. The list is
the complete set of failed propellers: setting it again replaces the previous set, and an
empty list (or ``['']``) restores every propeller.
"""
from __future__ import annotations

import re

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
