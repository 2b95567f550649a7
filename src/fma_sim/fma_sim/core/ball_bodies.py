"""The balls of the arena as MuJoCo bodies: drag, parking, throws, landing and catches.

Bound to the :class:`ArenaSimulation`'s model and data and called around every physics step:

* ``before_step``: quadratic drag (as :func:`balls.drag_force`) on every free ball through
  ``xfrc_applied``; for a caught ball its weight and the catch impulse act on the vehicle at
  the net centre (force and the torque about the centre of mass).
* ``after_step``: a parked ball is put back to its place out of play (1 m outside the +x
  wall, still); a caught ball is moved with its net, at the net-frame point where it was
  caught; a flying ball is tested against every vehicle net (:mod:`catch_detection`) and
  the floor. The outcomes are queued as :class:`BallEvent` (``catch``, ``ball_landed``,
  ``net_too_fast``) for the arena node to publish.

The catch impulse: the ball's momentum relative to the net, shared between ball and
vehicle (factor m_v / (m_v + m_b)), is handed to the vehicle as a constant force over
``CATCH_IMPULSE_TIME`` (a net gives way; P1 does not model the catch). While caught the
ball's weight loads the net; its inertial reaction in manoeuvres is neglected.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import BallConfig, ConfigError, VehicleModel, WorldConfig
from fma_msgs_py.quaternion import ros_from_mujoco
from fma_msgs_py.records import BodyState
from fma_sim.core.balls import BallPhase
from fma_sim.core.catch_detection import net_contact, net_velocity, reach_radius
from fma_sim.core.throws import Throw
from fma_sim.core.world_model import ball_park_position

CATCH_IMPULSE_TIME = 0.05        # s over which a caught ball's relative momentum is absorbed
LANDING_CLEARANCE = 0.003        # m: a ball this close to the floor has landed


@dataclass(frozen=True)
class BallEvent:
    """Something that happened to a ball; ``body`` is the vehicle for a catch."""

    kind: str                    # 'throw', 'catch', 'ball_landed', 'net_too_fast'
    ball: str
    time: float
    body: str = ''
    values: dict[str, float | str] = field(default_factory=dict)


@dataclass
class _Net:
    vehicle: str
    body_id: int
    qpos: slice
    qvel: slice
    model: VehicleModel
    reach_squared: float = 0.0          # squared could_reach() radius about the CoM

    def __post_init__(self) -> None:
        self.reach_squared = reach_radius(self.model.net) ** 2


@dataclass
class _Ball:
    config: BallConfig
    body_id: int
    geom_id: int
    qpos: slice
    qvel: slice
    park: tuple[float, float, float]
    phase: BallPhase = BallPhase.PARKED
    caught_by: _Net | None = None
    local: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))   # in the net
    lever: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))   # from the CoM
    weight: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    impulse_force: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    impulse_steps: int = 0
    too_fast_inside: bool = False


def _cross(a, b) -> NDArray[np.float64]:
    """a x b for 3-vectors (np.cross costs ~10 us a call, this ~1 us)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _fmt3(v) -> str:
    return ','.join(f'{float(x):.4f}' for x in v)


