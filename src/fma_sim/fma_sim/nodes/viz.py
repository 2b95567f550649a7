"""viz: the arena live in Foxglove (a Foxglove WebSocket server on localhost).

Streams the room and its nets, each vehicle with its propellers (a lost one in red),
balls, UWB anchors and ranges, mocap measurements, the estimate beside the truth with
its covariance ellipsoid, the planned trajectory, the catcher's candidates and the
failsafe state, with the Foxglove SDK's scene schemas (open
``config/foxglove/fma_layout.json`` in Foxglove, connect to ``ws://localhost:<port>``).
The server speaks the SDK's subprotocol ``foxglove.sdk.v1`` only: a client offering just
``foxglove.websocket.v1`` is refused with HTTP 400.

Cheap by construction: the inputs are read by a second, never-spun node (``/_viz_inputs`` (hidden)
in ``ros2 node list``: subscriptions only, no parameters or services) whose
subscriptions keep only the newest sample(s) (DDS history depth 1 for state topics);
a steady-clock timer at ``rate_hz`` takes them, builds one frame
(:mod:`fma_sim.viz.scene_builder`) and logs it. No Python runs per 200 Hz message. The
frame's sim time is the newest ground-truth stamp, so ``use_sim_time`` is switched off and
``/clock`` not read at all (rclpy's time source would run a callback for each of its 400
messages a second; even untaken, each DDS sample costs the receive thread).
"""
from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter

from fma_msgs_py import topics
from fma_msgs_py.config import ConfigError, load_world
from fma_msgs_py.node_process import ParameterError, declare, run_node
from fma_sim.viz.channels import SceneChannels, ns, start_server
from fma_sim.viz.scene_builder import SceneBuilder, SceneSettings
from fma_sim.viz.scene_inputs import SceneInputs

# (topic spec, scene input kind, placeholder, bodies it applies to, samples kept between frames)
_VEHICLE_INPUTS = (
    (topics.TRUTH_ODOM, 'truth', 'body', 1), (topics.ESTIMATE_ODOM, 'estimate', 'vehicle', 1),
    (topics.UWB_ESTIMATE, 'uwb_estimate', 'vehicle', 1), (topics.MOCAP_POSE, 'mocap_pose', 'vehicle', 1),
    (topics.ROTORS, 'rotors', 'vehicle', 1), (topics.TRAJECTORY, 'trajectory', 'vehicle', 1),
    (topics.REFERENCE, 'reference', 'vehicle', 1), (topics.FAILSAFE_STATE, 'failsafe', 'vehicle', 10),
    (topics.CATCHER_CANDIDATES, 'candidates', 'vehicle', 1), (topics.UWB_RANGE, 'uwb_range', 'vehicle', 50),
)
_BALL_INPUTS = (
    (topics.TRUTH_ODOM, 'truth', 'body', 1), (topics.MOCAP_POINT, 'mocap_point', 'body', 1),
    (topics.BALL_PREDICTION, 'ball_prediction', 'body', 1),
)
_GLOBAL_INPUTS = ((topics.EVENTS, 'events', 100), (topics.UWB_ANCHORS, 'anchors', 1))
_MAX_TAKE = 100        # per input and frame: a flood cannot stall the timer


