"""The newest state of every scene layer, fed by messages (rclpy or rosbags alike).

Both the live node and the bag-to-MCAP writer hand each message to
:meth:`SceneInputs.ingest` with its layer kind and body name; the scene builder
reads the fields. Messages are duck-typed (rclpy messages and rosbags dataclasses
share field names) and converted through :mod:`fma_msgs_py.conversions` where a
conversion exists. A message that cannot be used (NaN, wrong sizes, an unknown
anchor frame) is dropped and counted in :attr:`SceneInputs.rejected` with its reason,
never raised.
"""
from __future__ import annotations

import math
import re
from collections import deque
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.conversions import (MessageError, msg_to_events, msg_to_trajectory,
                                     odometry_to_state, pose_to_arrays, seconds, xyz)
from fma_msgs_py.records import ArenaEvent, BodyState, Trajectory

ANCHOR_FRAME_RE = re.compile(r'^uwb/anchor(\d+)$')
MARKER_LINE_STRIP = 4
MARKER_DELETE, MARKER_DELETEALL = 2, 3
LOST_THRUST_N = 0.05          # a working motor is never commanded below 0.2 N while flying
SPINNING_THRUST_N = 0.15

KINDS = ('truth', 'estimate', 'uwb_estimate', 'mocap_pose', 'mocap_point', 'rotors',
         'trajectory', 'reference', 'failsafe', 'events', 'candidates', 'ball_prediction',
         'anchors', 'uwb_range')


@dataclass
class Rotors:
    stamp: float
    speeds: NDArray[np.float64]       # rad/s, body-relative
    thrusts: NDArray[np.float64]      # N

    def lost(self) -> list[int]:
        """1-based propellers giving no thrust while another one spins."""
        if self.thrusts.size == 0 or float(np.max(self.thrusts)) < SPINNING_THRUST_N:
            return []
        return [i + 1 for i, f in enumerate(self.thrusts) if abs(f) < LOST_THRUST_N]


@dataclass
class FailsafeStatus:
    level: int                         # diagnostic level: 0 OK, 1 WARN, 2 ERROR
    message: str
    values: dict[str, str]


@dataclass
class Candidate:
    points: NDArray[np.float64]        # (N, 3)
    rgba: tuple[float, float, float, float]


@dataclass
class VehicleInputs:
    truth: BodyState | None = None
    estimate: BodyState | None = None
    uwb_estimate: BodyState | None = None
    mocap: tuple[float, NDArray[np.float64], NDArray[np.float64]] | None = None
    rotors: Rotors | None = None
    trajectory: Trajectory | None = None
    reference: BodyState | None = None
    failsafe: dict[str, FailsafeStatus] = field(default_factory=dict)
    candidates: list[Candidate] = field(default_factory=list)
    ranges: dict[int, tuple[float, float]] = field(default_factory=dict)   # anchor -> (stamp, m)

    def failed_propellers(self) -> list[int]:
        """Lost propellers from the rotor data and the relaxed-hover failsafe's report."""
        lost = set(self.rotors.lost()) if self.rotors is not None else set()
        for status in self.failsafe.values():
            for token in status.values.get('failed', '').split(','):
                if token.strip().isdigit():
                    lost.add(int(token))
        return sorted(lost)

    def failsafe_level(self) -> int:
        return max((s.level for s in self.failsafe.values()), default=0)

    def failsafe_text(self) -> str:
        active = [s.values.get('mode', s.message) for s in self.failsafe.values() if s.level > 0]
        return ', '.join(active) if active else 'normal'


@dataclass
class BallInputs:
    truth: BodyState | None = None
    mocap: tuple[float, NDArray[np.float64]] | None = None
    prediction: NDArray[np.float64] | None = None      # (N, 3)


