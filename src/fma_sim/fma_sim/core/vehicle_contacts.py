"""Vehicle-vehicle contacts in MuJoCo: which frames touch, and how fast they met.

The vehicle frames are MuJoCo boxes (``collision_half_size`` of the vehicle file) that collide
with the floor, the nets, the balls and each other; the propellers and arms are visual only.
After every physics step :meth:`VehicleContacts.after_step` looks for contacts whose two geoms
belong to two different vehicles; a pair that starts touching gives one :class:`Collision` with the relative
speed of the two frames at the contact point (linear plus angular velocity, world frame, taken at the first
step of the contact: MuJoCo's soft contact has hardly slowed them yet). The pair may collide
again once it has been apart for ``rearm_s``.

Cost: scanning ``data.contact`` takes 10-20 us a step (the floor contacts of parked vehicles
are many), so it only runs while two vehicles are near: every ``check_every`` steps (10 ms)
the centre distances are compared with the frames' reach plus the distance a relative speed
of ``max_speed`` covers until the next check. A fleet flying apart costs about 1 us a step.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np


@dataclass(frozen=True)
class Collision:
    """Two vehicles touched: names (sorted), sim time, contact point, relative speed."""

    vehicles: tuple[str, str]
    time: float
    position: tuple[float, float, float]
    relative_speed: float               # m/s, |v_a(p) - v_b(p)| at the contact point p
    normal_speed: float                 # m/s, its component along the contact normal

    def as_values(self) -> dict[str, str]:
        return {'vehicles': ','.join(self.vehicles), 'time': f'{self.time:.4f}',
                'position': ','.join(f'{x:.3f}' for x in self.position),
                'relative_speed': f'{self.relative_speed:.3f}',
                'normal_speed': f'{self.normal_speed:.3f}'}


@dataclass
class VehicleContacts:
    """Watches the frame geoms of ``vehicles`` (name -> MuJoCo body id)."""

    model: mujoco.MjModel
    data: mujoco.MjData
    vehicles: dict[str, int]
    half_sizes: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    rearm_s: float = 0.1
    check_every: int = 8                  # steps between proximity checks
    max_speed: float = 20.0               # m/s, fastest relative approach assumed
    events: list[Collision] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._names = list(self.vehicles)
        owner = np.full(self.model.ngeom, -1, dtype=np.intp)
        for k, body in enumerate(self.vehicles.values()):
            owner[self.model.geom_bodyid == body] = k
        self._owner = owner
        self._last_touch: dict[tuple[int, int], float] = {}
        self._velocity = np.zeros(6)
        self._bodies = np.array(list(self.vehicles.values()), dtype=np.intp)
        reach = np.array([np.linalg.norm(self.half_sizes.get(n, (0.3, 0.3, 0.1)))
                          for n in self._names])
        travel = self.max_speed * self.check_every * float(self.model.opt.timestep)
        self._near_distance = reach[:, None] + reach[None, :] + travel
        np.fill_diagonal(self._near_distance, -1.0)
        self._steps = 0
        self._near = True
        self.active = len(self.vehicles) > 1

    def _any_near(self) -> bool:
        p = self.data.xpos[self._bodies]
        d = np.linalg.norm(p[:, None, :] - p[None, :, :], axis=-1)
        return bool(np.any(d < self._near_distance))

    def after_step(self) -> None:
        """Record the pairs that started touching in the step just taken."""
        data = self.data
        if self._steps % self.check_every == 0:
            self._near = self._any_near()
        self._steps += 1
        if not self._near or data.ncon == 0:
            return
        owners = self._owner[data.contact.geom]
        a, b = owners[:, 0], owners[:, 1]
        hits = np.nonzero((a != b) & (np.minimum(a, b) >= 0))[0]
        now = float(data.time)
        for i in hits:
            pair = (int(min(a[i], b[i])), int(max(a[i], b[i])))
            last = self._last_touch.get(pair)
            self._last_touch[pair] = now
            if last is not None and now - last <= self.rearm_s:
                continue                  # the same contact, still going on
            self.events.append(self._collision(pair, int(i), now))

    def _point_velocity(self, vehicle: int, point: np.ndarray) -> np.ndarray:
        body = self.vehicles[self._names[vehicle]]
        mujoco.mj_objectVelocity(self.model, self.data, mujoco.mjtObj.mjOBJ_BODY, body,
                                 self._velocity, 0)          # [angular, linear], world frame
        w, v = self._velocity[:3], self._velocity[3:]
        return v + np.cross(w, point - self.data.xpos[body])

    def _collision(self, pair: tuple[int, int], index: int, now: float) -> Collision:
        contact = self.data.contact[index]
        point = np.array(contact.pos)
        dv = self._point_velocity(pair[0], point) - self._point_velocity(pair[1], point)
        normal = np.array(contact.frame[:3])
        names = tuple(sorted((self._names[pair[0]], self._names[pair[1]])))
        return Collision(vehicles=names, time=now, position=tuple(float(x) for x in point),
                         relative_speed=float(np.linalg.norm(dv)),
                         normal_speed=float(abs(dv @ normal)))

    def pop_events(self) -> list[Collision]:
        out, self.events = self.events, []
        return out
