"""The static room (P4 §1): padded floor with a 1 m grid, net walls on the four sides."""
from __future__ import annotations

import numpy as np
from foxglove import messages as fm

from fma_msgs_py.config import WorldConfig
from fma_sim.viz import palette
from fma_sim.viz import primitives as px

NET_SPACING = 1.0     # m between drawn net lines (the real mesh is finer)


def _grid_segments(x_range: tuple[float, float], y_range: tuple[float, float], z: float,
                   spacing: float) -> np.ndarray:
    xs = np.arange(x_range[0], x_range[1] + 1e-9, spacing)
    ys = np.arange(y_range[0], y_range[1] + 1e-9, spacing)
    seg = [((x, y_range[0], z), (x, y_range[1], z)) for x in xs]
    seg += [((x_range[0], y, z), (x_range[1], y, z)) for y in ys]
    return np.array(seg, dtype=float).reshape(-1, 3)


def _wall_segments(half: np.ndarray, height: float, spacing: float) -> np.ndarray:
    """Net lines on the four side walls: verticals every ``spacing`` and horizontals."""
    hx, hy = half
    seg = []
    zs = np.arange(0.0, height + 1e-9, spacing)
    for sx in (-hx, hx):
        for y in np.arange(-hy, hy + 1e-9, spacing):
            seg.append(((sx, y, 0.0), (sx, y, height)))
        for z in zs:
            seg.append(((sx, -hy, z), (sx, hy, z)))
    for sy in (-hy, hy):
        for x in np.arange(-hx, hx + 1e-9, spacing):
            seg.append(((x, sy, 0.0), (x, sy, height)))
        for z in zs:
            seg.append(((-hx, sy, z), (hx, sy, z)))
    return np.array(seg, dtype=float).reshape(-1, 3)


def arena_update(world: WorldConfig, t: float = 0.0) -> fm.SceneUpdate:
    """The room of ``world``: floor slab, floor grid, nets; drawn once (and on reconnect)."""
    size = np.asarray(world.size, dtype=float)
    half = size[:2] / 2
    floor = px.cube((0.0, 0.0, -0.01), px.IDENTITY, (size[0], size[1], 0.02), palette.FLOOR)
    grid = px.line(_grid_segments((-half[0], half[0]), (-half[1], half[1]), 0.001, 1.0),
                   palette.FLOOR_GRID, 1.0, kind=fm.LinePrimitiveLineType.LineList)
    nets = px.line(_wall_segments(half, size[2], NET_SPACING), palette.NET, 1.0,
                   kind=fm.LinePrimitiveLineType.LineList)
    label = px.text((-half[0], -half[1], size[2] + 0.2),
                    f'arena {size[0]:g} x {size[1]:g} x {size[2]:g} m', palette.TEXT, 12.0)
    room = px.entity('arena/room', t, cubes=[floor], lines=[grid, nets], texts=[label])
    return fm.SceneUpdate(entities=[room])
