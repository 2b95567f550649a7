"""Single-process propeller-cut flight on :class:`fma_sim.closed_loop.ClosedLoopHarness`: MuJoCo
arena core, mocap model + filter, radio, the normal flight manager, the propeller-loss detector
and the relaxed-hover controllers (no DDS), at the rates of ``config/launch/relaxed_hover.yaml``.

Two protocols:

* ``start='hover'`` (the propeller cut): take off to ``hover`` under the normal controller,
  hover, cut the propellers at ``cut_time``; the detector (rotor loads at 200 Hz) switches to
  the relaxed hover: position loop at 50 Hz over the radio, attitude loop on board at 800 Hz.
* ``start='relaxed'`` (P3 Fig. 3.7): start at the relaxed hover itself (attitude with n
  vertical, rates and rotor speeds of the solution) ``offset`` away from ``hover``, relaxed
  hover from t = 0 (``cut_time`` = 0, no detection).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from fma_estimator.experiments.closed_loop_parts import MocapFilterEstimator
from fma_failsafe.core.attitude_lqr import control_frame
from fma_failsafe.core.failure_detector import DetectorParams, PropellerLossDetector
from fma_failsafe.core.hover_solution import all_failure_sets
from fma_failsafe.core.onboard_relaxed_hover import RelaxedHoverOnboard
from fma_failsafe.core.position_loop import PositionLoopParams, RelaxedHoverPositionLoop
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner, RelaxedHoverSequence
from fma_msgs_py.config import WorldConfig
from fma_msgs_py.records import RadioCommand, RelaxedHoverCommand
from fma_planner.core.flight_manager import FlightManager
from fma_sim.closed_loop import ClosedLoopHarness, loop_rates
from fma_sim.core.firmware import RELAXED_HOVER_MODE
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.profile import equip_mocap, equip_radio
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation

HOVER = np.array([0.0, 0.0, 1.5])
VEHICLE = 'cf1'
LAUNCH = Path(__file__).resolve().parents[4] / 'config' / 'launch' / 'relaxed_hover.yaml'


@dataclass
class FlightResult:
    failed: tuple[int, ...]
    entry_end: float | None
    hover: np.ndarray
    cut_time: float
    detected_time: float | None
    detected: tuple[int, ...]
    t: np.ndarray = field(repr=False)              # truth samples (200 Hz)
    position: np.ndarray = field(repr=False)
    rates: np.ndarray = field(repr=False)          # body rates (truth)
    forces: np.ndarray = field(repr=False)         # propeller thrusts

    def metrics(self, window: float = 20.0, band: float = 0.3) -> dict:
        """Altitude lost, time to settle within ``band``, position error over ``window`` s."""
        after = (self.t >= self.cut_time) & (self.t <= self.cut_time + window)
        t, p = self.t[after] - self.cut_time, self.position[after]
        err = np.linalg.norm(p - self.hover, axis=1)
        outside = np.flatnonzero(err > band)
        settle = 0.0 if len(outside) == 0 else float(t[min(outside[-1] + 1, len(t) - 1)])
        settled = t >= settle
        last = t >= window / 2
        return {
            'failed_propellers': [int(i) for i in self.failed],
            'detected_propellers': [int(i) for i in self.detected],
            'detection_latency_s': (None if self.detected_time is None
                                    else round(self.detected_time - self.cut_time, 4)),
            'entry_phase_s': (None if self.entry_end is None
                              else round(self.entry_end - self.cut_time, 3)),
            'altitude_lost_m': round(float(self.hover[2] - p[:, 2].min()), 4),
            'max_error_m': round(float(err.max()), 4),
            'settle_time_s': round(settle, 3) if settle < t[-1] else None,
            'max_error_after_settle_m': round(float(err[settled].max()), 4),
            'rms_error_last_half_m': round(float(np.sqrt(np.mean(err[last] ** 2))), 4),
            'mean_offset_last_half_m': np.round(p[last].mean(axis=0) - self.hover, 4).tolist(),
            'mean_rates_last_half': np.round(self.rates[after][last].mean(axis=0), 3).tolist(),
            'holds_within_band': bool(settle < t[-1] and err[settled].max() <= band),
        }


def _loop_for(seq: RelaxedHoverSequence, params: PositionLoopParams | None
              ) -> RelaxedHoverPositionLoop:
    sol = seq.design.model.solution
    return RelaxedHoverPositionLoop(params or PositionLoopParams(), sol.period,
                                    sol.thrust_axis_cosine)


def strong_world(world: WorldConfig, thrust_max: float) -> WorldConfig:
    """The same world with more thrust per motor (P3 §5.4: one propeller must lift 0.5 kg)."""
    spawns = tuple(dataclasses.replace(s, model=dataclasses.replace(s.model, thrust_max=thrust_max))
                   for s in world.vehicles)
    return dataclasses.replace(world, vehicles=spawns)


class FailsafeController:
    """The controller part: the normal flight manager until the detector latches, then the
    relaxed-hover position loop (the ``relaxed_hover`` node's command mux); the detector and
    the truth log run on the rotor loads at the arena's truth rate (:meth:`on_truth`)."""

    def __init__(self, sim: ArenaSimulation, harness_now, planner: RelaxedHoverPlanner,
                 detector: PropellerLossDetector, hover: np.ndarray, entry: bool,
                 position: PositionLoopParams | None) -> None:
        self.sim, self.command_now = sim, harness_now
        self.fm = FlightManager()
        self.planner, self.detector = planner, detector
        self.hover, self.entry, self.position = hover, entry, position
        self.loop: RelaxedHoverPositionLoop | None = None
        self.seq: RelaxedHoverSequence | None = None
        self.est = None
        self.entry_end: float | None = None
        self.ts, self.ps, self.ws, self.fs = [], [], [], []

    def engage(self, failed: tuple[int, ...], use_entry: bool) -> None:
        self.seq = RelaxedHoverSequence(self.planner, failed, use_entry=use_entry)
        self.loop = _loop_for(self.seq, self.position)

    def on_truth(self, t: float) -> None:
        s = self.sim.truth(VEHICLE)
        rot = self.sim.rotors(VEHICLE)
        det = self.detector
        off = set(self.seq.flying) - set(det.failed) if self.seq is not None else ()
        if det.update(t, rot.thrusts, switched_off=off):
            self.engage(det.failed, self.entry)
            self.command_now()                      # first relaxed command right away
        self.ts.append(t)
        self.ps.append(s.position.copy())
        self.ws.append(s.angular_velocity.copy())
        self.fs.append(np.array(rot.thrusts))

    def on_estimate(self, t: float, e) -> None:
        self.est = e
        self.fm.set_estimate(t, e.position, e.velocity, e.quaternion, stamp=e.stamp)
        if self.loop is not None:
            if self.seq.update(e.angular_velocity):
                self.entry_end = t
                self.loop = _loop_for(self.seq, self.position)
            self.loop.add_estimate(e.stamp, e.position, e.velocity)

    def command(self, t: float) -> RadioCommand | None:
        if self.loop is None:
            c = self.fm.step(t)
            return RadioCommand(stamp=t, thrust=c.thrust, rates=c.rates, armed=c.armed,
                                mocap_lost=c.mocap_lost)
        if self.est is None:
            return None
        accel, n_des = self.loop.command(t, self.hover)
        return RadioCommand(stamp=self.est.stamp, thrust=accel, rates=(0.0, 0.0, 0.0),
                            relaxed_hover=RelaxedHoverCommand(
                                failed=self.seq.flying, direction=tuple(n_des),
                                attitude=tuple(float(q) for q in self.est.quaternion)))


def fly_propeller_cut(world: WorldConfig, failed: tuple[int, ...], *, cut_time: float = 6.0,
                      after: float = 20.0, seed: int = 1, hover: tuple = tuple(HOVER),
                      start: str = 'hover', offset: tuple = (1.0, 0.0, 0.0),
                      entry: bool = True,
                      position: PositionLoopParams | None = None,
                      detector: DetectorParams | None = None, profile=None) -> FlightResult:
    """Hover, cut ``failed``, fly ``after`` seconds on the relaxed hover. ``profile``: realism
    profile (name or object; None = the world's) for the arena, mocap and radio."""
    hover_point = np.asarray(hover, dtype=float)
    sim = ArenaSimulation(world, seed=seed, profile=profile)
    model = world.vehicle(VEHICLE).model
    onboard = RelaxedHoverOnboard(model)
    sim.install_onboard_controller(VEHICLE, RELAXED_HOVER_MODE, onboard)
    planner = RelaxedHoverPlanner(onboard.vehicle)
    planner.design(failed)                        # offboard side: precomputed, like the node
    onboard.planner.design(failed)                # vehicle side: solved before the flight
    rng = np.random.default_rng(seed + 1)
    mocap = MocapModel(MocapSettings(), rng)
    radio = RadioChannel('cmd', ChannelSettings(), rng)
    lab_rng = np.random.default_rng(seed + 2000)
    equip_mocap(sim.profile, mocap, lab_rng)
    equip_radio(sim.profile, radio, lab_rng)
    det = PropellerLossDetector(model.num_propellers, model.mass * world.gravity, detector)
    for s in all_failure_sets(model.num_propellers, model.num_propellers - 1):
        if set(failed) <= set(s) and len(s) <= len(failed) + 1:
            planner.design(s)                     # entry designs too (both sides, cached)
            onboard.planner.design(s)
    rates = loop_rates(LAUNCH)
    harness = ClosedLoopHarness(sim, VEHICLE, mocap, radio, MocapFilterEstimator({}), None,
                                mocap_rate_hz=rates.mocap, controller_rate_hz=rates.controller)
    ctl = FailsafeController(sim, harness.command_now, planner, det, hover_point, entry, position)
    harness.controller = ctl
    if start == 'relaxed':
        sol = planner.solution(failed)
        cut_time = 0.0
        sim.set_failed_propellers(VEHICLE, set(failed))
        attitude = Rotation.from_matrix(control_frame(sol.thrust_direction))
        sim.set_state(VEHICLE, hover_point + np.asarray(offset, dtype=float), attitude.as_quat(),
                      angular_velocity=sol.omega, rotor_speeds=sol.speeds)
        det.failed, det.detected_at = tuple(failed), 0.0
        ctl.engage(tuple(failed), use_entry=False)
    elif start != 'hover':
        raise ValueError(f"start must be 'hover' or 'relaxed', got {start!r}")
    events = {'setpoint': start == 'relaxed', 'cut': start == 'relaxed'}

    def scheduled(t: float) -> None:              # the flight's events, checked every step
        if not events['setpoint'] and t >= 0.3:
            ctl.fm.set_setpoint(t, hover_point, 0.0)
            events['setpoint'] = True
        if not events['cut'] and t >= cut_time:
            sim.set_failed_propellers(VEHICLE, set(failed))
            events['cut'] = True
    harness.every(1.0 / sim.dt, scheduled, 'before')
    harness.every(rates.truth, ctl.on_truth, 'sense')
    total = cut_time + after
    while sim.time < total:
        harness.step()
    return FlightResult(failed=tuple(failed), entry_end=ctl.entry_end, hover=hover_point,
                        cut_time=cut_time, detected_time=det.detected_at,
                        detected=det.failed, t=np.array(ctl.ts), position=np.array(ctl.ps),
                        rates=np.array(ctl.ws), forces=np.array(ctl.fs))
