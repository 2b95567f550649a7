"""The arena, UWB ranging, the P6 estimator and the offboard controller in one process.

The node graph (``config/launch/uwb_hover.yaml``) runs the same cores as processes; this loop
runs them back to back on :class:`fma_sim.closed_loop.ClosedLoopHarness`, faster than real
time, for the many and long experiment runs, at that launch file's rates. After each physics
step (800 Hz): the rotor speeds at the arena's truth rate (200 Hz), the IMU sample into the
estimator, one round-robin range exchange at the ranging rate (200 Hz) and a truth sample; at
the controller rate (50 Hz) the flight manager, flying on the UWB estimate, sends its command
over the radio channel. Mocap is not used at all: the truth is only logged. ``air_drag`` adds
P6's aerodynamic force to the simulated vehicle (the ideal arena has none) to exercise the drag
accelerometer model (6.18). ``profile`` (a realism profile, :mod:`fma_sim.core.profile`; None =
the world's) gives the arena its aerodynamics and vehicle imperfections, the ranging its
systematic errors (the tag's attitude enters the antenna-orientation bias) and the radio its
burst losses; ``air_drag`` must then be None (the arena's own drag replaces it).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import mujoco
import numpy as np
from scipy.spatial.transform import Rotation

from fma_estimator.core.uwb import EstimatorSettings, UwbEstimator
from fma_msgs_py.anchors import Anchor
from fma_msgs_py.config import load_world
from fma_msgs_py.records import Trajectory
from fma_planner.core.flight_manager import FlightManager
from fma_planner.experiments.closed_loop_parts import ManagerController
from fma_sim.closed_loop import ClosedLoopHarness, loop_rates
from fma_sim.core.profile import equip_radio, equip_ranging
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation
from fma_sim.core.uwb_ranging import RangingSettings, TwoWayRanging

VEHICLE = 'cf1'
LAUNCH = Path(__file__).resolve().parents[4] / 'config' / 'launch' / 'uwb_hover.yaml'
COLUMNS = ('t', 'x', 'y', 'z', 'ex', 'ey', 'ez', 'yaw', 'eyaw', 'sx', 'sy', 'sz', 'syaw', 'nees',
           'ranges_ok')


@dataclass
class LoopTrace:
    """200 Hz log: truth, estimate, 1-sigma of position and yaw, NEES of the 9-state error."""

    rows: list[list[float]] = field(default_factory=list)

    def arrays(self) -> dict[str, np.ndarray]:
        data = np.array(self.rows) if self.rows else np.zeros((0, len(COLUMNS)))
        return {c: data[:, i] for i, c in enumerate(COLUMNS)}


class UwbClosedLoop:
    """One vehicle flying on the UWB + IMU estimate (module docstring)."""

    def __init__(self, world_file: str | Path, anchors: tuple[Anchor, ...], seed: int = 1,
                 ranging: RangingSettings | None = None,
                 estimator: EstimatorSettings | None = None,
                 air_drag: tuple[float, float] | None = None, profile=None) -> None:
        """``air_drag``: ``(kappa_perp, kappa_par)`` (N s^2/(rad m)) of P6's aerodynamic force
        (6.5)-(6.7), applied to the MuJoCo body in this loop only (the arena models none)."""
        world = load_world(world_file)
        self.sim = ArenaSimulation(world, seed=seed, profile=profile)
        if air_drag is not None and self.sim.profile.aerodynamics.active:
            raise ValueError(f'air_drag with profile {self.sim.profile.name!r}: the arena '
                             'already has aerodynamic drag')
        self.air_drag = air_drag
        self._body = mujoco.mj_name2id(self.sim.model, mujoco.mjtObj.mjOBJ_BODY, VEHICLE)
        rng = np.random.default_rng(seed + 1000)
        self.ranging = TwoWayRanging(anchors, ranging or RangingSettings(), rng)
        spawn = world.vehicles[0]
        est = estimator or EstimatorSettings()
        est.initial_position = tuple(float(v) for v in spawn.position)
        est.initial_yaw = float(spawn.yaw)
        self.estimator = UwbEstimator(est, {a.id: a.position for a in anchors})
        self.flight = FlightManager()
        self.link = RadioChannel('command', ChannelSettings(50.0, 0.005), rng)
        lab_rng = np.random.default_rng(seed + 2000)
        equip_ranging(self.sim.profile, self.ranging, lab_rng)
        equip_radio(self.sim.profile, self.link, lab_rng)
        self.trace = LoopTrace()
        self.problems: list[str] = []
        self.range_log: list[tuple[float, int, float, float, bool, bool]] = []  # t, id, z, true, nlos, used
        rates = loop_rates(LAUNCH)
        self.harness = ClosedLoopHarness(self.sim, VEHICLE, None, self.link, None,
                                         ManagerController(self.flight),
                                         controller_rate_hz=rates.controller, physics_first=True)
        self.harness.every(1.0 / self.sim.dt, self._drag, 'physics')
        self.harness.every(rates.truth, self._rotors, 'sense')
        self.harness.every(1.0 / self.sim.dt, self._imu, 'sense')
        self.harness.every(rates.ranging, self._range_and_estimate, 'sense')

    @property
    def time(self) -> float:
        return self.sim.time

    def step(self) -> None:
        self.harness.step()

    def _rotors(self, t: float) -> None:
        self.estimator.rotors(t, self.sim.rotors(VEHICLE).speeds)

    def _imu(self, t: float) -> None:
        imu = self.sim.imu(VEHICLE)
        problem = self.estimator.imu(t, imu.gyro, imu.accel)
        if problem:
            self.problems.append(problem)

    def _range_and_estimate(self, t: float) -> None:
        """One exchange when the ranging is due, then the estimate to the controller."""
        est = self.estimator
        truth = self.sim.truth(VEHICLE)
        if self.ranging.due(t):
            sample = self.ranging.exchange(t, truth.position, truth.quaternion)
            if sample is not None:
                before = est.counters['range_accepted']
                est.range(sample.stamp, sample.anchor_id, sample.range, sample.variance)
                self.range_log.append((t, sample.anchor_id, sample.range, sample.true_range,
                                       sample.nlos, est.counters['range_accepted'] > before))
        e = est.estimate()
        if e is not None:
            self.harness.deliver_estimate(t, e)
            self._log(t, truth, e)

    def _drag(self, t: float) -> None:
        if self.air_drag is not None:
            self._apply_drag()

    def _apply_drag(self) -> None:
        """``f_a = R K_aero theta_sum R^T v`` (6.5)-(6.7), world frame, on the vehicle body."""
        truth = self.sim.truth(VEHICLE)
        R = Rotation.from_quat(truth.quaternion).as_matrix()
        theta_sum = float(np.abs(self.sim.rotors(VEHICLE).speeds).sum())
        kp, kz = self.air_drag
        f_body = np.array([kp, kp, kz]) * theta_sum * (R.T @ truth.velocity)
        self.sim.data.xfrc_applied[self._body, :3] = R @ f_body

    def _log(self, t: float, truth, e) -> None:
        err = self.estimator.error_state(truth.position, truth.velocity, truth.quaternion)
        P = self.estimator.ekf.P
        try:
            nees = float(err @ np.linalg.solve(P, err))
        except np.linalg.LinAlgError:
            nees = math.nan
        yaw = Rotation.from_quat(truth.quaternion).as_euler('ZYX')[0]
        eyaw = Rotation.from_quat(e.quaternion).as_euler('ZYX')[0]
        sd = np.sqrt(np.diag(P)[:3])
        self.trace.rows.append([t, *truth.position, *e.position, yaw, eyaw, *sd, e.yaw_std, nees,
                                float(self.estimator.counters['range_accepted'])])

    def run_for(self, seconds: float, on_step: Callable[['UwbClosedLoop'], None] | None = None) -> None:
        end = self.time + seconds - 1e-9
        while self.time < end:
            self.step()
            if on_step is not None:
                on_step(self)

    def take_off(self, hover: tuple[float, float, float], settle: float = 4.0) -> None:
        """Setpoint at ``hover`` after 0.5 s on the ground, then ``settle`` s of flight."""
        self.run_for(0.5)
        self.flight.set_setpoint(self.time, np.asarray(hover, dtype=float), 0.0)
        self.run_for(settle)

    def fly_trajectory(self, traj: Trajectory) -> None:
        self.flight.set_trajectory(self.time, traj)
