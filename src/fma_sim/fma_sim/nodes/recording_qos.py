"""The QoS a recorder reads a topic with: matched to what its publishers offer (best effort if
any publisher is, transient local if all are), with a deep reader history."""
from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from fma_sim.bag.writer import QosSpec

RECORD_DEPTH = 5000      # deep reader histories: 6 s of 800 Hz IMU while the recorder is busy


def _nanoseconds(duration) -> int:
    return int(getattr(duration, 'nanoseconds', 0))


def offered_qos(endpoint) -> QosSpec:
    """QoS of one publisher (rclpy ``TopicEndpointInfo``) as plain values."""
    q = endpoint.qos_profile
    return QosSpec(reliability=int(q.reliability), durability=int(q.durability),
                   history=int(q.history), depth=int(q.depth),
                   deadline_ns=_nanoseconds(q.deadline), lifespan_ns=_nanoseconds(q.lifespan),
                   liveliness=int(q.liveliness),
                   liveliness_lease_ns=_nanoseconds(q.liveliness_lease_duration))


def matching_qos(offers: list[QosSpec]) -> QoSProfile:
    """Subscription QoS compatible with every publisher that receives everything it can."""
    best_effort = any(o.reliability == int(ReliabilityPolicy.BEST_EFFORT) for o in offers)
    latched = bool(offers) and all(o.durability == int(DurabilityPolicy.TRANSIENT_LOCAL)
                                   for o in offers)
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=RECORD_DEPTH,
                      reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
                      else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)