class VizNode(Node):
    def __init__(self) -> None:
        super().__init__('viz')
        if self.get_parameter('use_sim_time').value:    # sim time = newest truth stamp
            self.set_parameters([Parameter('use_sim_time', value=False)])
        world_file = declare(self, 'world_file', 'config/worlds/single.yaml',
                             'world file: room size, vehicles, balls (as the arena node)')
        host = declare(self, 'host', '127.0.0.1', 'address the Foxglove server listens on')
        port = declare(self, 'port', 8765, 'Foxglove WebSocket port (0 = any free port)',
                       minimum=0, maximum=65535)
        self.rate_hz = declare(self, 'rate_hz', 20.0, 'scene updates per wall second',
                               minimum=0.5, maximum=200.0)
        self.arena_period = declare(self, 'arena_period', 2.0,
                                    'wall s between resends of the static room (late clients)',
                                    minimum=0.1, maximum=60.0)
        try:
            settings = SceneSettings(
                sigma=declare(self, 'sigma', 3.0, 'covariance ellipsoid: this many std deviations',
                              minimum=0.1, maximum=10.0),
                covariance_scale=declare(self, 'covariance_scale', 1.0,
                                         'ellipsoid magnification (1 = true size)',
                                         minimum=0.01, maximum=1e4),
                max_candidates=declare(self, 'max_candidates', 20,
                                       'catcher candidates drawn per cycle (thinned evenly)',
                                       minimum=0, maximum=10000),
                range_window=declare(self, 'range_window', 0.25,
                                     'UWB ranges newer than this (sim s) are drawn',
                                     minimum=0.001, maximum=10.0))
        except ValueError as exc:
            raise ParameterError(f'viz: {exc}') from None
        path = Path(world_file)
        if not path.is_file():
            raise ConfigError(f'world_file {world_file!r} not found (cwd {Path.cwd()})')
        world = load_world(path)
        vehicles = world.vehicle_names
        balls = [b.name for b in getattr(world, 'balls', ())]
        self.inputs = SceneInputs(vehicles, balls)
        self.builder = SceneBuilder(world, settings)
        self.channels = SceneChannels(vehicles)
        try:
            self.server = start_server(self.channels, host, port)
        except Exception as exc:       # port in use, bad address
            raise ParameterError(f'viz: cannot serve Foxglove on {host}:{port}: {exc}') from None
        self.taps = Node('_viz_inputs', context=self.context, use_global_arguments=False,
                         start_parameter_services=False, enable_rosout=False)
        self.sources: list[tuple[str, str, Any]] = []
        for name in vehicles:
            for spec, kind, field, depth in _VEHICLE_INPUTS:
                self._tap(spec, kind, name, depth, **{field: name})
        for name in balls:
            for spec, kind, field, depth in _BALL_INPUTS:
                self._tap(spec, kind, name, depth, **{field: name})
        for spec, kind, depth in _GLOBAL_INPUTS:
            self._tap(spec, kind, '', depth)
        self.reported: dict[str, int] = {}
        self.frames = 0
        self.cpu = {'take': 0.0, 'build': 0.0, 'log': 0.0}     # thread CPU seconds per step
        self.last_arena = -1e9
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.steady = steady
        self.create_timer(1.0 / self.rate_hz, self._tick, clock=steady)
        self.get_logger().info(
            f'viz: Foxglove on ws://{host}:{self.server.port} (subprotocol foxglove.sdk.v1; '
            f'{", ".join(vehicles)}'
            f'{"; balls " + ", ".join(balls) if balls else ""}) at {self.rate_hz:g} Hz; '
            f'layout config/foxglove/fma_layout.json')

    def _tap(self, spec: topics.TopicSpec, kind: str, name: str, depth: int, **fields: str) -> None:
        qos = topics.qos_profile(spec.qos)
        qos.depth = max(depth, 1)
        sub = self.taps.create_subscription(topics.message_class(spec.msg_type),
                                            spec.name(**fields), lambda _msg: None, qos)
        self.sources.append((kind, name, sub))

    def _take_all(self) -> None:
        for kind, name, sub in self.sources:
            for _ in range(_MAX_TAKE):
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, False)
                if taken is None:
                    break
                self.inputs.ingest(kind, name, taken[0])

    def _report_rejected(self) -> None:
        for key, count in self.inputs.rejected.items():
            if count != self.reported.get(key, 0):
                self.get_logger().warn(f'viz: {count} unusable {key} message(s) dropped, last: '
                                       f'{self.inputs.last_error.get(key, "?")}',
                                       throttle_duration_sec=2.0)
                self.reported[key] = count

    def _tick(self) -> None:
        c0 = time.thread_time()
        self._take_all()
        c1 = time.thread_time()
        if not self.channels.has_sinks():      # nobody watching: keep the inputs fresh only
            self.inputs.new_events.clear()
            return
        t = self.inputs.latest_stamp
        wall = self.steady.now().nanoseconds * 1e-9
        if wall - self.last_arena >= self.arena_period:
            self.channels.log_arena(self.builder.arena(t), t)
            self.last_arena = wall
        frame = self.builder.frame(self.inputs, t)
        c2 = time.thread_time()
        self.channels.log(frame)
        self.server.broadcast_time(ns(t))
        c3 = time.thread_time()
        self.cpu['take'] += c1 - c0
        self.cpu['build'] += c2 - c1
        self.cpu['log'] += c3 - c2
        self.frames += 1
        self._report_rejected()

    def close(self) -> None:
        per = {k: 1e3 * v / max(self.frames, 1) for k, v in self.cpu.items()}
        self.get_logger().info(
            f'viz: {self.frames} frames sent; CPU per frame {sum(per.values()):.2f} ms (take '
            f'{per["take"]:.2f}, build {per["build"]:.2f}, log {per["log"]:.2f})')
        self.server.stop()
        self.taps.destroy_node()


def main(args: list[str] | None = None) -> int:
    return run_node(VizNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
