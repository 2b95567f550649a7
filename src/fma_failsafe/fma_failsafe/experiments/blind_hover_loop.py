"""The arena, mocap, radio, offboard estimator/controller and the blind-hover watchdog in one
process (for many experiment runs; the node graph is the same parts as processes), on
:class:`fma_sim.closed_loop.ClosedLoopHarness` at the rates of ``config/launch/blind_hover.yaml``.

Per physics step (800 Hz = one onboard cycle), after the step: the watchdog (the onboard part)
steps on the new gyro sample and sends its emergency command to the firmware; at the mocap rate
(200 Hz) the mocap model captures the truth, the offboard filter updates the controller's
estimate and offers it to the 10 Hz data channel; at the controller rate (50 Hz) the flight
manager's command goes into the command channel. Radio arrivals reach the watchdog (commands,
pass-through) in the step they land. ``profile`` (a realism profile,
:mod:`fma_sim.core.profile`; None = the world's) also gives the mocap its occlusion bursts and
marker swaps and both radio channels their burst losses.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from fma_estimator.experiments.closed_loop_parts import MocapFilterEstimator
from fma_failsafe.core.blind_hover.lateral_estimator import VehicleConstants
from fma_failsafe.core.blind_hover.params import BlindHoverParams
from fma_failsafe.core.blind_hover.switching import Mode
from fma_failsafe.core.blind_hover.watchdog import BlindHoverWatchdog
from fma_msgs_py.config import load_world
from fma_msgs_py.records import RadioCommand
from fma_planner.core.flight_manager import FlightManager
from fma_planner.core.tracking_controller import ControllerGains
from fma_planner.experiments.closed_loop_parts import ManagerController
from fma_sim.closed_loop import ClosedLoopHarness, loop_rates
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.profile import equip_mocap, equip_radio
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation

MODE_CODES = {m: i for i, m in enumerate(Mode)}
VEHICLE = 'cf1'
LAUNCH = Path(__file__).resolve().parents[4] / 'config' / 'launch' / 'blind_hover.yaml'


@dataclass
class Trace:
    """200 Hz log of one run (arrays after :meth:`arrays`)."""

    rows: list[list[float]] = field(default_factory=list)
    columns: tuple[str, ...] = ('t', 'x', 'y', 'z', 'vx', 'vy', 'vz', 'roll', 'pitch',
                                'est_vx', 'est_vy', 'est_roll', 'est_pitch', 'mode')

    def arrays(self) -> dict[str, np.ndarray]:
        data = np.array(self.rows) if self.rows else np.zeros((0, len(self.columns)))
        return {c: data[:, i] for i, c in enumerate(self.columns)}


class WatchdogOnboard:
    """The onboard part: the blind-hover watchdog between the radio and the firmware."""

    def __init__(self, sim: ArenaSimulation, watchdog: BlindHoverWatchdog, publish_every: int,
                 transitions: list) -> None:
        self.sim, self.watchdog = sim, watchdog
        self.publish_every = publish_every
        self.transitions = transitions

    def on_command(self, t: float, command: RadioCommand) -> RadioCommand | None:
        return self.watchdog.on_command(command, t)

    def on_offboard_state(self, t: float, est) -> None:
        self.watchdog.on_offboard_state(est.position, est.velocity, est.quaternion,
                                        est.angular_velocity, est.stamp, t)

    def step(self, t: float) -> RadioCommand | None:
        wd = self.watchdog
        emergency = wd.step(t, self.sim.imu(VEHICLE).gyro)
        out = None
        if emergency is not None and (wd.cycles % self.publish_every == 0
                                      or not emergency.armed):
            out = emergency
        for tr in wd.drain_transitions():
            self.transitions.append((tr.time, tr.old.value, tr.new.value, tr.reason))
        return out


class ClosedLoop:
    """One vehicle flying under the offboard controller with the watchdog on board."""

    def __init__(self, world_file: str | Path, seed: int, params: BlindHoverParams | None = None,
                 max_tilt_deg: float = 35.0, publish_every: int = 1, profile=None) -> None:
        world = load_world(world_file)
        self.sim = ArenaSimulation(world, seed=seed, profile=profile)
        rng = np.random.default_rng(seed + 1000)
        self.mocap = MocapModel(MocapSettings(), rng)
        self.filter = MocapFilterEstimator({})
        self.flight = FlightManager(ControllerGains(max_tilt=np.radians(max_tilt_deg)))
        self.command_link = RadioChannel('command', ChannelSettings(50.0, 0.005), rng)
        self.data_link = RadioChannel('data', ChannelSettings(10.0, 0.02), rng)
        lab_rng = np.random.default_rng(seed + 2000)
        equip_mocap(self.sim.profile, self.mocap, lab_rng)
        equip_radio(self.sim.profile, self.command_link, lab_rng)
        equip_radio(self.sim.profile, self.data_link, lab_rng)
        model = world.vehicle(VEHICLE).model
        self.watchdog = BlindHoverWatchdog(VehicleConstants.from_model(model), params)
        self.publish_every = max(1, int(publish_every))
        self.trace = Trace()
        self.transitions: list[tuple[float, str, str, str]] = []
        rates = loop_rates(LAUNCH)
        self.harness = ClosedLoopHarness(
            self.sim, VEHICLE, self.mocap, self.command_link, self.filter,
            ManagerController(self.flight), mocap_rate_hz=rates.mocap,
            controller_rate_hz=rates.controller, data_link=self.data_link,
            onboard=WatchdogOnboard(self.sim, self.watchdog, self.publish_every, self.transitions),
            physics_first=True)
        self.harness.every(rates.truth, self._on_truth, 'sense')

    @property
    def time(self) -> float:
        return self.sim.time

    def truth(self):
        return self.sim.truth(VEHICLE)

    def step(self) -> None:
        self.harness.step()

    def _on_truth(self, t: float) -> None:
        """At the arena's truth rate: the rotor loads to the watchdog, one trace row."""
        self.watchdog.on_thrusts(self.sim.rotors(VEHICLE).thrusts)
        self._log(t, self.sim.truth(VEHICLE))

    def _log(self, t: float, truth) -> None:
        yaw, pitch, roll = Rotation.from_quat(truth.quaternion).as_euler('ZYX')
        e = self.watchdog.estimator
        evx, evy = e.world_velocity()
        self.trace.rows.append([t, *truth.position, *truth.velocity, roll, pitch, evx, evy,
                                e.roll, e.pitch, MODE_CODES[self.watchdog.mode]])

    def run_until(self, condition, timeout: float) -> bool:
        """Step until ``condition()`` holds (True) or ``timeout`` sim seconds pass (False)."""
        end = self.time + timeout
        while self.time < end:
            self.step()
            if condition():
                return True
        return False

    def run_for(self, seconds: float) -> None:
        end = self.time + seconds - 1e-9
        while self.time < end:
            self.step()
