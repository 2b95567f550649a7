"""The node graph's parts for :class:`.harness.ClosedLoopHarness`, configured from the same ROS
parameters the nodes read (see :mod:`.parameters`): the simulated world's (mocap model, command
radio) built here, the flight software's (estimator, controller) found by their node's executable
name in the entry-point group ``fma_sim.closed_loop_parts``, which the flight packages fill (as
the firmware finds the onboard controllers), so that ``fma_sim`` imports none of them."""
from __future__ import annotations

import copy
import functools
import math
from importlib.metadata import entry_points
from pathlib import Path
from typing import Any

import numpy as np

from fma_msgs_py.config import WorldConfig, load_world
from fma_sim.closed_loop.harness import ClosedLoopHarness
from fma_sim.closed_loop.parameters import launch_parameters
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.profile import equip_mocap, equip_radio, load_profile
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation

CLOSED_LOOP_PART_GROUP = 'fma_sim.closed_loop_parts'


def node_part(executable: str, params: dict) -> Any:
    """The in-process twin of node ``executable`` (``mocap_estimator``, ``controller``), built from
    that node's parameters; a clear error when no installed package provides it."""
    found = [ep for ep in entry_points(group=CLOSED_LOOP_PART_GROUP) if ep.name == executable]
    if not found:
        known = sorted(ep.name for ep in entry_points(group=CLOSED_LOOP_PART_GROUP))
        raise LookupError(f'no closed-loop part for node {executable!r} '
                          f'(entry points {CLOSED_LOOP_PART_GROUP}: {", ".join(known) or "none"})')
    return found[0].load()(params)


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


def hover_rotor_speeds(sim: ArenaSimulation, vehicle: str) -> np.ndarray:
    """Rotor speeds that carry the vehicle's weight (to start a trial in hover)."""
    from fma_sim.core.propulsion import Propulsion
    model = sim.world.vehicle(vehicle).model
    weight = model.mass * sim.world.gravity / model.num_propellers
    return Propulsion(model).speed_for_thrust(np.full(model.num_propellers, weight), 0.0)


@functools.lru_cache(maxsize=8)
def launch_config(launch_file: str, workdir: str) -> tuple[dict, WorldConfig]:
    """Parameters of every node and the arena's world of a launch file, read once per process
    (trials reuse them: copy the parameters before changing them)."""
    params = launch_parameters(launch_file)
    world_file = Path(params.get('arena', {}).get('world_file', 'config/worlds/single.yaml'))
    return params, load_world(world_file if world_file.is_absolute() else Path(workdir) / world_file)


def harness_from_launch(launch_file: str | Path, seed: int, vehicle: str = 'cf1',
                        workdir: str | Path | None = None
                        ) -> tuple[ClosedLoopHarness, dict[str, dict]]:
    """The arena, mocap, radio, mocap_estimator and controller of ``launch_file`` in one
    process; the simulation, mocap and radio noise drawn from ``seed``; the arena, mocap and
    radio take their ``profile`` parameter (a realism profile, e.g. the
    ``config/params/fma_lab.yaml`` overlay). Returns the harness
    and every node's parameters (for the parts a caller adds, e.g. the catcher)."""
    cached, world = launch_config(str(Path(launch_file).resolve()),
                                  str(Path.cwd() if workdir is None else Path(workdir)))
    params = copy.deepcopy(cached)
    mocap = params.get('mocap', {})
    seeds = np.random.SeedSequence(seed).spawn(4)
    radio = params.get('radio', {})
    sim = ArenaSimulation(world, seed=int(seeds[0].generate_state(1)[0]),
                          profile=params.get('arena', {}).get('profile') or None)
    harness = ClosedLoopHarness(
        sim, vehicle, mocap_model(mocap, np.random.default_rng(seeds[1])),
        command_link(radio, np.random.default_rng(seeds[2])),
        node_part('mocap_estimator', params.get('mocap_estimator', {})),
        node_part('controller', params.get('controller', {})),
        mocap_rate_hz=float(mocap.get('rate_hz', 200.0)),
        controller_rate_hz=float(params.get('controller', {}).get('rate_hz', 50.0)),
        points=tuple(mocap.get('points', [])))
    lab_rng = np.random.default_rng(seeds[3])     # the nodes' realism profiles ('' = ideal)
    equip_mocap(load_profile(mocap.get('profile')), harness.mocap, lab_rng)
    equip_radio(load_profile(radio.get('profile')), harness.command_link, lab_rng)
    return harness, params
