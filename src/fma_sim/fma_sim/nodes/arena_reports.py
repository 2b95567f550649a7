"""What the arena reports: events on ``/fma/events`` (throws, catches, landings, collisions,
propeller failures) and its ``/diagnostics`` status (sim time, real-time factor, lockstep
statistics, per-vehicle motors and bad commands, ball phases)."""
from __future__ import annotations

import time

from fma_msgs_py.conversions import diagnostic_array, event_to_msg
from fma_msgs_py.records import ArenaEvent
from fma_sim.core.ball_bodies import BallEvent


class ArenaReports:
    """Mixin of :class:`fma_sim.nodes.arena.ArenaNode`."""

    def _publish_ball_events(self) -> None:
        for e in self.sim.balls.pop_events():
            self._ball_event(e)

    def _ball_event(self, e: BallEvent) -> None:
        text = {'throw': f'{e.ball} thrown at {e.values.get("speed")} m/s',
                'catch': f'{e.body} caught {e.ball} at {e.values.get("relative_speed")} m/s '
                         f'relative',
                'ball_landed': f'{e.ball} landed at {e.values.get("position")}',
                'net_too_fast': f'{e.ball} hit the net of {e.body} too fast '
                                f'({e.values.get("relative_speed")} m/s > '
                                f'{e.values.get("limit")})'}.get(e.kind, e.kind)
        body = e.body if e.kind in ('catch', 'net_too_fast') else e.ball
        values = {'ball': e.ball, 'time': f'{e.time:.4f}',
                  **{k: str(v) for k, v in e.values.items()}}
        self._event(e.kind, body=body, level=1 if e.kind == 'net_too_fast' else 0,
                    message=text, values=values)
        self.get_logger().info(text)

    def _publish_collisions(self) -> None:
        for c in self.sim.contacts.pop_events():
            text = (f'{c.vehicles[0]} and {c.vehicles[1]} collided at {c.relative_speed:.2f} m/s '
                    f'(normal {c.normal_speed:.2f} m/s)')
            self._event('collision', body=','.join(c.vehicles), level=1, message=text,
                        values=c.as_values())
            self.get_logger().warn(text)

    def _event(self, kind: str, body: str = '', level: int = 0, message: str = '',
               values: dict[str, str] | None = None) -> None:
        self.event_pub.publish(event_to_msg(ArenaEvent(
            stamp=self.sim.time, source='arena', kind=kind, body=body, level=level,
            message=message, values=values or {})))

    def _diagnostics(self) -> None:
        wall = max(time.monotonic() - self.wall_start, 0.0)
        factor = (self.sim.time - 0.0) / wall if wall > 0 else 0.0
        values = {'sim_time': f'{self.sim.time:.3f}', 'real_time_factor': f'{factor:.3f}',
                  'steps': self.sim.steps, 'slipped_sim_time': f'{self.pacer.slipped_s:.3f}'}
        if self.stepper is not None:
            values.update(self.stepper.stats())
        for name in self.sim.vehicle_names:
            values[f'{name}.motors_on'] = str(self.sim.motors_on(name)).lower()
            values[f'{name}.bad_commands'] = self.bad_commands[name]
            values[f'{name}.failed_propellers'] = (
                ','.join(map(str, self.sim.failed_propellers(name))) or 'none')
        for name in self.sim.balls.names:
            values[f'{name}.phase'] = self.sim.balls.phase(name).value
        self.diag_pub.publish(diagnostic_array(
            self.sim.time, 'arena/physics', f'sim {self.sim.time:.2f} s, x{factor:.2f} real time',
            'arena', 0, values))
