"""Scene building for the Foxglove view (fma_sim.viz): geometry, inputs, layers, MCAP."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped
from sensor_msgs.msg import JointState, Range
from visualization_msgs.msg import Marker, MarkerArray

from fma_msgs_py.config import load_world
from fma_msgs_py.conversions import state_to_odometry, time_msg, trajectory_to_msg
from fma_msgs_py.records import BodyState, Trajectory, TrajectoryPoint
from fma_sim.viz.channels import SceneChannels, open_mcap
from fma_sim.viz.decode import decode
from fma_sim.viz.geometry import ellipsoid, thin, toward
from fma_sim.viz.scene_builder import LAYERS, SceneBuilder, SceneSettings
from fma_sim.viz.scene_inputs import SceneInputs

WORLD = Path(__file__).resolve().parents[2] / 'config' / 'worlds' / 'single.yaml'


def _decoded(msg) -> dict:
    schema = type(msg).get_schema()
    return decode(schema.encoding, schema.name, schema.data, msg.encode())


def _state(p, q=(0.0, 0.0, 0.0, 1.0), t=1.0, cov=None) -> BodyState:
    pose_cov = np.zeros((6, 6)) if cov is None else cov
    return BodyState(stamp=t, position=np.array(p, float), quaternion=np.array(q, float),
                     velocity=np.zeros(3), angular_velocity=np.zeros(3), pose_covariance=pose_cov)


def _rotors(thrusts, t=1.0) -> JointState:
    msg = JointState()
    msg.header.stamp = time_msg(t)
    msg.name = [f'cf1/rotor{i + 1}' for i in range(len(thrusts))]
    msg.velocity = [0.0 if f == 0 else 400.0 for f in thrusts]
    msg.effort = [float(f) for f in thrusts]
    return msg


def _entity(frame, topic: str, entity_id: str) -> dict:
    entities = _decoded(frame.scenes[topic]).get('entities', [])
    found = [e for e in entities if e['id'] == entity_id]
    assert found, f'{entity_id} not in {topic}: {[e["id"] for e in entities]}'
    return found[0]


# --- geometry ------------------------------------------------------------------------------
def test_ellipsoid_axes_and_orientation_follow_the_covariance():
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])   # 90 deg about z
    cov = rot @ np.diag([4e-4, 1e-4, 9e-4]) @ rot.T
    size, q = ellipsoid(cov, sigma=3.0)
    from scipy.spatial.transform import Rotation
    axes = Rotation.from_quat(q).as_matrix()
    for k in range(3):     # each principal axis carries its own 2 * 3 sigma
        var = axes[:, k] @ cov @ axes[:, k]
        assert size[k] == pytest.approx(6.0 * math.sqrt(var), rel=1e-9)
    assert sorted(size) == pytest.approx([0.06, 0.12, 0.18])
    with pytest.raises(ValueError, match='finite 3x3'):
        ellipsoid(np.full((3, 3), np.nan))


def test_thin_and_toward():
    kept = thin(100, 5)
    assert len(kept) == 5 and kept[0] == 0 and kept[-1] == 99 and kept == sorted(set(kept))
    assert len(thin(100, 5)) == 5 and thin(3, 10) == [0, 1, 2] and thin(5, 0) == []
    assert toward((0, 0, 0), (3, 4, 0), 2.5) == pytest.approx([1.5, 2.0, 0.0])


# --- inputs --------------------------------------------------------------------------------
def test_bad_messages_are_counted_with_a_reason_not_raised():
    inputs = SceneInputs(['cf1'], [])
    odom = state_to_odometry(_state((0, 0, 1)), 'cf1')
    odom.pose.pose.position.x = float('nan')
    assert not inputs.ingest('truth', 'cf1', odom)
    rng = Range()
    rng.header.frame_id = 'anchor7'
    rng.range = 2.0
    assert not inputs.ingest('uwb_range', 'cf1', rng)
    assert not inputs.ingest('rotors', 'cf9', _rotors([1, 1, 1, 1]))
    assert inputs.rejected == {'truth:cf1': 1, 'uwb_range:cf1': 1, 'rotors:cf9': 1}
    assert 'uwb/anchor<id>' in inputs.last_error['uwb_range:cf1']
    assert 'cf9' in inputs.last_error['rotors:cf9']
    assert inputs.vehicles['cf1'].truth is None
    with pytest.raises(ValueError, match='unknown scene input kind'):
        inputs.ingest('sonar', 'cf1', odom)


def test_lost_propeller_from_rotor_data_and_from_the_failsafe_report():
    inputs = SceneInputs(['cf1'], [])
    inputs.ingest('rotors', 'cf1', _rotors([1.2, 0.0, 1.3, 1.1]))
    assert inputs.vehicles['cf1'].failed_propellers() == [2]
    inputs.ingest('rotors', 'cf1', _rotors([0.0, 0.0, 0.0, 0.0]))      # on the ground: none lost
    assert inputs.vehicles['cf1'].failed_propellers() == []
    status = DiagnosticStatus(level=bytes([2]), name='relaxed_hover', message='relaxed hover',
                              hardware_id='cf1')
    status.values = [KeyValue(key='mode', value='relaxed_hover'), KeyValue(key='failed', value='4')]
    inputs.ingest('failsafe', 'cf1', DiagnosticArray(status=[status]))
    v = inputs.vehicles['cf1']
    assert v.failed_propellers() == [4] and v.failsafe_level() == 2
    assert v.failsafe_text() == 'relaxed_hover'


# --- layers --------------------------------------------------------------------------------
def test_vehicle_body_is_at_the_truth_with_red_lost_propeller_and_failsafe_colour():
    world = load_world(WORLD)
    builder, inputs = SceneBuilder(world), SceneInputs(['cf1'], [])
    q = (0.0, 0.0, math.sin(math.pi / 8), math.cos(math.pi / 8))       # yaw 45 deg
    inputs.ingest('truth', 'cf1', state_to_odometry(_state((1.0, -2.0, 1.5), q), 'cf1'))
    inputs.ingest('rotors', 'cf1', _rotors([1.2, 1.2, 0.0, 1.2]))
    frame = builder.frame(inputs, 1.0)
    body = _entity(frame, '/viz/vehicles', 'cf1/body')
    centre = body['cubes'][2]['pose']['position']
    assert [centre['x'], centre['y'], centre['z']] == pytest.approx([1.0, -2.0, 1.5])
    props = body['cylinders'][:4]
    reds = [i + 1 for i, c in enumerate(props) if c['color']['r'] > 0.9 and c['color'].get('g', 0) < 0.1]
    assert reds == [3]
    arm = world.vehicles[0].model.arm_length          # propeller 1 at +x body = 45 deg in the world
    p1 = props[0]['pose']['position']
    assert [p1['x'], p1['y']] == pytest.approx([1.0 + arm / math.sqrt(2), -2.0 + arm / math.sqrt(2)])
    assert 'lost propeller 3' in body['texts'][0]['text']
    assert body['cubes'][0]['color']['b'] == pytest.approx(0.85)    # normal flight: blue
    status = DiagnosticStatus(level=bytes([1]), name='blind_hover/cf1', message='blind_hover',
                              hardware_id='cf1')
    inputs.ingest('failsafe', 'cf1', DiagnosticArray(status=[status]))
    body = _entity(builder.frame(inputs, 1.1), '/viz/vehicles', 'cf1/body')
    assert body['cubes'][0]['color']['r'] == pytest.approx(1.0)     # failsafe active: orange
    assert 'blind_hover' in body['texts'][0]['text']
    tf = _decoded(frame.transforms)['transforms'][0]
    assert tf['child_frame_id'] == 'cf1/base_link' and tf['translation']['y'] == -2.0


def test_estimate_ellipsoid_trajectory_candidates_anchors_ranges_events():
    builder, inputs = SceneBuilder(load_world(WORLD), SceneSettings(max_candidates=3)), \
        SceneInputs(['cf1'], [])
    cov = np.zeros((6, 6))
    cov[:3, :3] = np.diag([1e-4, 1e-4, 4e-4])
    inputs.ingest('truth', 'cf1', state_to_odometry(_state((0.0, 0.0, 1.0)), 'cf1'))
    inputs.ingest('estimate', 'cf1', state_to_odometry(_state((0.0, 0.01, 1.0), cov=cov), 'cf1'))
    traj = Trajectory(start=1.0, points=tuple(TrajectoryPoint(time=0.1 * k, position=(0.1 * k, 0, 1))
                                              for k in range(10)))
    inputs.ingest('trajectory', 'cf1', trajectory_to_msg(traj, 'cf1'))
    cands = MarkerArray()
    cands.markers = [Marker(action=Marker.DELETEALL)]
    for k in range(10):
        m = Marker(type=Marker.LINE_STRIP, action=Marker.ADD, id=k)
        m.points = [Point(x=0.0, y=0.0, z=1.0), Point(x=float(k), y=1.0, z=1.0)]
        cands.markers.append(m)
    inputs.ingest('candidates', 'cf1', cands)
    anchors = MarkerArray()
    anchors.markers = [Marker(ns='uwb_anchors', id=3, type=Marker.CUBE)]
    anchors.markers[0].pose.position = Point(x=4.0, y=0.0, z=1.0)
    inputs.ingest('anchors', '', anchors)
    rng = Range()
    rng.header.stamp, rng.header.frame_id, rng.range = time_msg(0.95), 'uwb/anchor3', 3.5
    inputs.ingest('uwb_range', 'cf1', rng)
    ev = DiagnosticStatus(level=bytes([1]), name='mocap/outage', message='mocap outage = true')
    inputs.ingest('events', '', DiagnosticArray(header=PoseStamped().header, status=[ev]))
    frame = builder.frame(inputs, 1.0)
    est = _entity(frame, '/viz/estimates', 'cf1/estimate')
    ell = est['spheres'][0]['size']
    assert sorted([ell['x'], ell['y'], ell['z']]) == pytest.approx([0.06, 0.06, 0.12])
    assert frame.status['/viz/cf1/status']['estimate_error_m'] == pytest.approx(0.01)
    line = _entity(frame, '/viz/plans', 'cf1/trajectory')['lines'][0]
    assert len(line['points']) == 10
    cand = _entity(frame, '/viz/plans', 'cf1/candidates')
    assert len(cand['lines']) == 3 and '3 of 10 candidates' in cand['texts'][0]['text']
    ranges = _entity(frame, '/viz/uwb', 'cf1/uwb_ranges')['lines'][0]['points']
    assert ranges[1]['x'] == pytest.approx(0.5)          # 3.5 m from the anchor at x = 4
    assert len(frame.logs) == 1 and not inputs.new_events
    assert not _decoded(builder.frame(inputs, 2.0).scenes["/viz/uwb"]).get("entities", [])[1:]
    assert "/viz/balls" not in builder.frame(inputs, 2.1).scenes      # still empty: not resent


def test_scene_mcap_opens_with_the_mcap_reader_and_holds_every_channel(tmp_path):
    from mcap.reader import make_reader

    world = load_world(WORLD)
    builder, inputs = SceneBuilder(world), SceneInputs(['cf1'], [])
    channels = SceneChannels(['cf1'])
    path = tmp_path / 'scene.mcap'
    with open_mcap(channels, path):
        channels.log_arena(builder.arena(0.0), 0.0)
        ev = DiagnosticStatus(level=bytes([0]), name='mission/takeoff', message='take-off')
        inputs.ingest('events', '', DiagnosticArray(status=[ev]))
        for k in range(5):
            inputs.ingest('truth', 'cf1', state_to_odometry(_state((0, 0, 0.1 * k), t=0.1 * k), 'cf1'))
            channels.log(builder.frame(inputs, 0.1 * k))
    with path.open('rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        topics = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert set(topics) == set(channels.topics())
        assert topics['/viz/vehicles'] == 'foxglove.SceneUpdate'
        assert topics['/viz/transforms'] == 'foxglove.FrameTransforms'
        z, log_times = [], []
        for schema, channel, message in reader.iter_messages(topics=['/viz/transforms']):
            tf = decode(channel.message_encoding, schema.name, schema.data, message.data)
            z.append(tf['transforms'][0]['translation'].get('z', 0.0))
            log_times.append(message.log_time)
    assert z == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    assert log_times == [round(0.1 * k * 1e9) for k in range(5)]     # sim time, like the bag
    assert set(LAYERS) <= set(topics)


def test_fast_rotation_helpers_match_scipy():
    from scipy.spatial.transform import Rotation

    from fma_msgs_py.quaternion import matrix_from_xyzw, xyzw_from_matrix

    from fma_sim.viz.geometry import compose
    for r in Rotation.random(50, random_state=3):
        q = r.as_quat()
        assert matrix_from_xyzw(q) == pytest.approx(r.as_matrix(), abs=1e-12)
        q2 = xyzw_from_matrix(r.as_matrix())
        assert abs(abs(q2 @ q) - 1.0) < 1e-12
        p, qc = compose((1, 2, 3), q, (0.1, 0.2, 0.3), (0, 0, 0.7071067811865476, 0.7071067811865476))
        assert p == pytest.approx(np.array([1, 2, 3]) + r.apply([0.1, 0.2, 0.3]))
        ref = (r * Rotation.from_euler('z', 90, degrees=True)).as_quat()
        assert abs(abs(qc @ ref) - 1.0) < 1e-12


def test_layout_file_shows_the_scene_topics_and_plots_existing_status_fields():
    import json
    import re

    from fma_sim.viz.scene_builder import STATUS_SCHEMA, TRANSFORMS
    layout = json.loads((WORLD.parents[1] / 'foxglove' / 'fma_layout.json').read_text())
    panels = layout['configById']
    assert set(panels['3D!arena']['topics']) == set(LAYERS) | {TRANSFORMS}
    fields = set(STATUS_SCHEMA['properties'])
    plotted = [p['value'] for k, c in panels.items() if k.startswith(('Plot', 'StateTrans'))
               for p in c['paths']]
    assert plotted
    for path in plotted:
        m = re.match(r'^/viz/cf1/status\.([a-z_]+)', path)
        assert m and m.group(1) in fields, path

    def leaves(node):
        return [node] if isinstance(node, str) else leaves(node['first']) + leaves(node['second'])
    assert sorted(leaves(layout['layout'])) == sorted(panels)


def test_every_vehicle_of_a_fleet_is_drawn_at_its_truth():
    world = load_world(WORLD.parent / 'fleet4.yaml')
    builder, inputs = SceneBuilder(world), SceneInputs(world.vehicle_names, [])
    for k, name in enumerate(world.vehicle_names):
        inputs.ingest('truth', name, state_to_odometry(_state((k, -k, 1.0 + k)), name))
    frame = builder.frame(inputs, 1.0)
    for k, name in enumerate(world.vehicle_names):
        body = _entity(frame, '/viz/vehicles', f'{name}/body')
        centre = body['cubes'][2]['pose']['position']          # zero fields are left out
        assert [centre.get(a, 0.0) for a in 'xyz'] == pytest.approx([k, -k, 1.0 + k])
