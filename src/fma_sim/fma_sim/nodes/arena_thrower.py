"""The arena's thrower: the ``throw_*`` parameters and the ``~/throw`` service
(:class:`fma_sim.core.thrower.Thrower` decides; this mixin is the ROS side of it)."""
from __future__ import annotations

from fma_msgs_py.node_process import ParameterError, declare
from fma_sim.core.thrower import Thrower
from fma_sim.core.throws import ThrowDistribution

THROW_PARAMS = ('throw_ball', 'throw_vehicle', 'throw_mode', 'throw_position', 'throw_velocity',
                'throw_seed', 'throw_launch_distance', 'throw_launch_height',
                'throw_target_radius')


class ArenaThrowing:
    """Mixin of :class:`fma_sim.nodes.arena.ArenaNode`."""

    def _declare_thrower(self, seed: int) -> None:
        declare(self, 'throw_ball', '', "ball the next ~/throw launches ('' = the world's first)")
        declare(self, 'throw_vehicle', '', "vehicle a random throw is aimed at ('' = the first)")
        declare(self, 'throw_mode', 'random', "'random': the default throw distribution "
                "(fma_sim/core/throws.py); 'explicit': throw_position + throw_velocity")
        declare(self, 'throw_position', [4.0, 0.0, 1.2], 'explicit launch position (m, map)')
        declare(self, 'throw_velocity', [-4.0, 0.0, 4.0], 'explicit launch velocity (m/s, map)')
        declare(self, 'throw_seed', -1, 'seed of a random throw; -1 = the next of the '
                'arena seed\'s sequence (the throw event reports the seed used)', minimum=-1)
        default = ThrowDistribution()
        declare(self, 'throw_launch_distance', list(default.launch_distance),
                'random throw: [min, max] horizontal launch distance from the vehicle (m)')
        declare(self, 'throw_launch_height', list(default.launch_height),
                'random throw: [min, max] launch height above the floor (m)')
        declare(self, 'throw_target_radius', default.target_radius,
                'random throw: horizontal spread of the aim point about the hovering net (m)',
                minimum=0.0)
        self.thrower = Thrower(self.sim, self.world, str(self.world_path), seed)
        try:
            self.thrower.check({n: self.get_parameter(n).value for n in THROW_PARAMS})
        except ValueError as exc:
            raise ParameterError(f'parameter arena.{exc}') from None

    def _on_throw(self, _request, response):
        """~/throw: launch a ball as the throw_* parameters say (:class:`Thrower`)."""
        response.success, response.message = self.thrower.throw(
            {n: self.get_parameter(n).value for n in THROW_PARAMS})
        if response.success:
            ball, vehicle = self.thrower.last
            self.get_logger().info(f'throw {ball} at {vehicle}: {response.message}')
        elif response.message.startswith('throw refused'):
            self.get_logger().warn(response.message)
        return response
