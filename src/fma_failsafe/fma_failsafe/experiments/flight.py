"""Single-process propeller-cut flight: MuJoCo arena core, mocap model + filter, radio, the
normal flight manager, the propeller-loss detector and the relaxed-hover controllers (no DDS).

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

import numpy as np
from scipy.spatial.transform import Rotation

from fma_estimator.core.mocap_filter import MocapFilter
from fma_failsafe.core.attitude_lqr import control_frame
from fma_failsafe.core.failure_detector import DetectorParams, PropellerLossDetector
from fma_failsafe.core.onboard_relaxed_hover import RelaxedHoverOnboard
from fma_failsafe.core.position_loop import PositionLoopParams, RelaxedHoverPositionLoop
from fma_failsafe.core.hover_solution import all_failure_sets
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner, RelaxedHoverSequence
from fma_msgs_py.config import WorldConfig
from fma_msgs_py.records import RadioCommand, RelaxedHoverCommand
from fma_planner.core.flight_manager import FlightManager
from fma_sim.core.firmware import RELAXED_HOVER_MODE
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.profile import equip_mocap, equip_radio
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation

HOVER = np.array([0.0, 0.0, 1.5])
VEHICLE = 'cf1'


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
    filt = MocapFilter()
    fm = FlightManager()
    det = PropellerLossDetector(model.num_propellers, model.mass * world.gravity, detector)
    loop: RelaxedHoverPositionLoop | None = None
    seq: RelaxedHoverSequence | None = None
    entry_end = None
    for s in all_failure_sets(model.num_propellers, model.num_propellers - 1):
        if set(failed) <= set(s) and len(s) <= len(failed) + 1:
            planner.design(s)                     # entry designs too (both sides, cached)
            onboard.planner.design(s)
    est = None
    if start == 'relaxed':
        sol = planner.solution(failed)
        cut_time = 0.0
        sim.set_failed_propellers(VEHICLE, set(failed))
        attitude = Rotation.from_matrix(control_frame(sol.thrust_direction))
        sim.set_state(VEHICLE, hover_point + np.asarray(offset, dtype=float), attitude.as_quat(),
                      angular_velocity=sol.omega, rotor_speeds=sol.speeds)
        det.failed, det.detected_at = tuple(failed), 0.0
        seq = RelaxedHoverSequence(planner, failed, use_entry=False)
        loop = _loop_for(seq, position)
    elif start != 'hover':
        raise ValueError(f"start must be 'hover' or 'relaxed', got {start!r}")
    ts, ps, ws, fs = [], [], [], []
    total = cut_time + after
    cut_done = start == 'relaxed'
    just_engaged = False
    fm_set = start == 'relaxed'
    k = 0
    while sim.time < total:
        t = sim.time
        if not fm_set and t >= 0.3:
            fm.set_setpoint(t, hover_point, 0.0)
            fm_set = True
        if not cut_done and t >= cut_time:
            sim.set_failed_propellers(VEHICLE, set(failed))
            cut_done = True
        if k % 4 == 0:                                         # 200 Hz: mocap, rotors, truth
            s = sim.truth(VEHICLE)
            mocap.capture(VEHICLE, t, s.position, s.quaternion)
            rot = sim.rotors(VEHICLE)
            off = set(seq.flying) - set(det.failed) if seq is not None else ()
            if det.update(t, rot.thrusts, switched_off=off):
                seq = RelaxedHoverSequence(planner, det.failed, use_entry=entry)
                loop = _loop_for(seq, position)
                just_engaged = True                 # first relaxed command right away
            ts.append(t)
            ps.append(s.position.copy())
            ws.append(s.angular_velocity.copy())
            fs.append(np.array(rot.thrusts))
        for sample in mocap.due(t):
            _, e = filt.update(sample.stamp, sample.position, sample.quaternion)
            if e is not None:
                est = e
                fm.set_estimate(t, e.position, e.velocity, e.quaternion, stamp=e.stamp)
                if loop is not None:
                    if seq.update(e.angular_velocity):
                        entry_end = t
                        loop = _loop_for(seq, position)
                    loop.add_estimate(e.stamp, e.position, e.velocity)
        if k % 16 == 0 or just_engaged:                        # 50 Hz commands
            just_engaged = False
            if loop is None:
                c = fm.step(t)
                radio.offer(RadioCommand(stamp=t, thrust=c.thrust, rates=c.rates,
                                         armed=c.armed, mocap_lost=c.mocap_lost))
            elif est is not None:
                accel, n_des = loop.command(t, hover_point)
                radio.offer(RadioCommand(
                    stamp=est.stamp, thrust=accel, rates=(0.0, 0.0, 0.0),
                    relaxed_hover=RelaxedHoverCommand(
                        failed=seq.flying, direction=tuple(n_des),
                        attitude=tuple(float(q) for q in est.quaternion))))
        for delivered in radio.update(t):
            sim.send_command(VEHICLE, delivered)
        sim.step(1)
        k += 1
    return FlightResult(failed=tuple(failed), entry_end=entry_end, hover=hover_point,
                        cut_time=cut_time, detected_time=det.detected_at,
                        detected=det.failed, t=np.array(ts), position=np.array(ps),
                        rates=np.array(ws), forces=np.array(fs))
