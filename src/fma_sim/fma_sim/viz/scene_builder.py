"""One frame of the arena scene from :class:`SceneInputs`, as Foxglove SDK messages.

Layers (one Foxglove topic each, so the 3D panel can toggle them): see :data:`LAYERS`.
Every dynamic layer is resent whole each frame (delete-all + entities), so what
vanished from the inputs (a finished trajectory, last cycle's candidates) vanishes
from the view. Per vehicle a JSON status (truth, estimate, error, thrusts, failsafe)
feeds Foxglove's Plot panel; events go to a ``foxglove.Log`` channel.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from foxglove import messages as fm

from fma_msgs_py.config import WorldConfig
from fma_msgs_py.records import ArenaEvent
from fma_sim.viz import palette
from fma_sim.viz import primitives as px
from fma_sim.viz.arena_layer import arena_update
from fma_sim.viz.geometry import thin, toward
from fma_sim.viz.scene_inputs import SceneInputs
from fma_sim.viz.vehicle_layer import body_entity, estimate_entity, mocap_entity, transforms

ARENA = '/viz/arena'
LAYERS = {
    ARENA: 'room: floor, 1 m grid, net walls',
    '/viz/vehicles': 'vehicle bodies at the truth pose, propellers (lost = red), failsafe colour + text',
    '/viz/estimates': 'offboard (green) and UWB (magenta) estimates with sigma ellipsoids',
    '/viz/mocap': 'motion-capture measurements (cyan)',
    '/viz/plans': 'planned trajectory (yellow line), reference (yellow ball), catcher candidates',
    '/viz/balls': 'balls at the truth, their predicted flight',
    '/viz/uwb': 'UWB anchors and the ranges being measured',
}
TRANSFORMS = '/viz/transforms'
EVENTS = '/viz/events'
STATUS = '/viz/{vehicle}/status'
LOG_LEVELS = {0: fm.LogLevel.Info, 1: fm.LogLevel.Warning, 2: fm.LogLevel.Error}

STATUS_SCHEMA: dict[str, Any] = {
    'title': 'fma.VehicleStatus',
    'type': 'object',
    'properties': {
        'stamp': {'type': 'number', 'description': 'sim time (s)'},
        'truth': {'type': 'object', 'description': 'true position (m)'},
        'estimate': {'type': 'object', 'description': 'offboard estimate position (m)'},
        'estimate_error_m': {'type': 'number', 'description': '|estimate - truth| (m)'},
        'estimate_sigma_m': {'type': 'number', 'description': 'sqrt(trace P_pos) (m)'},
        'thrust_n': {'type': 'array', 'items': {'type': 'number'}, 'description': 'per propeller (N)'},
        'speed_rad_s': {'type': 'array', 'items': {'type': 'number'}},
        'lost_propellers': {'type': 'array', 'items': {'type': 'integer'}},
        'failsafe_level': {'type': 'integer', 'description': '0 normal, 1 active, 2 emergency'},
        'failsafe': {'type': 'string'},
    },
}


@dataclass(frozen=True)
class SceneSettings:
    sigma: float = 3.0                 # ellipsoid = sigma * standard deviation
    covariance_scale: float = 1.0      # extra magnification of the ellipsoid (1 = true size)
    max_candidates: int = 20           # catcher candidates drawn per cycle (thinned evenly)
    range_window: float = 0.25         # s: ranges newer than this are drawn
    max_trajectory_points: int = 200

    def __post_init__(self) -> None:
        if not self.sigma > 0 or not self.covariance_scale > 0:
            raise ValueError('sigma and covariance_scale must be > 0')
        if self.max_candidates < 0 or self.max_trajectory_points < 2 or not self.range_window > 0:
            raise ValueError('max_candidates >= 0, max_trajectory_points >= 2, range_window > 0')


@dataclass
class Frame:
    """Everything logged for one instant: scene updates, transforms, statuses, new events."""

    stamp: float
    scenes: dict[str, fm.SceneUpdate] = field(default_factory=dict)
    transforms: fm.FrameTransforms | None = None
    status: dict[str, dict[str, Any]] = field(default_factory=dict)
    logs: list[fm.Log] = field(default_factory=list)


def _xyz(v: np.ndarray) -> dict[str, float]:
    return {'x': float(v[0]), 'y': float(v[1]), 'z': float(v[2])}


class SceneBuilder:
    """Draws the arena of one world file; :meth:`frame` is called at the display rate."""

    def __init__(self, world: WorldConfig, settings: SceneSettings | None = None) -> None:
        self.world = world
        self.settings = settings or SceneSettings()
        self.models = {v.name: v.model for v in world.vehicles}
        self.ball_radius = {b.name: float(getattr(b, 'radius', 0.035))
                            for b in getattr(world, 'balls', ())}
        self._empty: set[str] = set()      # layers whose last update drew nothing

    def arena(self, t: float = 0.0) -> fm.SceneUpdate:
        return arena_update(self.world, t)

    def frame(self, inputs: SceneInputs, t: float) -> Frame:
        out = Frame(stamp=t)
        s = self.settings
        vehicles, estimates, mocap, plans, tf = [], [], [], [], []
        for name, vi in inputs.vehicles.items():
            model = self.models.get(name)
            if model is not None:
                vehicles.append(body_entity(name, model, vi, t))
            estimates.append(estimate_entity(f'{name}/estimate', vi.estimate, t, palette.ESTIMATE,
                                             palette.COVARIANCE, s.sigma, s.covariance_scale))
            estimates.append(estimate_entity(f'{name}/uwb_estimate', vi.uwb_estimate, t,
                                             palette.UWB_ESTIMATE, palette.UWB_COVARIANCE,
                                             s.sigma, s.covariance_scale))
            mocap.append(mocap_entity(name, vi, t))
            plans.extend(self._plans(name, vi, t))
            tf.extend(transforms(name, vi, t))
            out.status[STATUS.format(vehicle=name)] = self._status(vi, t)
        balls = []
        for name, bi in inputs.balls.items():
            r = self.ball_radius.get(name, 0.035)
            spheres, lines = [], []
            if bi.truth is not None:
                spheres.append(px.sphere(bi.truth.position, (2 * r,) * 3, palette.BALL))
            if bi.prediction is not None and len(bi.prediction) >= 2:
                lines.append(px.line(bi.prediction, palette.BALL_PREDICTION, 2.0))
            if spheres or lines:
                balls.append(px.entity(f'{name}/ball', t, spheres=spheres, lines=lines))
            if bi.mocap is not None:
                mocap.append(px.entity(f'{name}/mocap', t, spheres=[
                    px.sphere(bi.mocap[1], (0.02, 0.02, 0.02), palette.MOCAP)]))
        layers = {'/viz/vehicles': vehicles, '/viz/estimates': estimates, '/viz/mocap': mocap,
                  '/viz/plans': plans, '/viz/balls': balls, '/viz/uwb': self._uwb(inputs, t)}
        for topic, entities in layers.items():
            drawn = [e for e in entities if e is not None]
            if not drawn and topic in self._empty:
                continue                   # still nothing to draw: the view is already clear
            out.scenes[topic] = px.replace_all(t, drawn)
            if drawn:
                self._empty.discard(topic)
            else:
                self._empty.add(topic)
        out.transforms = fm.FrameTransforms(transforms=tf)
        out.logs = [self._log(e) for e in inputs.new_events]
        inputs.new_events.clear()
        return out

    # --- layers ---------------------------------------------------------------------------
    def _plans(self, name: str, vi, t: float) -> list[fm.SceneEntity]:
        out = []
        if vi.trajectory is not None:
            pts = np.array([p.position for p in vi.trajectory.points], dtype=float)
            keep = thin(len(pts), self.settings.max_trajectory_points)
            if len(keep) >= 2:
                out.append(px.entity(f'{name}/trajectory', t,
                                     lines=[px.line(pts[keep], palette.TRAJECTORY, 3.0)]))
        if vi.reference is not None:
            out.append(px.entity(f'{name}/reference', t, spheres=[
                px.sphere(vi.reference.position, (0.04, 0.04, 0.04), palette.REFERENCE)]))
        if vi.candidates:
            keep = thin(len(vi.candidates), self.settings.max_candidates)
            lines = [px.line(vi.candidates[i].points, vi.candidates[i].rgba, 1.0) for i in keep]
            label = px.text(vi.candidates[keep[0]].points[0] + np.array([0.0, 0.0, 0.5]),
                            f'{len(keep)} of {len(vi.candidates)} candidates', palette.TEXT, 11.0)
            out.append(px.entity(f'{name}/candidates', t, lines=lines, texts=[label]))
        return out

    def _uwb(self, inputs: SceneInputs, t: float) -> list[fm.SceneEntity]:
        if not inputs.anchors:
            return []
        cubes = [px.cube(p, px.IDENTITY, (0.08, 0.08, 0.08), palette.ANCHOR)
                 for p in inputs.anchors.values()]
        texts = [px.text(p + np.array([0.0, 0.0, 0.15]), f'anchor {i}', palette.ANCHOR, 11.0)
                 for i, p in inputs.anchors.items()]
        out = [px.entity('uwb/anchors', t, cubes=cubes, texts=texts)]
        for name, vi in inputs.vehicles.items():
            target = vi.truth or vi.uwb_estimate or vi.estimate
            if target is None:
                continue
            segments = []
            for anchor, (stamp, r) in vi.ranges.items():
                if anchor in inputs.anchors and t - stamp <= self.settings.range_window:
                    a = inputs.anchors[anchor]
                    segments.extend([a, toward(a, target.position, r)])
            if segments:
                out.append(px.entity(f'{name}/uwb_ranges', t, lines=[px.line(
                    np.array(segments), palette.RANGE, 2.0, kind=fm.LinePrimitiveLineType.LineList)]))
        return out

    @staticmethod
    def _status(vi, t: float) -> dict[str, Any]:
        status: dict[str, Any] = {'stamp': t, 'failsafe_level': vi.failsafe_level(),
                                  'failsafe': vi.failsafe_text(),
                                  'lost_propellers': vi.failed_propellers()}
        if vi.truth is not None:
            status['truth'] = _xyz(vi.truth.position)
        if vi.estimate is not None:
            status['estimate'] = _xyz(vi.estimate.position)
            cov = np.asarray(vi.estimate.pose_covariance, dtype=float)[:3, :3]
            status['estimate_sigma_m'] = float(np.sqrt(max(np.trace(cov), 0.0)))
            if vi.truth is not None:
                status['estimate_error_m'] = float(np.linalg.norm(vi.estimate.position
                                                                  - vi.truth.position))
        if vi.rotors is not None:
            status['thrust_n'] = [float(f) for f in vi.rotors.thrusts]
            status['speed_rad_s'] = [float(w) for w in vi.rotors.speeds]
        return status

    @staticmethod
    def _log(event: ArenaEvent) -> fm.Log:
        body = f' [{event.body}]' if event.body else ''
        return fm.Log(timestamp=px.timestamp(event.stamp), level=LOG_LEVELS.get(event.level,
                      fm.LogLevel.Error), message=f'{event.message or event.kind}{body}',
                      name=f'{event.source}/{event.kind}')
