"""Which fma topic feeds which scene input: the one table the bag-to-scene writer uses."""
from __future__ import annotations

import re

from fma_msgs_py import topics

INPUTS: tuple[tuple[topics.TopicSpec, str], ...] = (
    (topics.TRUTH_ODOM, 'truth'), (topics.ESTIMATE_ODOM, 'estimate'),
    (topics.UWB_ESTIMATE, 'uwb_estimate'), (topics.MOCAP_POSE, 'mocap_pose'),
    (topics.MOCAP_POINT, 'mocap_point'), (topics.ROTORS, 'rotors'),
    (topics.TRAJECTORY, 'trajectory'), (topics.REFERENCE, 'reference'),
    (topics.FAILSAFE_STATE, 'failsafe'), (topics.CATCHER_CANDIDATES, 'candidates'),
    (topics.UWB_RANGE, 'uwb_range'), (topics.BALL_PREDICTION, 'ball_prediction'),
    (topics.EVENTS, 'events'), (topics.UWB_ANCHORS, 'anchors'),
)
_NAME = r'([A-Za-z][A-Za-z0-9_]*)'


def _regex(pattern: str) -> re.Pattern:
    return re.compile('^' + re.escape(pattern).replace(r'\{vehicle\}', _NAME)
                      .replace(r'\{body\}', _NAME) + '$')


_COMPILED = [(_regex(spec.pattern), spec, kind) for spec, kind in INPUTS]


def classify(topic: str, msgtype: str | None = None) -> tuple[str, str] | None:
    """(scene input kind, body name or '') of a topic, or None if the scene does not use it.

    ``msgtype`` (``pkg/msg/Name``), when given, must match the spec's type too.
    """
    for regex, spec, kind in _COMPILED:
        m = regex.match(topic)
        if m and (msgtype is None or msgtype == spec.msg_type):
            return kind, (m.group(1) if m.groups() else '')
    return None
