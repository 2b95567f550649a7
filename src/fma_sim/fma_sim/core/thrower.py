"""The arena's ball thrower (the ``~/throw`` service of the arena node): one throw from the
``throw_*`` settings, checked, planned (:mod:`.throws`) and launched in the simulation; the
answer is the throw as JSON or a one-line refusal."""
from __future__ import annotations

import json

import numpy as np

from fma_msgs_py.config import ConfigError, WorldConfig
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.core.throws import ThrowDistribution, check_thrower_settings, plan_throw


class Thrower:
    """Throws the world's balls at its vehicles; random throws draw their seeds from ``seed``."""

    def __init__(self, sim: ArenaSimulation, world: WorldConfig, world_name: str,
                 seed: int) -> None:
        self.sim, self.world, self.world_name = sim, world, world_name
        self.seeds = np.random.default_rng([seed, 4711])
        self.last: tuple[str, str] | None = None

    def check(self, settings: dict) -> None:
        """Raises ValueError('<name>: <problem>') for an unusable thrower setting."""
        check_thrower_settings(settings, self.sim.balls.names, self.sim.vehicle_names,
                               tuple(self.world.size))

    def throw(self, settings: dict) -> tuple[bool, str]:
        """Launch one ball as ``settings`` (the ``throw_*`` parameters) say: ``(True, JSON of
        ball, vehicle, time, mode and the throw)`` or ``(False, why not)``; ``last`` names the
        ball and vehicle of the last throw launched."""
        balls = self.sim.balls.names
        if not balls:
            return False, (f'world {self.world_name} has no balls (add a balls: list, '
                           f'see config/worlds/catch.yaml)')
        ball = settings['throw_ball'] or balls[0]
        vehicle = settings['throw_vehicle'] or self.sim.vehicle_names[0]
        world = self.world
        try:
            self.check(settings)
            throw = plan_throw(settings['throw_mode'], self.sim.truth(vehicle).position,
                               world.ball(ball).drag_per_mass,
                               position=list(settings['throw_position']),
                               velocity=list(settings['throw_velocity']),
                               seed=settings['throw_seed'], next_seed=self.seeds,
                               gravity=world.gravity, arena_size=world.size,
                               distribution=ThrowDistribution(
                                   launch_distance=tuple(settings['throw_launch_distance']),
                                   launch_height=tuple(settings['throw_launch_height']),
                                   target_radius=float(settings['throw_target_radius']),
                                   arena_size=tuple(world.size)))
        except (ValueError, ConfigError) as exc:
            return False, f'throw refused: {exc}'
        self.sim.balls.throw(ball, throw)
        self.last = (ball, vehicle)
        return True, json.dumps({'ball': ball, 'vehicle': vehicle, 'time': self.sim.time,
                                 'mode': settings['throw_mode'], **throw.as_dict()})
