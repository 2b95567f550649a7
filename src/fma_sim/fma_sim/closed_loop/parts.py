"""The node graph's default parts for :class:`.harness.ClosedLoopHarness`, configured from the
same ROS parameters the nodes read (see :mod:`.parameters`): mocap model, command radio, mocap
filter (``mocap_estimator``), flight manager (``controller``)."""
from __future__ import annotations

import copy
import dataclasses
import functools
import math
from pathlib import Path

import numpy as np

from fma_msgs_py.config import load_world
from fma_msgs_py.records import RadioCommand
from fma_sim.closed_loop.harness import ClosedLoopHarness
from fma_sim.closed_loop.parameters import launch_parameters
from fma_sim.core.mocap_model import MocapModel, MocapSample, MocapSettings
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation


def _fields(cls, params: dict, prefix: str = '', **extra):
    """``cls`` built from the parameters named like its fields (lists become tuples)."""
    names = {f.name for f in dataclasses.fields(cls)}
    values = {n: params[prefix + n] for n in names if prefix + n in params}
    values = {n: tuple(v) if isinstance(v, list) else v for n, v in values.items()}
    return cls(**(values | extra))


def mocap_model(params: dict, rng: np.random.Generator) -> MocapModel:
    """The ``mocap`` node's measurement model."""
    return MocapModel(MocapSettings(
        position_std=float(params.get('position_noise_std', 1e-4)),
        attitude_std=math.radians(float(params.get('attitude_noise_std_deg', 0.1))),
        latency=float(params.get('latency', 0.005)),
        dropout_probability=float(params.get('dropout_probability', 0.0))), rng)


def command_link(params: dict, rng: np.random.Generator) -> RadioChannel:
    """The ``radio`` node's command channel."""
    return RadioChannel('command', ChannelSettings(
        rate_hz=float(params.get('command_rate_hz', 50.0)),
        latency=float(params.get('command_latency', 0.005)),
        loss_probability=float(params.get('command_loss_probability', 0.0)),
        down=bool(params.get('command_down', False))), rng)


class MocapFilterEstimator:
    """The ``mocap_estimator`` node: one pose in, maybe one estimate out."""

    def __init__(self, params: dict) -> None:
        from fma_estimator.core.mocap_filter import MocapFilter, MocapFilterParams
        self.filter = MocapFilter(_fields(MocapFilterParams, params))

    def update(self, sample: MocapSample):
        return self.filter.update(sample.stamp, sample.position, sample.quaternion)[1]


class FlightManagerController:
    """The ``controller`` node: estimates in, 50 Hz rate commands out (float32 on the wire,
    as the node's Joy message carries them)."""

    def __init__(self, params: dict) -> None:
        from fma_planner.core.flight_manager import FlightManager, FlightParams
        from fma_planner.core.reference_shaper import ShaperLimits
        from fma_planner.core.tracking_controller import ControllerGains
        extra = {'max_tilt': math.radians(params['max_tilt_deg'])} if 'max_tilt_deg' in params \
            else {}
        self.manager = FlightManager(_fields(ControllerGains, params, **extra),
                                     _fields(ShaperLimits, params), _fields(FlightParams, params))

    def on_estimate(self, t: float, est) -> None:
        self.manager.set_estimate(t, est.position, est.velocity, est.quaternion, stamp=est.stamp)

    def command(self, t: float) -> RadioCommand:
        c = self.manager.step(t)
        f32 = lambda x: float(np.float32(x))                    # noqa: E731
        return RadioCommand(stamp=t, thrust=f32(c.thrust), rates=tuple(map(f32, c.rates)),
                            armed=c.armed, mocap_lost=c.mocap_lost)


def hover_rotor_speeds(sim: ArenaSimulation, vehicle: str) -> np.ndarray:
    """Rotor speeds that carry the vehicle's weight (to start a trial in hover)."""
    from fma_sim.core.propulsion import Propulsion
    model = sim.world.vehicle(vehicle).model
    weight = model.mass * sim.world.gravity / model.num_propellers
    return Propulsion(model).speed_for_thrust(np.full(model.num_propellers, weight), 0.0)


@functools.lru_cache(maxsize=8)
def _launch_config(launch_file: str, workdir: str) -> tuple[dict, object]:
    """Parameters and world of a launch file, read once per process (trials reuse them)."""
    params = launch_parameters(launch_file)
    world_file = Path(params.get('arena', {}).get('world_file', 'config/worlds/single.yaml'))
    return params, load_world(world_file if world_file.is_absolute() else Path(workdir) / world_file)


def harness_from_launch(launch_file: str | Path, seed: int, vehicle: str = 'cf1',
                        workdir: str | Path | None = None
                        ) -> tuple[ClosedLoopHarness, dict[str, dict]]:
    """The arena, mocap, radio, mocap_estimator and controller of ``launch_file`` in one
    process; the simulation, mocap and radio noise drawn from ``seed``. Returns the harness
    and every node's parameters (for the parts a caller adds, e.g. the catcher)."""
    cached, world = _launch_config(str(Path(launch_file).resolve()),
                                   str(Path.cwd() if workdir is None else Path(workdir)))
    params = copy.deepcopy(cached)
    mocap = params.get('mocap', {})
    seeds = np.random.SeedSequence(seed).spawn(3)
    sim = ArenaSimulation(world, seed=int(seeds[0].generate_state(1)[0]))
    harness = ClosedLoopHarness(
        sim, vehicle, mocap_model(mocap, np.random.default_rng(seeds[1])),
        command_link(params.get('radio', {}), np.random.default_rng(seeds[2])),
        MocapFilterEstimator(params.get('mocap_estimator', {})),
        FlightManagerController(params.get('controller', {})),
        mocap_rate_hz=float(mocap.get('rate_hz', 200.0)),
        controller_rate_hz=float(params.get('controller', {}).get('rate_hz', 50.0)),
        points=tuple(mocap.get('points', [])))
    return harness, params
