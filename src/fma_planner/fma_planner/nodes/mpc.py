"""mpc: interception MPC of P2 for one vehicle (shrinking horizon, replans every cycle).

Subscribes ``/<v>/planner/target`` (InterceptionTarget: end state at a sim time, NaN =
free; the same interface as the catcher's ``planner: mpc`` output) and
``/<v>/estimate/odom``; every ``rate_hz`` (sim time) it solves the P2 problem from the
estimate to the target and publishes the plan on ``/<v>/trajectory`` for the tracking
controller. When the solver finds no solution or answers after ``timeout``, nothing is
published, so the controller keeps flying the previous plan (P2 §4). Per cycle: outcome,
solve time, horizon and cost on ``/<v>/mpc/status``; a summary on ``/diagnostics`` at 1 Hz.
Logic: :mod:`fma_planner.core.interception_mpc.replanner`.
"""
from __future__ import annotations

import math
from collections import Counter

from diagnostic_msgs.msg import KeyValue
from nav_msgs.msg import Odometry
from rclpy.node import Node
from trajectory_msgs.msg import MultiDOFJointTrajectory

from fma_msgs_py import topics
from fma_msgs_py.conversions import (MessageError, diagnostic_array, msg_to_target,
                                     odometry_to_state, trajectory_to_msg)
from fma_msgs_py.dataclass_params import declare_dataclass
from fma_msgs_py.namespaces import declare_vehicle
from fma_msgs_py.node_process import ParameterError, WarningThrottle, declare, run_node
from fma_msgs_py.quaternion import yaw_from_quaternion_xyzw
from fma_msgs_py.records import BodyState
from fma_planner.core.interception_mpc import make_backend
from fma_planner.core.interception_mpc.limits import VehicleInputLimits
from fma_planner.core.interception_mpc.replanner import ReplanConfig, Replanner, ReplanResult

# level of /<v>/mpc/status per outcome: 0 new plan, 1 previous plan kept, 2 nothing to fly
_LEVEL_WITH_FALLBACK = 1
_LEVEL_WITHOUT = 2
# end masks (position, velocity, acceleration fixed) set up at start: the full end state,
# free velocity (P1 §9 catch) and free acceleration
_WARM_MASKS = ((True, True, True), (True, False, True), (True, True, False))


