"""Every fma topic name paired with its message type and QoS, in one place.

Pure Python (no rclpy import at module load): cores may use the names; nodes
call :func:`qos_profile` and :func:`message_class` to create endpoints.

Conventions documented here once:

* ``/<v>/cmd`` and ``/<v>/radio/cmd`` carry a :class:`fma_msgs_py.records.RadioCommand`
  as ``sensor_msgs/Joy``: ``axes = [c, p, q, r]`` (mass-normalised collective
  thrust in m/s^2, body rates in rad/s, FLU body frame) and
  ``buttons = [armed, mocap_lost]``.
* ``nav_msgs/Odometry``: pose in ``header.frame_id`` (``map``), twist in
  ``child_frame_id`` (``<v>/base_link``), as REP 105 / the message definition say.
* ``/<v>/rotors`` is ``sensor_msgs/JointState``: one joint per propeller
  (``<v>/rotor<i>``), ``velocity`` = body-relative rotor speed (rad/s, signed by
  handedness), ``effort`` = thrust (N).
* ``/<v>/trajectory`` is ``trajectory_msgs/MultiDOFJointTrajectory`` with one
  joint (the vehicle): ``transforms`` = position and yaw, ``velocities`` /
  ``accelerations`` = linear world-frame derivatives, ``header.stamp`` = the
  trajectory's start time.
* ``/<v>/planner/target`` is an :class:`fma_msgs_py.records.InterceptionTarget` as a
  one-point ``MultiDOFJointTrajectory`` (see ``conversions.target_to_msg``): NaN = free.
* ``/<v>/uwb/range`` is ``sensor_msgs/Range``: ``header.frame_id`` = anchor frame
  ``uwb/anchor<id>``, ``range`` (m), ``variance`` (m^2), ``radiation_type`` 2 (radio);
  anchor positions are in the latched ``/uwb/anchors`` (``visualization_msgs/MarkerArray``,
  ``ns`` ``uwb_anchors``, marker ``id`` = anchor id, ``pose.position`` = anchor position).
  The stamp is the start of the exchange (the tag's M0); ``variance`` is the radio's nominal
  line-of-sight variance (the estimator may use its own, ``uwb_ekf.range_variance``).
* ``/fma/events`` and ``/diagnostics`` use ``diagnostic_msgs/DiagnosticArray``:
  one status per event, ``name`` = ``<source>/<kind>``, ``hardware_id`` = body.
"""
from __future__ import annotations

import enum
import importlib
import re
from dataclasses import dataclass
from typing import Any

_NAME_RE = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')


class QosKind(enum.Enum):
    """The handful of QoS profiles fma uses (see :func:`qos_profile`)."""

    SENSOR = 'sensor'        # best effort, keep last 10, volatile
    RELIABLE = 'reliable'    # reliable, keep last 10, volatile
    COMMAND = 'command'      # reliable, keep last 1: only the newest command matters
    LATCHED = 'latched'      # reliable, keep last 1, transient local
    EVENTS = 'events'        # reliable, keep last 100, transient local
    CLOCK = 'clock'          # best effort, keep last 1 (what rclpy's TimeSource subscribes with)


@dataclass(frozen=True)
class TopicSpec:
    """A topic pattern (``{vehicle}`` / ``{body}`` placeholders), its type and QoS."""

    pattern: str
    msg_type: str            # 'pkg/msg/Name'
    qos: QosKind
    rate_hz: float | None    # nominal rate; None = on change / on event
    description: str

    def name(self, **fields: str) -> str:
        """Fill the placeholders, validating every name token."""
        for key, value in fields.items():
            if not isinstance(value, str) or not _NAME_RE.match(value):
                raise ValueError(f'invalid {key} name {value!r}: use letters, digits and _ '
                                 f'(starting with a letter)')
        try:
            return self.pattern.format(**fields)
        except KeyError as exc:
            raise ValueError(f'topic {self.pattern} needs a value for {exc.args[0]}') from None


CLOCK = TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', QosKind.CLOCK, None,
                  'simulation time, published only by the arena')
TRUTH_ODOM = TopicSpec('/{body}/truth/odom', 'nav_msgs/msg/Odometry', QosKind.SENSOR, 200.0,
                       'ground-truth state of a vehicle or ball')
