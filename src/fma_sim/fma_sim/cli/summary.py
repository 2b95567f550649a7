"""``fma summary BAG``: one-screen flight summary per vehicle, and a PNG of the flight.

Per vehicle: hover error RMS (truth ``/<v>/truth/odom`` vs ``/<v>/setpoint`` in ``hover``),
tracking RMS (truth vs ``/<v>/controller/reference`` in ``waypoint`` phases), max error, flight
time; for the bag: the real-time factor (sim / wall duration from the recorder's custom data).
"""
from __future__ import annotations

import argparse
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from fma_msgs_py.topics import EVENTS, REFERENCE, SETPOINT, TRUTH_ODOM
from fma_sim.bag.reader import BagError, BagInfo, bag_info, read_messages
from fma_sim.cli import flight_metrics as fm
from fma_sim.cli.errors import CliError

_TRUTH_RE = re.compile(r'^/([A-Za-z][A-Za-z0-9_]*)/truth/odom$')


@dataclass
class VehicleSeries:
    """Time series of one vehicle read from a bag (sim seconds, metres)."""

    truth_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    truth_p: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    setpoint_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    setpoint_p: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    reference_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    reference_p: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('summary', help='flight summary of a bag (errors, phases, RTF)',
                              description=__doc__.split('\n\n')[1].replace('\n', ' '))
    p.add_argument('bag', type=Path, help='rosbag2 directory (e.g. out/demo-<timestamp>)')
    p.add_argument('--png', type=Path, metavar='FILE',
                   help='plot file (default: <BAG>-summary.png beside the bag)')
    p.add_argument('--no-png', action='store_true', help='do not write a plot')
    p.set_defaults(func=run)


def _stamp(msg: Any, log_ns: int) -> float:
    """Header stamp in seconds, or the log time when the header is not stamped."""
    header = getattr(msg, 'header', None)
    if header is not None and (header.stamp.sec or header.stamp.nanosec):
        return header.stamp.sec + header.stamp.nanosec * 1e-9
    return log_ns * 1e-9


def _positions(items: list[tuple[int, Any]], get) -> tuple[np.ndarray, np.ndarray]:
    t = np.array([_stamp(m, ns) for ns, m in items], dtype=float)
    p = np.array([[get(m).x, get(m).y, get(m).z] for _, m in items], dtype=float).reshape(-1, 3)
    return t, p


def load_flight(bag: Path) -> tuple[BagInfo, dict[str, VehicleSeries], dict[str, list[fm.Phase]]]:
    """Read what the summary needs from a bag: series and phases per vehicle."""
    info = bag_info(bag)
    events_topic = EVENTS.name()
    bodies = [m.group(1) for t in info.topics if (m := _TRUTH_RE.match(t))]
    wanted = {events_topic}
    for b in bodies:
        wanted |= {TRUTH_ODOM.name(body=b), SETPOINT.name(vehicle=b), REFERENCE.name(vehicle=b)}
    data = read_messages(bag, [t for t in wanted if t in info.topics])
    events = [(_stamp(msg, ns), s.name, s.hardware_id)
              for ns, msg in data.get(events_topic, []) for s in msg.status]
    phases = fm.phases_from_events(events)
    series = {}
    for b in bodies:
        s = VehicleSeries()
        s.truth_t, s.truth_p = _positions(data.get(TRUTH_ODOM.name(body=b), []),
                                          lambda m: m.pose.pose.position)
        s.setpoint_t, s.setpoint_p = _positions(data.get(SETPOINT.name(vehicle=b), []),
                                                lambda m: m.pose.position)
        s.reference_t, s.reference_p = _positions(data.get(REFERENCE.name(vehicle=b), []),
                                                  lambda m: m.pose.pose.position)
        if b in phases or len(s.setpoint_t) or len(s.reference_t):   # vehicles, not balls
            series[b] = s
    return info, series, phases


def _mm(value: float) -> str:
    return 'n/a' if not math.isfinite(value) else f'{value * 1000:.1f}'


def _stats_line(label: str, s: fm.ErrorStats) -> str:
    if not s.samples:
        return f'  {label:<9} no samples'
    x, y, z = (_mm(v) for v in s.rms_axes)
    return (f'  {label:<9} RMS {_mm(s.rms_3d):>7} mm (x {x}, y {y}, z {z})  max '
            f'{_mm(s.max_3d)} mm  over {s.duration:.1f} s, {s.samples} samples')


def format_summary(info: BagInfo, metrics: list[fm.VehicleMetrics]) -> str:
    sim, wall, rtf = info.sim_duration_s, info.wall_duration_s, info.real_time_factor
    lines = [f'bag {info.path}: {info.message_count} messages, {len(info.topics)} topics, '
             f'{info.duration_ns * 1e-9:.1f} s']
    if rtf is not None:
        lines.append(f'  sim {sim:.2f} s in wall {wall:.2f} s: real-time factor {rtf:.3f}')
    else:
        lines.append('  real-time factor: n/a (no sim-time span in the bag metadata)')
    if not metrics:
        lines.append('  no vehicles (no /<v>/truth/odom with setpoints, reference or '
                     'mission events)')
    for m in metrics:
        ft = 'n/a' if m.flight_time is None else f'{m.flight_time:.1f} s'
        phases = ', '.join(f'{p.kind} {p.start:.1f}' for p in m.phases) or 'no mission events'
        lines.append(f'vehicle {m.vehicle}: flight time {ft}; phases (start, s): {phases}')
        lines.append(_stats_line('hover', m.hover))
        lines.append(_stats_line('tracking', m.tracking))
        lines.append(f'  max error {_mm(m.max_error)} mm')
    return '\n'.join(lines)


def summarize(bag: Path, png: Path | None) -> str:
    """The summary text of a bag (and the plot written to ``png`` unless None)."""
    try:
        info, series, phases = load_flight(bag)
    except BagError as exc:
        raise CliError(str(exc)) from None
    metrics = [fm.vehicle_metrics(v, s.truth_t, s.truth_p, s.setpoint_t, s.setpoint_p,
                                  s.reference_t, s.reference_p, phases.get(v, []))
               for v, s in sorted(series.items())]
    text = format_summary(info, metrics)
    if png is not None and series:
        from fma_sim.cli.summary_plot import plot_flight
        plot_flight(png, series, phases, title=str(bag))
        text += f'\nplot: {png}'
    return text


def run(args: argparse.Namespace) -> int:
    bag = args.bag
    if not bag.exists():
        raise CliError(f'{bag}: no such bag')
    png = None if args.no_png else (args.png or bag.parent / f'{bag.name}-summary.png')
    print(summarize(bag, png))
    return 0