class ArenaBalls:
    """Every ball of a world; ``vehicles`` maps a vehicle name to (body id, qpos slice,
    qvel slice, model) of its free joint."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, world: WorldConfig,
                 vehicles: dict[str, tuple[int, slice, slice, VehicleModel]]) -> None:
        self.model, self.data, self.world = model, data, world
        self.gravity = world.gravity
        self.dt = float(model.opt.timestep)
        self.events: list[BallEvent] = []
        self.nets = [_Net(n, b, q, v, m) for n, (b, q, v, m) in vehicles.items()
                     if m.net is not None]
        self._balls: dict[str, _Ball] = {}
        for i, cfg in enumerate(world.balls):
            body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, cfg.name)
            joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f'{cfg.name}_root')
            qadr, vadr = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
            self._balls[cfg.name] = _Ball(
                config=cfg, body_id=body,
                geom_id=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f'{cfg.name}_geom'),
                qpos=slice(qadr, qadr + 7), qvel=slice(vadr, vadr + 6),
                park=ball_park_position(world, i))
        self.active = bool(self._balls)

    # --- queries ----------------------------------------------------------------------
    @property
    def names(self) -> list[str]:
        return list(self._balls)

    def _ball(self, name: str) -> _Ball:
        try:
            return self._balls[name]
        except KeyError:
            raise ConfigError(f'unknown ball {name!r} (the arena has: '
                              f'{", ".join(self._balls) or "no balls"})') from None

    def phase(self, name: str) -> BallPhase:
        return self._ball(name).phase

    def caught_by(self, name: str) -> str:
        net = self._ball(name).caught_by
        return net.vehicle if net else ''

    def truth(self, name: str) -> BodyState:
        """Ground truth of a ball: world position/velocity, attitude, body angular rate."""
        b = self._ball(name)
        qpos, qvel = self.data.qpos[b.qpos], self.data.qvel[b.qvel]
        return BodyState(stamp=float(self.data.time), position=qpos[:3].copy(),
                         quaternion=ros_from_mujoco(qpos[3:7]), velocity=qvel[:3].copy(),
                         angular_velocity=qvel[3:6].copy())

    def pop_events(self) -> list[BallEvent]:
        events, self.events = self.events, []
        return events

    # --- inputs -----------------------------------------------------------------------
    def throw(self, name: str, throw: Throw) -> BallEvent:
        """Launch ball ``name`` (from wherever it is: parked, landed or caught)."""
        b = self._ball(name)
        self.data.qpos[b.qpos] = [*throw.position, 1.0, 0.0, 0.0, 0.0]
        self.data.qvel[b.qvel] = [*throw.velocity, 0.0, 0.0, 0.0]
        self._release(b)
        b.phase = BallPhase.FLYING
        values: dict[str, float | str] = {'position': _fmt3(throw.position),
                                          'velocity': _fmt3(throw.velocity),
                                          'speed': f'{np.linalg.norm(throw.velocity):.3f}'}
        if throw.target is not None:
            values['target'] = _fmt3(throw.target)
            values['time_to_target'] = f'{throw.time_to_target:.3f}'
        if throw.seed is not None:
            values['seed'] = str(throw.seed)
        event = BallEvent('throw', name, float(self.data.time), values=values)
        self.events.append(event)
        return event

    def park(self, name: str) -> None:
        """Take a ball out of play."""
        b = self._ball(name)
        self._release(b)
        b.phase = BallPhase.PARKED
        self._hold_parked(b)

    def _release(self, b: _Ball) -> None:
        b.caught_by, b.impulse_steps, b.too_fast_inside = None, 0, False
        self.model.geom_contype[b.geom_id] = 1
        self.model.geom_conaffinity[b.geom_id] = 1

    # --- stepping ---------------------------------------------------------------------
    def before_step(self) -> None:
        data = self.data
        for net in self.nets:
            data.xfrc_applied[net.body_id, :3] = 0.0
        qvel = data.qvel
        for b in self._balls.values():
            if b.phase is BallPhase.FLYING or b.phase is BallPhase.LANDED:
                # drag_force() on three floats: this runs every step for every ball in play
                i = b.qvel.start
                vx, vy, vz = qvel[i], qvel[i + 1], qvel[i + 2]
                s = -b.config.drag_coefficient * math.sqrt(vx * vx + vy * vy + vz * vz)
                data.xfrc_applied[b.body_id, :3] = (s * vx, s * vy, s * vz)
            elif b.phase is BallPhase.CAUGHT:
                net = b.caught_by
                force = b.weight
                if b.impulse_steps > 0:
                    force = force + b.impulse_force
                    b.impulse_steps -= 1
                lever = data.xmat[net.body_id].reshape(3, 3) @ b.lever
                data.xfrc_applied[net.body_id, :3] += force
                data.xfrc_applied[net.body_id, 3:] += _cross(lever, force)

    def after_step(self) -> None:
        for b in self._balls.values():
            if b.phase is BallPhase.PARKED:
                self._hold_parked(b)
            elif b.phase is BallPhase.CAUGHT:
                self._carry(b)
            elif b.phase is BallPhase.FLYING:
                self._check_flying(b)

    def _hold_parked(self, b: _Ball) -> None:
        self.data.qpos[b.qpos] = [*b.park, 1.0, 0.0, 0.0, 0.0]
        self.data.qvel[b.qvel] = 0.0
        self.data.xfrc_applied[b.body_id] = 0.0

    def _vehicle_state(self, net: _Net):
        """Position, rotation (from qpos: xmat still holds the pre-step pose), world
        velocity and body rates of a vehicle after the step."""
        qpos, qvel = self.data.qpos[net.qpos], self.data.qvel[net.qvel]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, qpos[3:7])
        return qpos[:3], rot.reshape(3, 3), qvel[:3], qvel[3:6]

    def _carry(self, b: _Ball) -> None:
        """Ball at its catch point r (body frame, from the CoM): p + R r, v + R (w x r)."""
        p, rot, v, w = self._vehicle_state(b.caught_by)
        qpos, qvel = self.data.qpos[b.qpos], self.data.qvel[b.qvel]
        qpos[:3] = p + rot @ b.lever
        qpos[3:7] = self.data.qpos[b.caught_by.qpos][3:7]
        qvel[:3] = v + rot @ _cross(w, b.lever)
        qvel[3:6] = w

    def _check_flying(self, b: _Ball) -> None:
        data = self.data
        qpos, i = data.qpos, b.qpos.start
        x, y, z = qpos[i], qpos[i + 1], qpos[i + 2]
        if z <= b.config.radius + LANDING_CLEARANCE:
            self._land(b)
            return
        for net in self.nets:
            j = net.qpos.start                  # could_reach() on floats (every step)
            dx, dy, dz = x - qpos[j], y - qpos[j + 1], z - qpos[j + 2]
            if dx * dx + dy * dy + dz * dz > net.reach_squared:
                b.too_fast_inside = False
                continue
            now = float(data.time)
            pb, vb = data.qpos[b.qpos][:3], data.qvel[b.qvel][:3]
            p, rot, v, w = self._vehicle_state(net)
            contact = net_contact(pb, vb, p, rot, v, w, net.model.net)
            if contact.caught(net.model.net):
                self._catch(b, net, contact.local_position, vb - net_velocity(v, rot, w,
                                                                              net.model.net))
                return
            if contact.inside and not b.too_fast_inside:
                b.too_fast_inside = True
                self.events.append(BallEvent('net_too_fast', b.config.name, now, net.vehicle, {
                    'relative_speed': f'{contact.relative_speed:.3f}',
                    'limit': f'{net.model.net.catch_speed_limit:g}',
                    'position': _fmt3(pb)}))
            elif not contact.inside:
                b.too_fast_inside = False

    def _land(self, b: _Ball) -> None:
        pb, vb = self.data.qpos[b.qpos][:3], self.data.qvel[b.qvel][:3]
        b.phase = BallPhase.LANDED
        self.events.append(BallEvent('ball_landed', b.config.name, float(self.data.time), values={
            'position': _fmt3(pb), 'speed': f'{np.linalg.norm(vb):.3f}'}))

    def _catch(self, b: _Ball, net: _Net, local: NDArray[np.float64],
               relative_velocity: NDArray[np.float64]) -> None:
        b.phase, b.caught_by, b.local = BallPhase.CAUGHT, net, local.copy()
        b.lever = local + [0.0, 0.0, net.model.net.offset]
        b.weight = np.array([0.0, 0.0, -b.config.mass * self.gravity])
        self.data.xfrc_applied[b.body_id] = 0.0
        m_b, m_v = b.config.mass, net.model.mass
        steps = max(1, int(round(CATCH_IMPULSE_TIME / self.dt)))
        b.impulse_force = (m_b * m_v / (m_b + m_v)) * relative_velocity / (steps * self.dt)
        b.impulse_steps = steps
        self.model.geom_contype[b.geom_id] = 0          # rides in the net, touches nothing
        self.model.geom_conaffinity[b.geom_id] = 0
        self._carry(b)
        speed = float(np.linalg.norm(relative_velocity))
        self.events.append(BallEvent('catch', b.config.name, float(self.data.time), net.vehicle, {
            'ball': b.config.name, 'relative_speed': f'{speed:.3f}',
            'time': f'{float(self.data.time):.4f}', 'position': _fmt3(self.data.qpos[b.qpos][:3]),
            'net_position': _fmt3(local)}))
