"""UWB anchor layouts (P6 §5): the fixed radios' ids and positions, read from a layout file such
as ``config/uwb/p6_default.yaml``. Shared by the simulated ranging (``fma_sim``) and the onboard
estimator (``fma_estimator``), so it lives here, below both."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from fma_msgs_py.config import ConfigError, Section, load_yaml


@dataclass(frozen=True)
class Anchor:
    """A fixed UWB radio: integer id and world position (ENU ``map``, m)."""

    id: int
    position: tuple[float, float, float]


def parse_anchors(data: Any, origin: str) -> tuple[Anchor, ...]:
    """Anchors of an anchor-layout mapping ``{anchors: [{id, position}, ...]}``; a
    :class:`ConfigError` names the file, key and value of any problem."""
    top = Section(data, origin)
    anchors = []
    for s in top.sections('anchors'):
        ident = s.integer('id', minimum=0)
        position = s.vector('position', 3)
        s.done()
        anchors.append(Anchor(ident, tuple(float(v) for v in position)))
    top.done()
    ids = [a.id for a in anchors]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ConfigError(f'{origin}: anchors: duplicate id {", ".join(map(str, dup))}')
    if len(anchors) < 4:
        raise ConfigError(f'{origin}: anchors: need at least 4 anchors for a 3-D position, '
                          f'got {len(anchors)}')
    pos = np.array([a.position for a in anchors])
    if np.linalg.matrix_rank(pos[1:] - pos[0], tol=1e-3) < 3:
        raise ConfigError(f'{origin}: anchors: all anchors lie in one plane or line; '
                          'the position would not be observable')
    return tuple(anchors)


def load_anchors(path: str | Path) -> tuple[Anchor, ...]:
    """Anchors of a layout file such as ``config/uwb/p6_default.yaml``."""
    return parse_anchors(load_yaml(path), str(path))
