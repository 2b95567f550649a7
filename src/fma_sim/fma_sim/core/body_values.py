"""Per-body fault values as string-array parameters spell them: ``['cf2:0.3', 'cf4:1']``.

The mocap's ``dropout_bodies`` and the radio's ``<channel>_loss_vehicles`` give one body (or
vehicle) its own probability, beside the node-wide one; like ``propeller_failures`` the list is
the complete set (setting it again replaces it; ``['']`` clears it).
"""
from __future__ import annotations

import math
import re
from typing import Iterable

_ENTRY = re.compile(r'^([A-Za-z][A-Za-z0-9_]*):(.+)$')


def parse_body_probabilities(entries: Iterable[str], known: Iterable[str],
                             what: str) -> dict[str, float]:
    """``{body: probability}``; ValueError naming the bad entry (format, body, range)."""
    known = list(known)
    out: dict[str, float] = {}
    for entry in entries:
        if not entry:
            continue
        match = _ENTRY.match(entry.strip())
        if not match:
            raise ValueError(f'{what} {entry!r}: expected <name>:<probability>, e.g. cf2:0.3')
        body, text = match.group(1), match.group(2)
        if body not in known:
            raise ValueError(f'{what} {entry!r}: unknown {body!r} (known: {", ".join(known)})')
        try:
            p = float(text)
        except ValueError:
            raise ValueError(f'{what} {entry!r}: {text!r} is not a number') from None
        if not (math.isfinite(p) and 0.0 <= p <= 1.0):
            raise ValueError(f'{what} {entry!r}: probability must be in [0, 1]')
        out[body] = p
    return out


def format_body_probabilities(values: dict[str, float]) -> list[str]:
    """The inverse of :func:`parse_body_probabilities`, sorted; ``['']`` when empty."""
    return [f'{b}:{p:g}' for b, p in sorted(values.items())] or ['']
