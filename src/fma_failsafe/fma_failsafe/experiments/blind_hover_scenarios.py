"""The runs of the P4 §5 experiment on :class:`ClosedLoop` (one process, seeded noise).

* :func:`speed_trial`: take off, run up to ``v0`` (a jerk-limited acceleration profile;
  along +x with the cut at x = 0 as in the thesis, along the arena diagonal above 5 m/s, see
  :class:`RunUp`), cut all mocap (the data channel then has nothing new to send), and let
  the watchdog take over when the offboard commands carry the mocap-lost flag. Reports the
  speed magnitude after ``hover_duration`` of emergency hover, or at floor/net contact if
  that comes first (P4 §5.3), and the kinetic-energy reduction from the cut.
* :func:`command_loss_trial`: the command channel goes down in hover: emergency hover, crash
  landing, motors off; reports the touchdown speed.
* :func:`recovery_trial`: mocap out for ``outage`` seconds in hover, then back: the watchdog
  hands control back and the vehicle returns to its setpoint without touching the floor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fma_failsafe.core.blind_hover.params import BlindHoverParams
from fma_failsafe.core.blind_hover.switching import Mode
from fma_failsafe.experiments.blind_hover_loop import ClosedLoop, MODE_CODES
from fma_msgs_py.records import Trajectory, TrajectoryPoint

DIAGONAL_ABOVE = 5.0        # m/s: faster runs fly the arena diagonal (see RunUp)
FLOOR_CONTACT = 0.08          # m: height of the centre of mass at floor contact (box 0.04 m)
ARENA_HALF = 5.0


def run_up(start_xy, height: float, v0: float, accel: float, start: float,
           jerk_time: float = 0.2, cruise: float = 4.0, dt: float = 0.01,
           heading_deg: float = 0.0) -> Trajectory:
    """Hover at ``start_xy``, accelerate along ``heading_deg`` (0 = +x) to ``v0`` (peak
    ``accel``, ramps of ``jerk_time``), then cruise."""
    u = np.array([math.cos(math.radians(heading_deg)), math.sin(math.radians(heading_deg))])
    x0 = np.asarray(start_xy, dtype=float)[:2]

    def pos(s_: float) -> tuple[float, float, float]:
        return (float(x0[0] + s_ * u[0]), float(x0[1] + s_ * u[1]), height)
    jerk = accel / jerk_time
    s_, v, a, t = 0.0, 0.0, 0.0, 0.0
    points = [TrajectoryPoint(0.0, pos(0.0))]
    phase = 'up'
    while True:
        if phase == 'up':
            a = min(a + jerk * dt, accel)
            if v + a * a / (2 * jerk) >= v0:      # start the ramp down now
                phase = 'down'
        if phase == 'down':
            a = max(a - jerk * dt, 0.0)
        v = min(v + a * dt, v0)
        s_ += v * dt
        t += dt
        points.append(TrajectoryPoint(round(t, 6), pos(s_), (float(v * u[0]), float(v * u[1]),
                                                             0.0),
                                      (float(a * u[0]), float(a * u[1]), 0.0)))
        if phase == 'down' and a <= 0.0:
            break
    for i in range(1, int(cruise / 0.05) + 1):
        tc = t + 0.05 * i
        points.append(TrajectoryPoint(round(tc, 6), pos(s_ + v0 * 0.05 * i),
                                      (float(v0 * u[0]), float(v0 * u[1]), 0.0)))
    return Trajectory(start=start, points=tuple(points))


def run_up_distance(v0: float, accel: float, jerk_time: float = 0.2) -> float:
    traj = run_up((0.0, 0.0), 1.0, v0, accel, 0.0, jerk_time, cruise=0.0)
    return traj.points[-1].position[0]


@dataclass(frozen=True)
class RunUp:
    """Where a speed run starts, which way it flies and where mocap is cut.

    Up to ``DIAGONAL_ABOVE`` m/s the run is the thesis's: along +x, cut at x = 0. Faster, the
    10 m arena is too short for the straight run (8 m/s: 5.5 m of run-up and settling, then
    some 6 m of braking under the 60 deg limit; P4's vehicle hit the floor before 2 s, ours
    holds its height and would reach the net at x = 4.8 m at ~5 m/s): the run then flies the
    arena diagonal (45 deg) from the corner and mocap is cut once it has settled at v0, which
    leaves 7.6 m to the opposite nets. The direction is physically irrelevant: yaw stays 0
    and the onboard estimator and emergency controller work in the yawed frame, both
    channels alike (x and y each carry v0 / sqrt 2)."""

    start: tuple[float, float]       # hover point before the run-up (x, y), m
    heading_deg: float               # direction of flight, 0 = +x
    cut_distance: float              # along-track distance from start at which mocap is cut
    accel: float                     # m/s^2, peak run-up acceleration

    @property
    def unit(self) -> np.ndarray:
        h = math.radians(self.heading_deg)
        return np.array([math.cos(h), math.sin(h)])

    def along(self, xy) -> float:
        return float(np.dot(np.asarray(xy, float)[:2] - self.start, self.unit))

    @property
    def cut_point(self) -> tuple[float, float]:
        p = np.asarray(self.start) + self.cut_distance * self.unit
        return (float(p[0]), float(p[1]))

    def describe(self) -> dict:
        return {'start': list(self.start), 'heading_deg': self.heading_deg,
                'cut_point': [round(c, 3) for c in self.cut_point],
                'cut_distance': round(self.cut_distance, 3), 'accel': self.accel}

    @staticmethod
    def for_speed(v0: float, accel: float | None = None) -> 'RunUp':
        if accel is None:
            accel = 12.0 if v0 > 5.0 else 5.0
        if v0 <= 0:
            return RunUp((0.0, 0.0), 0.0, 0.0, accel)
        needed = run_up_distance(v0, accel) + 0.6 + 0.15 * v0     # run-up + settling
        if v0 <= DIAGONAL_ABOVE:
            back = min(needed, ARENA_HALF - 0.4)
            return RunUp((-back, 0.0), 0.0, back, accel)
        corner = ARENA_HALF - 0.5
        return RunUp((-corner, -corner), 45.0, min(needed, 2 * corner * math.sqrt(2) - 1.0),
                     accel)


def _take_off(loop: ClosedLoop, position, rest: float = 2.0, settle: float = 3.5) -> None:
    """Rest on the floor (power-on gyro calibration), take off to ``position``, settle."""
    loop.sim.set_pose('cf1', [position[0], position[1], 0.0])
    loop.run_for(rest)
    loop.flight.set_setpoint(loop.time, position, 0.0)
    loop.run_for(settle)


def _transition_time(loop: ClosedLoop, new: Mode, after: float = -math.inf) -> float | None:
    for t, _, mode, _ in loop.transitions:
        if mode == new.value and t >= after:
            return t
    return None


def _sample(loop: ClosedLoop, t: float) -> dict:
    a = loop.trace.arrays()
    i = min(int(np.searchsorted(a['t'], t)), len(a['t']) - 1)
    v = np.array([a['vx'][i], a['vy'][i], a['vz'][i]])
    return {'t': float(a['t'][i]), 'position': [float(a[c][i]) for c in 'xyz'],
            'velocity': v.tolist(), 'speed': float(np.linalg.norm(v))}


def speed_trial(world: str | Path, v0: float, seed: int, params: BlindHoverParams | None = None,
                height: float = 2.0, accel: float | None = None,
                max_tilt_deg: float = 60.0, profile=None) -> dict:
    """One run of P4 §5.1 from ``v0`` m/s; the result dict plus the trace arrays.
    ``profile``: realism profile name or object (None = the world's)."""
    loop = ClosedLoop(world, seed, params, max_tilt_deg=max_tilt_deg, profile=profile)
    geo = RunUp.for_speed(v0, accel)
    _take_off(loop, [*geo.start, height])
    if v0 > 0:
        loop.flight.set_trajectory(loop.time, run_up(geo.start, height, v0, geo.accel,
                                                     loop.time, heading_deg=geo.heading_deg))
        if not loop.run_until(lambda: geo.along(loop.truth().position) >= geo.cut_distance,
                              timeout=10.0):
            raise RuntimeError(f'v0={v0}: the run-up never reached the cut point')
    cut = loop.time
    at_cut = _sample(loop, cut)
    loop.mocap.outage = True
    hover_s = loop.watchdog.params.switching.hover_duration
    loop.run_until(lambda: loop.watchdog.mode in (Mode.IDLE, Mode.MOTORS_OFF)
                   or loop.truth().position[2] < FLOOR_CONTACT, timeout=hover_s + 6.0)
    loop.run_for(0.3)
    start = _transition_time(loop, Mode.EMERGENCY_HOVER, cut)
    tr = loop.trace.arrays()
    contact_idx = np.nonzero((tr['t'] > cut) & (tr['z'] < FLOOR_CONTACT))[0]
    contact_t = float(tr['t'][contact_idx[0]]) if contact_idx.size else None
    wall_idx = np.nonzero((tr['t'] > cut) & (np.maximum(np.abs(tr['x']), np.abs(tr['y']))
                                             > ARENA_HALF - 0.25))[0]
    wall_t = float(tr['t'][wall_idx[0]]) if wall_idx.size else None
    result = {'v0': v0, 'seed': seed, 'cut_time': cut, 'speed_at_cut': at_cut['speed'],
              'emergency_start': start, 'transitions': loop.transitions, 'run_up': geo.describe(),
              'floor_contact_time': contact_t,
              'floor_impact_speed': None if contact_t is None
              else _sample(loop, contact_t - 0.01)['speed'],
              'wall_contact': bool(wall_idx.size)}
    if start is None:
        result.update(end_speed=None, ended_by='no emergency')
        return result | {'trace': tr}
    end_t = start + hover_s
    ended_by = 'hover_duration'
    if contact_t is not None and contact_t < end_t:
        end_t, ended_by = contact_t - 0.01, 'floor_contact'
    if wall_t is not None and wall_t < end_t:
        end_t, ended_by = wall_t - 0.01, 'net_contact'
    end = _sample(loop, end_t)
    result.update(end_speed=end['speed'], end_velocity=end['velocity'], end_time=end['t'],
                  end_position=end['position'], ended_by=ended_by,
                  kinetic_energy_reduction=1.0 - (end['speed'] / at_cut['speed']) ** 2
                  if at_cut['speed'] > 0.5 else None)
    return result | {'trace': tr}


def command_loss_trial(world: str | Path, seed: int, params: BlindHoverParams | None = None,
                       height: float = 2.0, profile=None) -> dict:
    loop = ClosedLoop(world, seed, params, profile=profile)
    _take_off(loop, [0.0, 0.0, height])
    cut = loop.time
    loop.command_link.settings.down = True
    loop.run_until(lambda: loop.watchdog.mode in (Mode.IDLE, Mode.MOTORS_OFF), timeout=10.0)
    loop.run_for(0.5)
    tr = loop.trace.arrays()
    after = tr['t'] > cut
    touchdown = np.nonzero(after & (tr['z'] < FLOOR_CONTACT))[0]
    vz = float(tr['vz'][touchdown[0] - 1]) if touchdown.size else None
    return {'seed': seed, 'cut_time': cut, 'transitions': loop.transitions,
            'touchdown_time': float(tr['t'][touchdown[0]]) if touchdown.size else None,
            'touchdown_vertical_speed': abs(vz) if vz is not None else None,
            'drift_m': float(np.hypot(tr['x'][-1], tr['y'][-1])),
            'final_mode': loop.watchdog.mode.value, 'trace': tr}


def recovery_trial(world: str | Path, seed: int, params: BlindHoverParams | None = None,
                   height: float = 2.0, outage: float = 1.0, profile=None) -> dict:
    loop = ClosedLoop(world, seed, params, profile=profile)
    _take_off(loop, [0.0, 0.0, height])
    cut = loop.time
    loop.mocap.outage = True
    loop.run_for(outage)
    loop.mocap.outage = False
    back = loop.time
    loop.run_for(4.0)
    tr = loop.trace.arrays()
    after = tr['t'] > cut
    handback = _transition_time(loop, Mode.NORMAL, cut)
    final = np.array([tr['x'][-1], tr['y'][-1], tr['z'][-1]])
    return {'seed': seed, 'cut_time': cut, 'mocap_back': back, 'transitions': loop.transitions,
            'handback_time': handback,
            'handback_delay': None if handback is None else handback - back,
            'min_height': float(tr['z'][after].min()),
            'max_emergency_mode': max((int(m) for m in tr['mode'][after]), default=0),
            'final_error_m': float(np.linalg.norm(final - [0.0, 0.0, height])),
            'crashed': bool(tr['z'][after].min() < FLOOR_CONTACT),
            'final_mode': loop.watchdog.mode.value,
            'emergency_modes_seen': sorted({k.value for k, c in MODE_CODES.items()
                                            if np.any(tr['mode'][after] == c)}),
            'trace': tr}