IMU = TopicSpec('/{vehicle}/imu', 'sensor_msgs/msg/Imu', QosKind.SENSOR, 800.0,
                'onboard accelerometer (specific force) and rate gyro, with noise and bias')
ROTORS = TopicSpec('/{vehicle}/rotors', 'sensor_msgs/msg/JointState', QosKind.SENSOR, 200.0,
                   'rotor speeds (velocity) and thrusts (effort)')
MOCAP_POSE = TopicSpec('/mocap/{vehicle}/pose', 'geometry_msgs/msg/PoseStamped', QosKind.SENSOR,
                       200.0, 'motion-capture pose of a vehicle, stamped at capture time')
MOCAP_POINT = TopicSpec('/mocap/{body}/point', 'geometry_msgs/msg/PointStamped', QosKind.SENSOR,
                        200.0, 'motion-capture position of a ball')
ESTIMATE_ODOM = TopicSpec('/{vehicle}/estimate/odom', 'nav_msgs/msg/Odometry', QosKind.SENSOR,
                          200.0, 'offboard state estimate with covariance')
SETPOINT = TopicSpec('/{vehicle}/setpoint', 'geometry_msgs/msg/PoseStamped', QosKind.RELIABLE,
                     None, 'position + yaw setpoint for the controller')
TRAJECTORY = TopicSpec('/{vehicle}/trajectory', 'trajectory_msgs/msg/MultiDOFJointTrajectory',
                       QosKind.RELIABLE, 50.0, 'trajectory for the controller to track')
REFERENCE = TopicSpec('/{vehicle}/controller/reference', 'nav_msgs/msg/Odometry', QosKind.RELIABLE,
                      50.0, 'reference state the controller is tracking right now')
COMMAND = TopicSpec('/{vehicle}/cmd', 'sensor_msgs/msg/Joy', QosKind.COMMAND, 50.0,
                    'offboard command (thrust, body rates, flags) into the radio')
NOMINAL_COMMAND = TopicSpec('/{vehicle}/nominal/cmd', 'sensor_msgs/msg/Joy', QosKind.COMMAND, 50.0,
                            'normal controller output when a relaxed_hover node sits in front of '
                            'the radio (it forwards it to /<v>/cmd until a propeller is lost)')
RADIO_COMMAND = TopicSpec('/{vehicle}/radio/cmd', 'sensor_msgs/msg/Joy', QosKind.COMMAND, 50.0,
                          'command as delivered to the vehicle by the radio')
ONBOARD_COMMAND = TopicSpec('/{vehicle}/onboard/cmd', 'sensor_msgs/msg/Joy', QosKind.COMMAND, 800.0,
                            'command into the firmware from an onboard failsafe that sits between '
                            'the radio and the firmware (arena command_input: onboard)')
RADIO_DATA = TopicSpec('/{vehicle}/radio/data', 'nav_msgs/msg/Odometry', QosKind.RELIABLE, 10.0,
                       'offboard estimate delivered to the vehicle over the data channel')
FAILSAFE_STATE = TopicSpec('/{vehicle}/failsafe/state', 'diagnostic_msgs/msg/DiagnosticArray',
                           QosKind.RELIABLE, 10.0, 'failsafe state machine of a vehicle')
DIAGNOSTICS = TopicSpec('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray', QosKind.RELIABLE,
                        1.0, 'node health (rates, delays, faults)')
EVENTS = TopicSpec('/fma/events', 'diagnostic_msgs/msg/DiagnosticArray', QosKind.EVENTS, None,
                   'faults injected, throws, catches, mission progress')

# --- ball catching (P1 §9) and interception planning (P2) --------------------------------
INTERCEPT_TARGET = TopicSpec('/{vehicle}/planner/target', 'trajectory_msgs/msg/MultiDOFJointTrajectory',
                             QosKind.RELIABLE, 50.0,
                             'interception target (partially specified end state at a time) for a '
                             'trajectory planner such as the MPC')
BALL_ESTIMATE = TopicSpec('/{body}/estimate/odom', 'nav_msgs/msg/Odometry', QosKind.SENSOR, 200.0,
                          'estimated ball state (position, world velocity) from its mocap points')
BALL_PREDICTION = TopicSpec('/{body}/prediction', 'nav_msgs/msg/Path', QosKind.RELIABLE, 10.0,
                            'predicted flight of a ball to the floor')