class SceneInputs:
    """Latest inputs per vehicle and ball; events and rejected messages kept on the side."""

    def __init__(self, vehicles: list[str], balls: list[str], *, event_history: int = 50) -> None:
        self.vehicles = {v: VehicleInputs() for v in vehicles}
        self.balls = {b: BallInputs() for b in balls}
        self.anchors: dict[int, NDArray[np.float64]] = {}
        self.events: deque[ArenaEvent] = deque(maxlen=event_history)
        self.new_events: list[ArenaEvent] = []          # drained by the event-log channel
        self.rejected: dict[str, int] = {}
        self.last_error: dict[str, str] = {}
        self.latest_stamp = 0.0

    # --- entry point ----------------------------------------------------------------------
    def ingest(self, kind: str, name: str, msg: Any) -> bool:
        """Take one message of layer ``kind`` for body ``name``; False if it was rejected."""
        handler = getattr(self, f'_on_{kind}', None)
        if handler is None:
            raise ValueError(f'unknown scene input kind {kind!r} (known: {", ".join(KINDS)})')
        try:
            handler(name, msg)
        except (MessageError, ValueError, TypeError, AttributeError, IndexError) as exc:
            key = f'{kind}:{name}' if name else kind
            self.rejected[key] = self.rejected.get(key, 0) + 1
            self.last_error[key] = str(exc) or type(exc).__name__
            return False
        return True

    def _vehicle(self, name: str) -> VehicleInputs:
        try:
            return self.vehicles[name]
        except KeyError:
            raise ValueError(f'unknown vehicle {name!r} (scene has: '
                             f'{", ".join(self.vehicles) or "none"})') from None

    def _ball(self, name: str) -> BallInputs:
        try:
            return self.balls[name]
        except KeyError:
            raise ValueError(f'unknown ball {name!r} (scene has: '
                             f'{", ".join(self.balls) or "none"})') from None

    def _stamp(self, t: float) -> None:
        """Newest truth stamp = the scene's sim time; a jump back over 1 s (a replay that
        loops or restarts) starts again from there."""
        if math.isfinite(t):
            jumped_back = t < self.latest_stamp - 1.0
            self.latest_stamp = t if jumped_back else max(self.latest_stamp, t)

    # --- handlers, one per layer ----------------------------------------------------------
    def _on_truth(self, name: str, msg: Any) -> None:
        state = odometry_to_state(msg)
        if name in self.vehicles:
            self.vehicles[name].truth = state
        else:
            self._ball(name).truth = state
        self._stamp(state.stamp)

    def _on_estimate(self, name: str, msg: Any) -> None:
        self._vehicle(name).estimate = odometry_to_state(msg)

    def _on_uwb_estimate(self, name: str, msg: Any) -> None:
        self._vehicle(name).uwb_estimate = odometry_to_state(msg)

    def _on_reference(self, name: str, msg: Any) -> None:
        self._vehicle(name).reference = odometry_to_state(msg)

    def _on_mocap_pose(self, name: str, msg: Any) -> None:
        self._vehicle(name).mocap = pose_to_arrays(msg)

    def _on_mocap_point(self, name: str, msg: Any) -> None:
        p = xyz(msg.point)
        if not np.all(np.isfinite(p)):
            raise MessageError(f'mocap point is not finite: {p.tolist()}')
        self._ball(name).mocap = (seconds(msg.header.stamp), p)

    def _on_rotors(self, name: str, msg: Any) -> None:
        speeds = np.asarray(msg.velocity, dtype=float)
        thrusts = np.asarray(msg.effort, dtype=float)
        if thrusts.size == 0 or (speeds.size and speeds.size != thrusts.size):
            raise MessageError(f'rotor state needs as many speeds as thrusts, got '
                               f'{speeds.size} and {thrusts.size}')
        if not (np.all(np.isfinite(speeds)) and np.all(np.isfinite(thrusts))):
            raise MessageError('rotor state has non-finite values')
        self._vehicle(name).rotors = Rotors(seconds(msg.header.stamp), speeds, thrusts)

    def _on_trajectory(self, name: str, msg: Any) -> None:
        self._vehicle(name).trajectory = msg_to_trajectory(msg)

    def _on_failsafe(self, name: str, msg: Any) -> None:
        vehicle = self._vehicle(name)
        for s in msg.status:
            level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
            vehicle.failsafe[s.name] = FailsafeStatus(int(level), s.message,
                                                      {kv.key: kv.value for kv in s.values})

    def _on_events(self, name: str, msg: Any) -> None:
        for event in msg_to_events(msg):
            self.events.append(event)
            self.new_events.append(event)

    def _on_candidates(self, name: str, msg: Any) -> None:
        vehicle = self._vehicle(name)
        lines = []
        for m in msg.markers:
            if m.action == MARKER_DELETEALL:
                lines = []
                continue
            if m.type != MARKER_LINE_STRIP or m.action == MARKER_DELETE or len(m.points) < 2:
                continue
            pts = np.array([[p.x, p.y, p.z] for p in m.points], dtype=float)
            if not np.all(np.isfinite(pts)):
                raise MessageError(f'candidate {m.id} has non-finite points')
            c = m.color
            lines.append(Candidate(pts, (c.r, c.g, c.b, c.a if c.a > 0 else 1.0)))
        vehicle.candidates = lines

    def _on_ball_prediction(self, name: str, msg: Any) -> None:
        pts = np.array([[p.pose.position.x, p.pose.position.y, p.pose.position.z]
                        for p in msg.poses], dtype=float).reshape(-1, 3)
        if not np.all(np.isfinite(pts)):
            raise MessageError('ball prediction has non-finite points')
        self._ball(name).prediction = pts

    def _on_anchors(self, name: str, msg: Any) -> None:
        for m in msg.markers:
            if m.action == MARKER_DELETEALL:
                self.anchors.clear()
            elif m.action == MARKER_DELETE:
                self.anchors.pop(int(m.id), None)
            else:
                p = xyz(m.pose.position)
                if not np.all(np.isfinite(p)):
                    raise MessageError(f'anchor {m.id} position is not finite')
                self.anchors[int(m.id)] = p

    def _on_uwb_range(self, name: str, msg: Any) -> None:
        match = ANCHOR_FRAME_RE.match(msg.header.frame_id)
        if match is None:
            raise MessageError(f'range frame_id {msg.header.frame_id!r} is not uwb/anchor<id>')
        r = float(msg.range)
        if not math.isfinite(r) or r < 0:
            raise MessageError(f'range must be finite and >= 0, got {r}')
        self._vehicle(name).ranges[int(match.group(1))] = (seconds(msg.header.stamp), r)
