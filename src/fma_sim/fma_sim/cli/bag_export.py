"""Tables of the standard fma topics from a bag (CSV columns) and their plots (PNG, Agg).

Rows are built from rosbags-decoded messages: odometry (truth, estimate, radio data,
reference), mocap poses/points, commands (``sensor_msgs/Joy``: c, p, q, r, armed,
mocap_lost), DiagnosticArray topics (events, failsafe state, diagnostics: one row per status).
"""
from __future__ import annotations

import csv
import re
from pathlib import Path
from typing import Any, Callable

_VEH = r'([A-Za-z][A-Za-z0-9_]*)'
Row = list[Any]


def _t(msg: Any, log_ns: int) -> float:
    h = getattr(msg, 'header', None)
    if h is not None and (h.stamp.sec or h.stamp.nanosec):
        return h.stamp.sec + h.stamp.nanosec * 1e-9
    return log_ns * 1e-9


def _odom(log_ns: int, m: Any) -> list[Row]:
    p, q, v, w = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist.linear, \
        m.twist.twist.angular
    return [[log_ns * 1e-9, _t(m, log_ns), p.x, p.y, p.z, q.x, q.y, q.z, q.w, v.x, v.y, v.z,
             w.x, w.y, w.z]]


def _pose(log_ns: int, m: Any) -> list[Row]:
    p, q = m.pose.position, m.pose.orientation
    return [[log_ns * 1e-9, _t(m, log_ns), p.x, p.y, p.z, q.x, q.y, q.z, q.w]]


def _point(log_ns: int, m: Any) -> list[Row]:
    return [[log_ns * 1e-9, _t(m, log_ns), m.point.x, m.point.y, m.point.z]]


def _joy(log_ns: int, m: Any) -> list[Row]:
    axes = list(m.axes) + [float('nan')] * (4 - len(m.axes))
    buttons = list(m.buttons) + [0] * (2 - len(m.buttons))
    return [[log_ns * 1e-9, _t(m, log_ns), *axes[:4], *buttons[:2]]]


def _diag(log_ns: int, m: Any) -> list[Row]:
    rows = []
    for s in m.status:
        level = s.level[0] if isinstance(s.level, (bytes, bytearray)) else int(s.level)
        values = ';'.join(f'{kv.key}={kv.value}' for kv in s.values)
        rows.append([log_ns * 1e-9, _t(m, log_ns), s.name, s.hardware_id, level, s.message,
                     values])
    return rows


ODOM_COLS = ['log_t', 't', 'x', 'y', 'z', 'qx', 'qy', 'qz', 'qw', 'vx', 'vy', 'vz', 'wx', 'wy',
             'wz']
TABLES: list[tuple[str, str, list[str], Callable[[int, Any], list[Row]]]] = [
    # (topic regex, message type, columns, row builder)
    (rf'^/{_VEH}/truth/odom$', 'nav_msgs/msg/Odometry', ODOM_COLS, _odom),
    (rf'^/{_VEH}/estimate/odom$', 'nav_msgs/msg/Odometry', ODOM_COLS, _odom),
    (rf'^/{_VEH}/radio/data$', 'nav_msgs/msg/Odometry', ODOM_COLS, _odom),
    (rf'^/{_VEH}/controller/reference$', 'nav_msgs/msg/Odometry', ODOM_COLS, _odom),
    (rf'^/mocap/{_VEH}/pose$', 'geometry_msgs/msg/PoseStamped',
     ['log_t', 't', 'x', 'y', 'z', 'qx', 'qy', 'qz', 'qw'], _pose),
    (rf'^/{_VEH}/setpoint$', 'geometry_msgs/msg/PoseStamped',
     ['log_t', 't', 'x', 'y', 'z', 'qx', 'qy', 'qz', 'qw'], _pose),
    (rf'^/mocap/{_VEH}/point$', 'geometry_msgs/msg/PointStamped', ['log_t', 't', 'x', 'y', 'z'],
     _point),
    (rf'^/{_VEH}/(radio/)?cmd$', 'sensor_msgs/msg/Joy',
     ['log_t', 't', 'c', 'p', 'q', 'r', 'armed', 'mocap_lost'], _joy),
    (r'.*', 'diagnostic_msgs/msg/DiagnosticArray',
     ['log_t', 't', 'name', 'hardware_id', 'level', 'message', 'values'], _diag),
]


def table_for(topic: str, msgtype: str) -> tuple[list[str], Callable] | None:
    """Columns and row builder for a topic, None when it is not a standard fma topic."""
    for pattern, mtype, cols, build in TABLES:
        if mtype == msgtype and re.match(pattern, topic):
            return cols, build
    return None


def csv_name(topic: str) -> str:
    return topic.strip('/').replace('/', '__') + '.csv'


def write_csv(path: Path, columns: list[str], rows: list[Row]) -> None:
    with path.open('w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(columns)
        writer.writerows(rows)


def plot_vehicle(path: Path, vehicle: str, tables: dict[str, list[Row]]) -> None:
    """Position truth / mocap / estimate (x, y, z), commands, failsafe and fault events."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(5, 1, figsize=(10, 12), sharex=True)
    for k, axis in enumerate('xyz'):
        ax = axes[k]
        for topic, style, label in ((f'/{vehicle}/truth/odom', '-', 'truth'),
                                    (f'/mocap/{vehicle}/pose', '.', 'mocap'),
                                    (f'/{vehicle}/estimate/odom', '--', 'estimate'),
                                    (f'/{vehicle}/setpoint', 'o', 'setpoint')):
            rows = tables.get(topic) or []
            if rows:
                ax.plot([r[0] for r in rows], [r[2 + k] for r in rows], style, label=label,
                        markersize=2 if style == '.' else 4)
        ax.set_ylabel(f'{axis} [m]')
        ax.grid(True)
        if k == 0:
            ax.legend(loc='upper right', fontsize='small')
    cmd = tables.get(f'/{vehicle}/cmd') or tables.get(f'/{vehicle}/radio/cmd') or []
    ax = axes[3]
    if cmd:
        t = [r[0] for r in cmd]
        ax.plot(t, [r[2] for r in cmd], label='c [m/s²]')
        for i, name in enumerate('pqr'):
            ax.plot(t, [r[3 + i] for r in cmd], label=f'{name} [rad/s]')
        ax.legend(loc='upper right', fontsize='small', ncol=4)
    ax.set_ylabel('command: c [m/s²], p, q, r [rad/s]')
    ax.grid(True)
    ax = axes[4]
    fs = tables.get(f'/{vehicle}/failsafe/state') or []
    if fs:
        ax.step([r[0] for r in fs], [r[4] for r in fs], where='post', label='failsafe level')
    for r in tables.get('/fma/events') or []:
        if r[3] in ('', vehicle) or vehicle in str(r[3]).split(','):
            ax.axvline(r[0], color='red' if r[4] else 'grey', alpha=0.5)
            ax.text(r[0], 0.5, r[2], rotation=90, fontsize=6, va='bottom')
    ax.set_ylim(-0.2, 3.2)
    ax.set_ylabel('failsafe level\n(0 normal, 1 active, 2 emergency)\nand events', fontsize=8)
    ax.set_xlabel('log time (sim time for fma bags) [s]')
    ax.grid(True)
    fig.suptitle(f'{vehicle}: position (truth, mocap, estimate), commands, failsafe and events')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
