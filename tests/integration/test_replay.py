"""`fma replay` over DDS: the sample bags, bags written by rosbags / mcap-ros2 (as ros2 bag
record would), and a recorded flight replayed into a live estimator on bag time."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py import topics
from fma_msgs_py.conversions import seconds
from fma_sim.bag import bag_info, read_messages
from fma_sim.graph import NodeGraph
from probe import Probe

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'unit'))
from test_bag_interop import mcap_ros2_file, rosbags_bag  # noqa: E402  (bag writers of the unit tests)

pytestmark = [pytest.mark.integration, pytest.mark.timeout(180)]
FMA = str(Path(sys.executable).parent / 'fma')
ROOT = Path(__file__).resolve().parents[2]
SAMPLES = [ROOT / 'bags' / 'takeoff_hover', ROOT / 'bags' / 'hover_mocap_dropout']


def spec_for(topic: str) -> topics.TopicSpec:
    for spec in topics.ALL_TOPICS:
        pattern = '^' + spec.pattern.replace('{vehicle}', '[^/]+').replace('{body}', '[^/]+') + '$'
        if re.match(pattern, topic):
            return spec
    raise KeyError(topic)


def deep_qos(kind: topics.QosKind):
    """The topic's QoS with a deep queue: the test counts, it does not only want the newest."""
    q = topics.qos_profile(kind)
    q.depth = 1000
    return q


def replay(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    r = subprocess.run([FMA, 'replay', *args], capture_output=True, text=True, timeout=timeout,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stdout + r.stderr
    return r


@pytest.mark.parametrize('bag', SAMPLES, ids=lambda p: p.name)
def test_sample_bags_replay_with_their_counts(bag):
    info = bag_info(bag)
    probe = Probe('replay_probe')
    try:
        recorded = {}
        for name in info.topics:
            spec = spec_for(name)
            recorded[name] = probe.node.create_subscription(
                topics.message_class(spec.msg_type), name,
                lambda m, n=name: probe.records.setdefault(n, []).append((0.0, m)),
                deep_qos(spec.qos))
        out = replay(str(bag), '--rate', '2', '--wait-for-subscribers', '20')
        assert f'replay done: {info.message_count} messages' in out.stdout
        probe.wait_for(lambda: all(len(probe.records.get(n, [])) >= t.count * 0.97
                                   for n, t in info.topics.items()), 10, 'every topic')
        for name, t in info.topics.items():
            got = len(probe.records.get(name, []))
            if spec_for(name).qos in (topics.QosKind.SENSOR,):    # best effort may drop a few
                assert t.count * 0.97 <= got <= t.count, name
            else:
                assert got == t.count, name
    finally:
        probe.close()


@pytest.mark.parametrize('writer', ['rosbags', 'mcap_ros2'])
def test_bags_written_by_other_libraries_replay(tmp_path, writer):
    if writer == 'rosbags':
        rosbags_bag(tmp_path / 'bag', n=40)
    else:
        (tmp_path / 'bag').mkdir()
        mcap_ros2_file(tmp_path / 'bag' / 'other.mcap', n=40)
    probe = Probe('interop_probe')
    try:
        got = []
        from geometry_msgs.msg import PoseStamped
        probe.node.create_subscription(PoseStamped, '/mocap/cf1/pose', got.append,
                                       topics.qos_profile(topics.QosKind.RELIABLE))
        replay(str(tmp_path / 'bag'), '--wait-for-subscribers', '20')
        probe.wait_for(lambda: len(got) == 40, 10, 'all 40 poses')
        assert [m.pose.position.x for m in got] == [float(i) for i in range(40)]
    finally:
        probe.close()


def test_recorded_flight_replayed_into_the_estimator_reproduces_its_estimate(repo_root):
    bag = ROOT / 'bags' / 'hover_mocap_dropout'
    recorded = read_messages(bag, ['/cf1/estimate/odom'])['/cf1/estimate/odom']
    ref = {round(seconds(m.header.stamp), 4): m.pose.pose.position for _, m in recorded}
    with NodeGraph(['mocap_estimator'], workdir=repo_root):
        probe = Probe('estimate_probe')
        try:
            est = probe.record(topics.ESTIMATE_ODOM, vehicle='cf1')
            replay(str(bag), '--clock', '--topics', '/mocap/cf1/pose',
                   '--wait-for-subscribers', '20')
            probe.wait_for(lambda: len(probe.messages(est)) > 0.9 * len(recorded), 10,
                           'estimates')
            diffs = []
            for m in probe.messages(est):
                p = ref.get(round(seconds(m.header.stamp), 4))
                if p is not None:
                    q = m.pose.pose.position
                    diffs.append(np.linalg.norm([q.x - p.x, q.y - p.y, q.z - p.z]))
            assert len(diffs) > 0.9 * len(recorded)
            assert float(np.max(diffs)) < 1e-3       # the same estimate, to a millimetre
        finally:
            probe.close()
