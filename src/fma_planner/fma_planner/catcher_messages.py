"""The catcher's outputs as standard ROS messages (its node publishes them): the status as a
DiagnosticArray, the predicted ball flight as a Path, the candidate primitives as line-strip
markers (chosen green, feasible blue, rejected red)."""
from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from visualization_msgs.msg import Marker, MarkerArray

from fma_msgs_py import frames
from fma_msgs_py.conversions import diagnostic_array, point, time_msg
from fma_planner.core.catcher.ball_model import BallFlight
from fma_planner.core.catcher.catch_supervisor import SupervisorOutput
from fma_planner.core.catcher.reference import candidate_paths
from fma_planner.core.catcher.search import SearchResult

COLOURS = {'chosen': (0.1, 0.9, 0.1, 1.0), 'feasible': (0.2, 0.4, 1.0, 0.5),
           'rejected': (0.9, 0.2, 0.2, 0.3)}


def status_msg(out: SupervisorOutput, vehicle: str, drag: float, throws: int) -> DiagnosticArray:
    """One cycle's mode, outcome and search statistics (level 1 when nothing is feasible)."""
    s = out.stats
    values = [KeyValue(key='mode', value=out.mode.value),
              KeyValue(key='outcome', value=out.status),
              KeyValue(key='drag', value=f'{drag:.5f}'),
              KeyValue(key='throws', value=str(throws))]
    if s is not None:
        values += [KeyValue(key='candidates', value=str(s.enumerated)),
                   KeyValue(key='evaluated', value=str(s.evaluated)),
                   KeyValue(key='input_feasible', value=str(s.input_feasible)),
                   KeyValue(key='survivors', value=str(s.survivors)),
                   KeyValue(key='stop_searched', value=str(s.stop_searched)),
                   KeyValue(key='stop_primitives', value=str(s.stop_primitives)),
                   KeyValue(key='compute_ms', value=f'{s.compute_ms:.3f}'),
                   KeyValue(key='catch_time', value=f'{s.catch_time:.4f}'),
                   KeyValue(key='cost', value=f'{s.cost:.3f}')]
    level = 1 if out.status == 'no_feasible_catch' else 0
    return diagnostic_array(out.time, f'catcher/{vehicle}', out.status, vehicle, level, values)


def prediction_msg(flight: BallFlight, stamp: float) -> Path:
    """About 50 poses of the predicted flight, the last one included."""
    path = Path()
    path.header.stamp = time_msg(stamp)
    path.header.frame_id = frames.WORLD
    step = max(1, len(flight.times) // 50)
    for i in list(range(0, len(flight.times), step)) + [len(flight.times) - 1]:
        pose = PoseStamped()
        pose.header.stamp = time_msg(float(flight.times[i]))
        pose.header.frame_id = frames.WORLD
        pose.pose.position = point(flight.positions[i])
        pose.pose.orientation.w = 1.0
        path.poses.append(pose)
    return path


def candidates_msg(result: SearchResult, max_paths: int, stamp: float) -> MarkerArray:
    """A DELETEALL, then one line strip per candidate path (at most ``max_paths``)."""
    msg = MarkerArray()
    clear = Marker(action=Marker.DELETEALL)
    clear.header.frame_id = frames.WORLD
    msg.markers.append(clear)
    for i, path in enumerate(candidate_paths(result, max_paths)):
        m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, id=i, ns=f'catcher/{path.kind}')
        m.header.stamp = time_msg(stamp)
        m.header.frame_id = frames.WORLD
        m.pose.orientation.w = 1.0
        m.scale.x = 0.02 if path.kind == 'chosen' else 0.005
        m.color.r, m.color.g, m.color.b, m.color.a = COLOURS[path.kind]
        m.points = [point(p) for p in path.positions]
        msg.markers.append(m)
    return msg
