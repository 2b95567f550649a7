"""The thrower: where a ball is launched from and how fast (P1 §9's person throwing a ball).

The *default throw distribution* (:class:`ThrowDistribution`, all draws from one seeded
``numpy`` generator) imitates a person standing a few metres from a hovering vehicle:

* launch point: 3.0-4.0 m horizontally from the vehicle, in a random direction (redrawn
  until the point is 0.5 m inside the arena walls), 1.0-1.6 m above the floor (a hand);
* aim point: the net centre of the vehicle hovering where it is (at least ``hover_height``
  up, plus the 0.18 m net offset), moved by up to 0.7 m horizontally (uniform in a disc)
  and -0.2..+0.3 m vertically: every throw passes within reach of the hovering vehicle;
* time to the aim point: 0.9-1.3 s; the launch velocity that gets there at that time under
  gravity and the ball's quadratic drag is found by shooting on :func:`integrate_flight`.

Over 500 seeds (vehicle hovering at 1 m): launch speeds 5.5-7.6 m/s (median 6.6), balls
arriving at the aim point falling at 5.2-7.0 m/s, flights of 1.1-1.5 s to the floor.
:func:`explicit_throw` is the option of a given position and velocity.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_sim.core.balls import integrate_flight


@dataclass(frozen=True)
class Throw:
    """One throw: launch ``position`` and ``velocity`` (world, SI); for a drawn throw also
    the aim point, the planned time to it and the seed it was drawn with."""

    position: tuple[float, float, float]
    velocity: tuple[float, float, float]
    target: tuple[float, float, float] | None = None
    time_to_target: float | None = None
    seed: int | None = None

    def as_dict(self) -> dict:
        return {k: v for k, v in asdict(self).items() if v is not None}


@dataclass(frozen=True)
class ThrowDistribution:
    """The default throw distribution (see the module docstring); every field can be set."""

    launch_distance: tuple[float, float] = (3.0, 4.0)       # m, horizontal, from the vehicle
    launch_height: tuple[float, float] = (1.0, 1.6)         # m above the floor
    target_radius: float = 0.7                              # m, horizontal spread of the aim
    target_height_offset: tuple[float, float] = (-0.2, 0.3)  # m, vertical spread of the aim
    time_to_target: tuple[float, float] = (0.9, 1.3)        # s
    net_offset: float = 0.18                                # m, P1 §9
    hover_height: float = 1.0                               # m, vehicle height if it is lower
    wall_margin: float = 0.5                                # m, launch point inside the walls
    arena_size: tuple[float, float, float] = field(default=(10.0, 10.0, 10.0))

    def draw(self, vehicle_position: ArrayLike, rng: np.random.Generator, drag_per_mass: float,
             gravity: float = 9.81, seed: int | None = None) -> Throw:
        """One throw at a vehicle at ``vehicle_position``."""
        p = np.asarray(vehicle_position, dtype=float)
        if p.shape != (3,) or not np.all(np.isfinite(p)):
            raise ValueError(f'vehicle position must be 3 finite numbers, got {vehicle_position}')
        net = np.array([p[0], p[1], max(p[2], self.hover_height) + self.net_offset])
        radius = self.target_radius * np.sqrt(rng.uniform())
        angle = rng.uniform(0.0, 2 * np.pi)
        target = net + [radius * np.cos(angle), radius * np.sin(angle),
                        rng.uniform(*self.target_height_offset)]
        half = np.asarray(self.arena_size[:2]) / 2 - self.wall_margin
        for _ in range(200):
            azimuth = rng.uniform(0.0, 2 * np.pi)
            distance = rng.uniform(*self.launch_distance)
            xy = target[:2] + distance * np.array([np.cos(azimuth), np.sin(azimuth)])
            if np.all(np.abs(xy) <= half):
                break
        else:
            raise ValueError(f'no launch point {self.launch_distance} m from {target[:2]} fits '
                             f'inside the arena (walls at +-{self.arena_size[0] / 2:g} m)')
        launch = np.array([xy[0], xy[1], rng.uniform(*self.launch_height)])
        t = float(rng.uniform(*self.time_to_target))
        velocity = aim(launch, target, t, drag_per_mass, gravity)
        return Throw(position=_floats(launch), velocity=_floats(velocity),
                     target=_floats(target), time_to_target=t, seed=seed)


def _floats(v: ArrayLike) -> tuple[float, float, float]:
    x, y, z = (float(a) for a in np.asarray(v, dtype=float))
    return x, y, z


def aim(launch: ArrayLike, target: ArrayLike, flight_time: float, drag_per_mass: float,
        gravity: float = 9.81, iterations: int = 8, tolerance: float = 1e-4
        ) -> NDArray[np.float64]:
    """Launch velocity that carries a ball from ``launch`` to ``target`` in ``flight_time``
    under gravity and drag: start from the drag-free solution, then correct by the miss
    divided by the flight time (a contraction: drag changes the miss by ~k |v| T)."""
    launch, target = np.asarray(launch, dtype=float), np.asarray(target, dtype=float)
    if flight_time <= 0:
        raise ValueError(f'flight time must be > 0, got {flight_time}')
    v = (target - launch) / flight_time + np.array([0.0, 0.0, 0.5 * gravity * flight_time])
    for _ in range(iterations):
        flight = integrate_flight(launch, v, drag_per_mass, gravity, t_max=flight_time,
                                  floor_z=-np.inf, sample_dt=flight_time, rtol=1e-8,
                                  atol=1e-9)
        miss = flight.positions[-1] - target
        if np.linalg.norm(miss) < tolerance:
            break
        v = v - miss / flight_time
    return v


def explicit_throw(position: ArrayLike, velocity: ArrayLike,
                   arena_size: tuple[float, float, float] = (10.0, 10.0, 10.0)) -> Throw:
    """A throw from a given position with a given velocity (checked: finite, in the arena)."""
    p, v = np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)
    if p.shape != (3,) or v.shape != (3,):
        raise ValueError(f'position and velocity must be 3 numbers each, got {list(p)} and '
                         f'{list(v)}')
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
        raise ValueError(f'position and velocity must be finite, got {list(p)} and {list(v)}')
    sx, sy, sz = arena_size
    if abs(p[0]) >= sx / 2 or abs(p[1]) >= sy / 2 or not 0.0 < p[2] < sz:
        raise ValueError(f'launch position {p.tolist()} is outside the arena '
                         f'(x, y in +-{sx / 2:g} m, z in (0, {sz:g}) m)')
    if np.linalg.norm(v) > 30.0:
        raise ValueError(f'launch speed {np.linalg.norm(v):.1f} m/s is beyond a throw (30 m/s)')
    return Throw(position=_floats(p), velocity=_floats(v))


THROW_MODES = ('random', 'explicit')


def plan_throw(mode: str, vehicle_position: ArrayLike, drag_per_mass: float, *,
               position: ArrayLike = (), velocity: ArrayLike = (), seed: int = -1,
               next_seed: np.random.Generator | None = None, gravity: float = 9.81,
               arena_size: tuple[float, float, float] = (10.0, 10.0, 10.0),
               distribution: ThrowDistribution | None = None) -> Throw:
    """The throw the thrower's settings ask for: ``mode`` 'explicit' uses ``position`` and
    ``velocity``; 'random' draws from ``distribution`` (default: the default distribution in
    this arena) with ``seed``, or, for ``seed`` < 0, with a seed taken from ``next_seed``
    (reported in the throw, so the same throw can be asked for again)."""
    if mode not in THROW_MODES:
        raise ValueError(f'throw mode {mode!r} is not one of {", ".join(THROW_MODES)}')
    if mode == 'explicit':
        return explicit_throw(position, velocity, arena_size)
    if seed < 0:
        if next_seed is None:
            raise ValueError('a random throw needs a seed >= 0 or a seed generator')
        seed = int(next_seed.integers(0, 2**31 - 1))
    dist = distribution or ThrowDistribution(arena_size=tuple(arena_size))
    return dist.draw(vehicle_position, np.random.default_rng(seed), drag_per_mass, gravity,
                     seed=seed)


MAX_THROW_SPEED = 30.0          # m/s per axis; a person throws at ~5-10 m/s
MAX_SEED = 2 ** 32 - 1


def check_thrower_settings(values: dict, balls: list[str] | None, vehicles: list[str] | None,
                           arena_size: tuple[float, float, float] = (10.0, 10.0, 10.0)) -> None:
    """Check the arena's ``throw_*`` parameter values (any subset); raises
    ``ValueError('<name>: <problem>')`` for the first unusable one. ``balls``/``vehicles``
    None skip the name checks (``fma throw`` checks before it knows the world); an explicit
    launch position must be inside the arena (``arena_size``: x, y centred, z from 0)."""
    for name, value in values.items():
        if name == 'throw_ball' and value and balls is not None and value not in balls:
            raise ValueError(f'throw_ball: unknown ball {value!r} (the arena has: '
                             f'{", ".join(balls) or "no balls"})')
        if name == 'throw_vehicle' and value and vehicles is not None and value not in vehicles:
            raise ValueError(f'throw_vehicle: unknown vehicle {value!r} (the arena has: '
                             f'{", ".join(vehicles)})')
        if name == 'throw_mode' and value not in THROW_MODES:
            raise ValueError(f'throw_mode: {value!r} is not one of {", ".join(THROW_MODES)}')
        if name in ('throw_position', 'throw_velocity'):
            v = list(value or [])
            if len(v) != 3 or not all(isinstance(x, (int, float)) and math.isfinite(x)
                                      for x in v):
                raise ValueError(f'{name}: must be 3 finite numbers, got {v}')
            sx, sy, sz = arena_size
            if name == 'throw_position' and not (abs(v[0]) <= sx / 2 and abs(v[1]) <= sy / 2
                                                 and 0.0 <= v[2] <= sz):
                raise ValueError(f'throw_position: {v} is outside the arena (x in '
                                 f'[{-sx / 2:g}, {sx / 2:g}], y in [{-sy / 2:g}, {sy / 2:g}], '
                                 f'z in [0, {sz:g}] m)')
            if name == 'throw_velocity' and any(abs(x) > MAX_THROW_SPEED for x in v):
                raise ValueError(f'throw_velocity: {v} exceeds {MAX_THROW_SPEED:g} m/s per axis')
        if name == 'throw_seed' and (not isinstance(value, int) or not -1 <= value <= MAX_SEED):
            raise ValueError(f'throw_seed: must be an integer in [-1, {MAX_SEED}], got {value!r}')
        if name in ('throw_launch_distance', 'throw_launch_height'):
            v = list(value or [])
            if (len(v) != 2 or not all(isinstance(x, (int, float)) and math.isfinite(x)
                                       for x in v) or not 0 < v[0] <= v[1] <= max(arena_size)):
                raise ValueError(f'{name}: must be [min, max] with 0 < min <= max <= '
                                 f'{max(arena_size):g} m, got {v}')
        if name == 'throw_target_radius' and not (isinstance(value, (int, float))
                                                  and 0 <= value < 5):
            raise ValueError(f'throw_target_radius: must be in [0, 5) m, got {value!r}')