CATCHER_STATUS = TopicSpec('/{vehicle}/catcher/status', 'diagnostic_msgs/msg/DiagnosticArray',
                           QosKind.RELIABLE, 50.0,
                           'per planning cycle: candidates, survivors, compute time, catch time')
CATCHER_CANDIDATES = TopicSpec('/{vehicle}/catcher/candidates',
                               'visualization_msgs/msg/MarkerArray', QosKind.RELIABLE, 5.0,
                               'thinned candidate primitives of the latest cycle (line strips)')
# --- UWB ranging (P6) -----------------------------------------------------------------------
UWB_ANCHORS = TopicSpec('/uwb/anchors', 'visualization_msgs/msg/MarkerArray', QosKind.LATCHED,
                        None, 'UWB anchor ids and positions')
UWB_RANGE = TopicSpec('/{vehicle}/uwb/range', 'sensor_msgs/msg/Range', QosKind.SENSOR, 200.0,
                      'one two-way UWB range between the vehicle tag and one anchor')
UWB_ESTIMATE = TopicSpec('/{vehicle}/uwb/odom', 'nav_msgs/msg/Odometry', QosKind.SENSOR, 200.0,
                         'UWB + IMU state estimate (P6) with covariance')
MPC_STATUS = TopicSpec('/{vehicle}/mpc/status', 'diagnostic_msgs/msg/DiagnosticArray',
                       QosKind.RELIABLE, 50.0,
                       'per interception-MPC cycle: outcome, solve time, horizon, cost')

ALL_TOPICS: tuple[TopicSpec, ...] = (
    CLOCK, TRUTH_ODOM, IMU, ROTORS, MOCAP_POSE, MOCAP_POINT, ESTIMATE_ODOM, SETPOINT, TRAJECTORY,
    REFERENCE, COMMAND, NOMINAL_COMMAND, RADIO_COMMAND, ONBOARD_COMMAND, RADIO_DATA, FAILSAFE_STATE, DIAGNOSTICS,
    EVENTS, INTERCEPT_TARGET, BALL_ESTIMATE, BALL_PREDICTION, CATCHER_STATUS, CATCHER_CANDIDATES,
    UWB_ANCHORS, UWB_RANGE, UWB_ESTIMATE, MPC_STATUS,
)


def qos_profile(kind: QosKind) -> Any:
    """The rclpy ``QoSProfile`` of a :class:`QosKind` (imports rclpy lazily)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    reliable, best_effort = ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT
    volatile, transient = DurabilityPolicy.VOLATILE, DurabilityPolicy.TRANSIENT_LOCAL
    table = {
        QosKind.SENSOR: (best_effort, volatile, 10),
        QosKind.RELIABLE: (reliable, volatile, 10),
        QosKind.COMMAND: (reliable, volatile, 1),
        QosKind.LATCHED: (reliable, transient, 1),
        QosKind.EVENTS: (reliable, transient, 100),
        QosKind.CLOCK: (best_effort, volatile, 1),
    }
    reliability, durability, depth = table[kind]
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth, reliability=reliability,
                      durability=durability)


def message_class(msg_type: str) -> type:
    """Import a message class from its ``pkg/msg/Name`` type string."""
    try:
        package, kind, name = msg_type.split('/')
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ValueError, ImportError, AttributeError):
        raise ValueError(f'unknown message type {msg_type!r}') from None


def create_publisher(node: Any, spec: TopicSpec, **names: str) -> Any:
    """A publisher of ``spec`` on ``node``: its message type, filled-in name and QoS."""
    return node.create_publisher(message_class(spec.msg_type), spec.name(**names),
                                 qos_profile(spec.qos))


def create_subscription(node: Any, spec: TopicSpec, callback: Any, *, raw: bool = False,
                        **names: str) -> Any:
    """A subscription to ``spec`` on ``node``: its message type, filled-in name and QoS.

    ``raw=True`` hands the callback the serialised CDR bytes: for a node that only forwards a
    message (the radio's data channel) or decodes one of many, this skips building a Python
    message per sample (~50 us for an Odometry).
    """
    return node.create_subscription(message_class(spec.msg_type), spec.name(**names), callback,
                                    qos_profile(spec.qos), raw=raw)
