"""The rosbags typestore of fma: ROS 2 Jazzy's standard types, extended on demand.

A message type missing from rosbags' built-in Jazzy store (a package outside
common_interfaces) is registered from its ``.msg`` file in an ament prefix.
"""
from __future__ import annotations

import os
import sys
from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_typestore, get_types_from_msg
from rosbags.typesys.store import Typestore


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """The shared Jazzy typestore (one per process)."""
    return get_typestore(Stores.ROS2_JAZZY)


def _prefixes() -> list[Path]:
    env = os.environ.get('AMENT_PREFIX_PATH', '')
    found = [Path(p) for p in env.split(os.pathsep) if p]
    return found or [Path(sys.prefix)]


def ensure_type(msgtype: str) -> None:
    """Make ``pkg/msg/Name`` known to :func:`typestore`; raises ``KeyError`` if no definition."""
    store = typestore()
    if msgtype in store.fielddefs:
        return
    package, _, name = msgtype.split('/')
    for prefix in _prefixes():
        path = prefix / 'share' / package / 'msg' / f'{name}.msg'
        if path.is_file():
            store.register(get_types_from_msg(path.read_text(), msgtype))
            return
    raise KeyError(f'no message definition for {msgtype} (not in ROS 2 Jazzy standard types, '
                   f'no share/{package}/msg/{name}.msg in {", ".join(map(str, _prefixes()))})')