class MpcNode(Node):
    """Thin adapter around :class:`Replanner`."""

    def __init__(self) -> None:
        super().__init__('mpc')
        self.vehicle = declare_vehicle(self, 'vehicle to plan for')
        rate_hz = float(declare(self, 'rate_hz', 50.0, 'replanning rate (Hz, sim time); '
                                'P2: the controller rate', minimum=1.0, maximum=500.0))
        try:
            limits = declare_dataclass(self, VehicleInputLimits).boxes()
            config = declare_dataclass(self, ReplanConfig, limits=limits)
            self.backend_name = declare(self, 'backend', 'piqp', "QP solver: 'piqp' or 'quadprog'")
            backend = make_backend(self.backend_name)
            topics.TRAJECTORY.name(vehicle=self.vehicle)
        except ValueError as exc:
            raise ParameterError(f'mpc: {exc}') from None
        self.estimate_timeout = declare(self, 'estimate_timeout', 0.2,
                                        'no estimate for this long (s): do not plan',
                                        minimum=1e-3)
        self.replanner = Replanner(config, backend)
        warm = self.replanner.warm_up(_WARM_MASKS) if declare(
            self, 'warm_up', True, 'set the solver up for every horizon at start') else 0.0
        self.state: BodyState | None = None
        self.state_time = -math.inf
        self.counts: Counter[str] = Counter()
        self.max_solve = 0.0
        self._warnings = WarningThrottle(self)
        self._last_diag = -math.inf
        v = self.vehicle
        self.traj_pub = topics.create_publisher(self, topics.TRAJECTORY, vehicle=v)
        self.status_pub = topics.create_publisher(self, topics.MPC_STATUS, vehicle=v)
        self.diag_pub = topics.create_publisher(self, topics.DIAGNOSTICS)
        topics.create_subscription(self, topics.INTERCEPT_TARGET, self._on_target, vehicle=v)
        topics.create_subscription(self, topics.ESTIMATE_ODOM, self._on_estimate, vehicle=v)
        self.create_timer(1.0 / rate_hz, self._tick)
        ax = limits.axes
        self.get_logger().info(
            f'interception MPC for {v} at {rate_hz:g} Hz, {self.backend_name}, dt '
            f'{config.dt:g} s, N <= {config.max_steps}; boxes x/y +-{ax[0].acc_max:.2f}, '
            f'z [{ax[2].acc_min:.2f}, {ax[2].acc_max:.2f}] m/s^2, |j| <= {ax[0].jerk_max:.2f} m/s^3; '
            f'solver set up in {warm:.2f} s')

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _on_estimate(self, msg: Odometry) -> None:
        try:
            self.state = odometry_to_state(msg)
        except MessageError as exc:
            self._warnings.warn('estimate', f'ignoring estimate: {exc}')
            return
        self.state_time = self._now()

    def _on_target(self, msg: MultiDOFJointTrajectory) -> None:
        try:
            target = msg_to_target(msg)
        except MessageError as exc:
            self._warnings.warn('target', f'ignoring interception target: {exc}')
            return
        now = self._now()
        if target.time <= now:
            self._warnings.warn('target', f'ignoring interception target at {target.time:.3f} s: '
                                          f'not after now ({now:.3f} s)')
            return
        yaw = 0.0 if self.state is None else yaw_from_quaternion_xyzw(self.state.quaternion)
        if self.replanner.target is None:
            self.get_logger().info(f'target at t={target.time:.3f} s: {target.position}')
        self.replanner.set_target(target, yaw)

    def _tick(self) -> None:
        now = self._now()
        if self.replanner.target is None:
            self._maybe_diagnostics(now)
            return
        if self.state is None or now - self.state_time > self.estimate_timeout:
            self._warnings.warn('stale', 'no fresh estimate: not planning')
            result = ReplanResult('no_estimate', has_fallback=False, message='no fresh estimate')
        else:
            try:
                result = self.replanner.step(now, self.state.position, self.state.velocity)
            except ValueError as exc:          # bad numbers must never kill the node
                result = ReplanResult('failed', message=str(exc))
        if result.trajectory is not None:
            self.traj_pub.publish(trajectory_to_msg(result.trajectory, self.vehicle))
        elif result.outcome not in ('done', 'idle'):
            self._warnings.warn(result.outcome, f'mpc: {result.message}'
                                + ('; flying the previous plan' if result.has_fallback else ''))
        if result.outcome == 'done':
            self.get_logger().info(f'mpc: {result.message}')
            self.replanner.clear()
        self.counts[result.outcome] += 1
        if math.isfinite(result.solve_time):
            self.max_solve = max(self.max_solve, result.solve_time)
        self._publish_status(now, result)
        self._maybe_diagnostics(now)

    def _publish_status(self, now: float, r: ReplanResult) -> None:
        level = (0 if r.trajectory is not None or r.outcome == 'done'
                 else _LEVEL_WITH_FALLBACK if r.has_fallback else _LEVEL_WITHOUT)
        values = [KeyValue(key='outcome', value=r.outcome),
                  KeyValue(key='horizon_steps', value=str(r.steps)),
                  KeyValue(key='horizon_s', value=f'{r.steps * self.replanner.config.dt:.3f}'),
                  KeyValue(key='solve_ms', value='' if math.isnan(r.solve_time)
                           else f'{1e3 * r.solve_time:.3f}'),
                  KeyValue(key='cost', value='' if math.isnan(r.cost) else f'{r.cost:.4g}'),
                  KeyValue(key='previous_plan', value=str(r.has_fallback and r.trajectory is None).lower()),
                  KeyValue(key='backend', value=self.backend_name)]
        self.status_pub.publish(diagnostic_array(now, f'mpc/{self.vehicle}', r.message or r.outcome,
                                                 self.vehicle, level, values))

    def _maybe_diagnostics(self, now: float) -> None:
        if 0.0 <= now - self._last_diag < 1.0:
            return
        self._last_diag = now
        values = [KeyValue(key=k, value=str(v)) for k, v in sorted(self.counts.items())]
        values.append(KeyValue(key='max_solve_ms', value=f'{1e3 * self.max_solve:.3f}'))
        values.append(KeyValue(key='has_target', value=str(self.replanner.target is not None).lower()))
        self.diag_pub.publish(diagnostic_array(
            now, f'{self.get_name()}/{self.vehicle}',
            'planning' if self.replanner.target else 'waiting for a target', self.vehicle, 0, values))


def main(args: list[str] | None = None) -> int:
    return run_node(lambda: MpcNode(), args)


if __name__ == '__main__':
    raise SystemExit(main())
