"""Thin constructors of Foxglove SDK scene messages from numpy values (SI units, ``map``)."""
from __future__ import annotations

import math

import numpy as np
from foxglove import messages as fm
from numpy.typing import ArrayLike

from fma_sim.viz.palette import RGBA

WORLD = 'map'
IDENTITY = (0.0, 0.0, 0.0, 1.0)


def timestamp(t: float) -> fm.Timestamp:
    sec = math.floor(t)
    nsec = min(int(round((t - sec) * 1e9)), 999_999_999)
    return fm.Timestamp(int(sec), nsec)


def colour(rgba: RGBA) -> fm.Color:
    r, g, b, a = rgba
    return fm.Color(r=r, g=g, b=b, a=a)


def vec(v: ArrayLike) -> fm.Vector3:
    return fm.Vector3(x=float(v[0]), y=float(v[1]), z=float(v[2]))


def pose(position: ArrayLike, q_xyzw: ArrayLike = IDENTITY) -> fm.Pose:
    q = q_xyzw
    return fm.Pose(position=vec(position), orientation=fm.Quaternion(
        x=float(q[0]), y=float(q[1]), z=float(q[2]), w=float(q[3])))


def points(array: ArrayLike) -> list[fm.Point3]:
    return [fm.Point3(x=float(a), y=float(b), z=float(c))
            for a, b, c in np.asarray(array, dtype=float).reshape(-1, 3)]


def cube(position: ArrayLike, q_xyzw: ArrayLike, size: ArrayLike, rgba: RGBA) -> fm.CubePrimitive:
    return fm.CubePrimitive(pose=pose(position, q_xyzw), size=vec(size), color=colour(rgba))


def sphere(position: ArrayLike, size: ArrayLike, rgba: RGBA,
           q_xyzw: ArrayLike = IDENTITY) -> fm.SpherePrimitive:
    return fm.SpherePrimitive(pose=pose(position, q_xyzw), size=vec(size), color=colour(rgba))


def cylinder(position: ArrayLike, q_xyzw: ArrayLike, size: ArrayLike,
             rgba: RGBA) -> fm.CylinderPrimitive:
    return fm.CylinderPrimitive(pose=pose(position, q_xyzw), size=vec(size), bottom_scale=1.0,
                                top_scale=1.0, color=colour(rgba))


def line(array: ArrayLike, rgba: RGBA, thickness: float = 2.0, *,
         kind: fm.LinePrimitiveLineType = fm.LinePrimitiveLineType.LineStrip) -> fm.LinePrimitive:
    """A line in world coordinates; ``thickness`` in pixels (scale invariant)."""
    return fm.LinePrimitive(type=kind, pose=pose((0, 0, 0)), thickness=thickness,
                            scale_invariant=True, points=points(array), color=colour(rgba))


def text(position: ArrayLike, label: str, rgba: RGBA, font_size: float = 14.0) -> fm.TextPrimitive:
    return fm.TextPrimitive(pose=pose(position), billboard=True, font_size=font_size,
                            scale_invariant=True, color=colour(rgba), text=label)


def arrow(position: ArrayLike, q_xyzw: ArrayLike, length: float, rgba: RGBA) -> fm.ArrowPrimitive:
    """An arrow along the +x axis of the pose."""
    return fm.ArrowPrimitive(pose=pose(position, q_xyzw), shaft_length=0.7 * length,
                             shaft_diameter=0.08 * length, head_length=0.3 * length,
                             head_diameter=0.2 * length, color=colour(rgba))


def entity(entity_id: str, t: float, **primitives: list) -> fm.SceneEntity:
    """A world-frame entity that stays until replaced (every layer is resent whole)."""
    return fm.SceneEntity(timestamp=timestamp(t), frame_id=WORLD, id=entity_id, **primitives)


def replace_all(t: float, entities: list[fm.SceneEntity]) -> fm.SceneUpdate:
    """A scene update that removes the layer's previous entities and draws these."""
    # stamped just before the new entities: Foxglove deletes only entities older than it
    return fm.SceneUpdate(deletions=[fm.SceneEntityDeletion(
        timestamp=timestamp(max(t - 1e-6, 0.0)), type=fm.SceneEntityDeletionType.All)],
        entities=entities)
