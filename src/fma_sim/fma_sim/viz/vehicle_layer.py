"""One vehicle drawn from its model (P3 §5.1 plus layout): frame, propellers, net, estimate.

The body is posed at the ground truth; each propeller is a disc at its position of
:attr:`VehicleModel.propeller_positions`, grey while it spins, dark when stopped, red
with a cross when it is lost (no thrust while another spins, or reported by the
relaxed-hover failsafe). The body colour follows the failsafe level. The estimate is
an axis triad with its position covariance as a sigma ellipsoid.
"""
from __future__ import annotations

import numpy as np
from foxglove import messages as fm
from scipy.spatial.transform import Rotation

from fma_msgs_py.config import VehicleModel
from fma_msgs_py.quaternion import matrix_from_xyzw
from fma_msgs_py.records import BodyState
from fma_sim.viz import palette
from fma_sim.viz import primitives as px
from fma_sim.viz.geometry import compose, ellipsoid
from fma_sim.viz.scene_inputs import VehicleInputs

_YAW90 = tuple(Rotation.from_euler('z', 90, degrees=True).as_quat())
_AXES = np.eye(3)
_AXIS_COLOURS = ((0.9, 0.2, 0.2, 1.0), (0.2, 0.9, 0.2, 1.0), (0.2, 0.4, 1.0, 1.0))


def propeller_radius(model: VehicleModel) -> float:
    """Disc radius drawn for each propeller (0.1 m for the 0.17 m Hummingbird arm)."""
    return min(0.1, 0.6 * model.arm_length)


def body_entity(name: str, model: VehicleModel, inputs: VehicleInputs, t: float) -> fm.SceneEntity | None:
    """Frame, propellers, catching net (if the model has one) and a label, at the truth pose."""
    truth = inputs.truth
    if truth is None:
        return None
    p, q = truth.position, truth.quaternion
    arm = model.arm_length
    level = inputs.failsafe_level()
    body = palette.body_colour(level)
    cubes = []
    for local_q in (px.IDENTITY, _YAW90):
        cp, cq = compose(p, q, (0, 0, 0), local_q)
        cubes.append(px.cube(cp, cq, (2 * arm, 0.02, 0.012), body))
    cp, cq = compose(p, q, (0, 0, 0))
    cubes.append(px.cube(cp, cq, (0.07, 0.07, 0.035), body))
    lost = set(inputs.failed_propellers())
    spinning = inputs.rotors.thrusts if inputs.rotors is not None else None
    radius = propeller_radius(model)
    cylinders, lines, spheres = [], [], []
    for i, offset in enumerate(model.propeller_positions, start=1):
        centre = offset + np.array([0.0, 0.0, 0.02])
        dp, dq = compose(p, q, centre)
        if i in lost:
            rgba = palette.PROPELLER_LOST
            r = 0.7 * radius
            cross = np.array([[r, r, 0], [-r, -r, 0], [r, -r, 0], [-r, r, 0]], dtype=float)
            world = (cross + centre) @ matrix_from_xyzw(q).T + p
            lines.append(px.line(world, palette.PROPELLER_LOST, 4.0,
                                 kind=fm.LinePrimitiveLineType.LineList))
        elif spinning is not None and i <= len(spinning) and abs(spinning[i - 1]) > 0.05:
            rgba = palette.PROPELLER_SPINNING
        else:
            rgba = palette.PROPELLER_STOPPED
        cylinders.append(px.cylinder(dp, dq, (2 * radius, 2 * radius, 0.006), rgba))
    fp, _ = compose(p, q, (arm + 0.03, 0.0, 0.0))
    spheres.append(px.sphere(fp, (0.03, 0.03, 0.03), palette.FRONT))
    net = getattr(model, 'net', None)
    if net is not None:
        npos, nq = compose(p, q, (0.0, 0.0, net.offset))
        cylinders.append(px.cylinder(npos, nq, (2 * net.radius, 2 * net.radius, net.depth),
                                     palette.CATCH_NET))
    label = f'{name}: {inputs.failsafe_text()}'
    if lost:
        label += f'  lost propeller {",".join(map(str, sorted(lost)))}'
    texts = [px.text(p + np.array([0.0, 0.0, 0.3]), label, palette.TEXT)]
    return px.entity(f'{name}/body', t, cubes=cubes, cylinders=cylinders, lines=lines,
                     spheres=spheres, texts=texts)


def _triad(state: BodyState, length: float) -> list[fm.LinePrimitive]:
    tips = (_AXES * length) @ matrix_from_xyzw(state.quaternion).T + state.position
    return [px.line(np.vstack([state.position, tip]), c, 3.0) for tip, c in zip(tips, _AXIS_COLOURS)]


def estimate_entity(entity_id: str, state: BodyState | None, t: float, rgba: palette.RGBA,
                    cov_rgba: palette.RGBA, sigma: float, scale: float) -> fm.SceneEntity | None:
    """Axis triad at the estimate and its ``sigma`` position-covariance ellipsoid (x ``scale``)."""
    if state is None:
        return None
    spheres, texts = [], []
    cov = np.asarray(state.pose_covariance, dtype=float)[:3, :3]
    if np.any(cov != 0.0) and np.all(np.isfinite(cov)):
        size, q = ellipsoid(cov, sigma)
        spheres.append(px.sphere(state.position, np.maximum(size * scale, 1e-4), cov_rgba, q))
        one_sigma = np.sqrt(np.clip(np.diag(cov), 0.0, None)) * 1e3
        texts.append(px.text(state.position + np.array([0.0, 0.0, -0.15]),
                             'sigma ' + ' '.join(f'{s:.1f}' for s in one_sigma) + ' mm',
                             rgba, 11.0))
    spheres.append(px.sphere(state.position, (0.025, 0.025, 0.025), rgba))
    return px.entity(entity_id, t, lines=_triad(state, 0.12), spheres=spheres, texts=texts)


def mocap_entity(name: str, inputs: VehicleInputs, t: float) -> fm.SceneEntity | None:
    """The motion-capture measurement: a marker ball with the measured axes."""
    if inputs.mocap is None:
        return None
    _, p, q = inputs.mocap
    state = BodyState(stamp=t, position=p, quaternion=q, velocity=np.zeros(3),
                      angular_velocity=np.zeros(3))
    return px.entity(f'{name}/mocap', t, spheres=[px.sphere(p, (0.02, 0.02, 0.02), palette.MOCAP)],
                     lines=_triad(state, 0.08))


def transforms(name: str, inputs: VehicleInputs, t: float) -> list[fm.FrameTransform]:
    """``map`` -> ``<v>/base_link`` (truth) and ``map`` -> ``<v>/estimate``."""
    out = []
    for child, state in ((f'{name}/base_link', inputs.truth), (f'{name}/estimate', inputs.estimate)):
        if state is None:
            continue
        x, y, z, w = (float(a) for a in state.quaternion)
        out.append(fm.FrameTransform(timestamp=px.timestamp(state.stamp), parent_frame_id=px.WORLD,
                                     child_frame_id=child, translation=px.vec(state.position),
                                     rotation=fm.Quaternion(x=x, y=y, z=z, w=w)))
    return out
