"""Are two bags the same flight? Per topic: message count and a digest of the payload bytes.

Lockstep runs with the same seeds are bit-identical (docs/lockstep.md); what legitimately
differs between two runs is wall time, so the comparison sets it aside:

- ``/diagnostics``: values whose key names wall time (``real_time_factor``, ``wall_*``) and the
  summary line of a status that has one are left out, as are the lockstep barrier's own
  statistics (``lockstep_*``: how the start-up messages fell into rounds); everything else is
  compared.
- ``/rosout``: log stamps are wall time; the (node, level, text) lines are compared as a set
  of counts, except the recorder's own (they name its output directory).
- ``/clock``: a sample equal to the one before is left out (the arena says the time again
  every 0.25 s of wall time while lockstep sim time stands still, e.g. at the end of a run).
- ``/parameter_events``: skipped (nodes announce their parameters at start-up, before or
  after the recorder subscribes, and stamps are wall time).

Every other topic is compared byte for byte, in log-time order.
"""
from __future__ import annotations

import hashlib
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from fma_sim.bag.source import BagSource
from fma_sim.bag.types import typestore

SKIPPED = ('/parameter_events',)
_WALL_KEYS = ('real_time', 'wall')


@dataclass(frozen=True)
class TopicDigest:
    count: int
    digest: str
    payload_bytes: int


def _diagnostics_key(store, raw: bytes) -> bytes:
    msg = store.deserialize_cdr(raw, 'diagnostic_msgs/msg/DiagnosticArray')
    parts = [str((msg.header.stamp.sec, msg.header.stamp.nanosec))]
    for s in msg.status:
        values = [(kv.key, kv.value) for kv in s.values
                  if not any(w in kv.key for w in _WALL_KEYS)
                  and not kv.key.startswith('lockstep_')]
        wall = len(values) != len(s.values)
        parts.append(str((s.name, int(s.level), s.hardware_id, '' if wall else s.message,
                          values)))
    return '|'.join(parts).encode()


def digests(path: str | Path) -> dict[str, TopicDigest]:
    """Count and digest of every topic of the bag at ``path`` (see the module docstring)."""
    source = BagSource(path)
    store = typestore()
    hashes: dict[str, 'hashlib._Hash'] = {}
    counts: Counter = Counter()
    sizes: Counter = Counter()
    logs: Counter = Counter()
    last_clock = None
    for topic, _stamp, raw in source.messages([t for t in source.topics if t not in SKIPPED]):
        if topic == '/clock':
            if raw == last_clock:
                continue
            last_clock = raw
        counts[topic] += 1
        sizes[topic] += len(raw)
        if topic == '/rosout':
            msg = store.deserialize_cdr(raw, 'rcl_interfaces/msg/Log')
            if msg.name != 'recorder':
                logs[(msg.name, int(msg.level), msg.msg)] += 1
            continue
        data = _diagnostics_key(store, raw) if topic == '/diagnostics' else raw
        hashes.setdefault(topic, hashlib.sha256()).update(data)
    if logs:
        hashes['/rosout'] = hashlib.sha256(repr(sorted(logs.items())).encode())
    return {t: TopicDigest(counts[t], hashes[t].hexdigest()[:16], sizes[t]) for t in counts}


def compare(a: str | Path, b: str | Path) -> list[tuple[str, str]]:
    """``(topic, verdict)`` for every topic of either bag; verdict ``'same'`` or a reason."""
    da, db = digests(a), digests(b)
    out = []
    for topic in sorted(set(da) | set(db)):
        x, y = da.get(topic), db.get(topic)
        if x is None or y is None:
            out.append((topic, f'only in {"the first" if y is None else "the second"} bag'))
        elif x.count != y.count:
            out.append((topic, f'{x.count} vs {y.count} messages'))
        elif x.digest != y.digest:
            out.append((topic, f'{x.count} messages, payloads differ'))
        else:
            out.append((topic, 'same'))
    return out
