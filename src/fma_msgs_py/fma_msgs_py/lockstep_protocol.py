"""The lockstep barrier's wire format: two hidden topics of ``std_msgs/String`` (JSON).

- ``/_lockstep/report``: member -> coordinator. A *hello* (``{"m", "label", "hello": 1,
  "subs", "pubs", "match", "due"}``, repeated every 0.2 s until the first go) or a *done*
  (``{"m", "t", "r", "sent", "due"[, "subs"]}``) after each round it ran.
- ``/_lockstep/go/<member>``: coordinator -> member: ``{"t", "r", "totals"[, "start"]}``.

Topic names starting with ``_`` are hidden from ``ros2 topic list`` (as hidden nodes are).
``FMA_LOCKSTEP`` (environment) makes a process a member: ``fma launch --lockstep`` sets it for
every node process; by hand, set it for every node beside ``-p lockstep:=true`` on the arena.
"""
from __future__ import annotations

import json
import os
from typing import Any

ENV = 'FMA_LOCKSTEP'
REPORT_TOPIC = '/_lockstep/report'
_GO_PREFIX = '/_lockstep/go/'


def requested() -> bool:
    """True when this process was started as a lockstep member (``FMA_LOCKSTEP``)."""
    return os.environ.get(ENV, '0') not in ('', '0', 'false', 'False')


def go_topic(member: str) -> str:
    return _GO_PREFIX + member


def qos() -> Any:
    """Reliable, deep: no barrier message may be lost or displaced."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def encode(payload: dict) -> Any:
    from std_msgs.msg import String
    return String(data=json.dumps(payload, separators=(',', ':')))


def decode(msg: Any) -> dict | None:
    """The payload of a barrier message, or None if it is not one (logged by the caller)."""
    try:
        payload = json.loads(msg.data)
    except (ValueError, AttributeError):
        return None
    return payload if isinstance(payload, dict) and isinstance(payload.get('m', ''), str) \
        else None
