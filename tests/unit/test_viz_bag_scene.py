"""`fma bag scene`: a recorded flight's 3D scene as an MCAP the `mcap` reader opens."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from fma_msgs_py.conversions import odometry_to_state
from fma_sim.bag.reader import read_messages
from fma_sim.cli.bag_scene import write_scene
from fma_sim.cli.errors import CliError
from fma_sim.viz.decode import decode
from fma_sim.viz.scene_builder import LAYERS

ROOT = Path(__file__).resolve().parents[2]
BAG = ROOT / 'bags' / 'takeoff_hover'


def test_scene_of_the_sample_bag_holds_every_channel_at_the_recorded_truth(tmp_path):
    out = tmp_path / 'scene.mcap'
    result = write_scene(BAG, out, ROOT / 'config/worlds/single.yaml', 30.0, progress=False)
    assert result['vehicles'] == ['cf1'] and result['frames'] > 150 and not result['rejected']
    truth = {ns: odometry_to_state(m).position
             for ns, m in read_messages(BAG, ['/cf1/truth/odom'])['/cf1/truth/odom']}
    stamps = np.array(sorted(truth))
    with out.open('rb') as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schema_of = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        assert set(LAYERS) <= set(schema_of)
        assert all(schema_of[t] == 'foxglove.SceneUpdate' for t in LAYERS)
        assert schema_of['/viz/transforms'] == 'foxglove.FrameTransforms'
        assert schema_of['/viz/cf1/status'] == 'fma.VehicleStatus'
        checked = 0
        for schema, channel, message in reader.iter_messages(topics=['/viz/transforms']):
            tfs = decode(channel.message_encoding, schema.name, schema.data, message.data)
            tf = tfs.get('transforms', [])
            if not tf:
                continue
            # the newest truth sample logged at or before the frame's log time
            k = np.searchsorted(stamps, message.log_time, side='right') - 1
            p = tf[0]['translation']
            assert [p.get('x', 0), p.get('y', 0), p.get('z', 0)] == pytest.approx(
                truth[stamps[k]], abs=1e-12)
            checked += 1
    assert checked > 150


def test_refuses_an_existing_file_and_a_world_without_the_bags_vehicle(tmp_path):
    out = tmp_path / 'scene.mcap'
    out.write_bytes(b'')
    with pytest.raises(CliError, match='exists'):
        write_scene(BAG, out, ROOT / 'config/worlds/single.yaml', 30.0, progress=False)
    worlds = tmp_path / 'worlds'
    worlds.mkdir()
    (tmp_path / 'vehicles').mkdir()
    (tmp_path / 'vehicles' / 'hummingbird.yaml').write_text(
        (ROOT / 'config/vehicles/hummingbird.yaml').read_text())
    other = worlds / 'other.yaml'
    other.write_text('vehicles:\n  - {name: cf7, model: hummingbird}\n')
    with pytest.raises(CliError, match=r"cf1 of the bag are not in .*other.yaml \(it has cf7\)"):
        write_scene(BAG, tmp_path / 'x.mcap', other, 30.0, progress=False)
    with pytest.raises(CliError, match='--rate-hz must be > 0'):
        write_scene(BAG, tmp_path / 'y.mcap', ROOT / 'config/worlds/single.yaml', 0.0)
    cli = subprocess.run([sys.executable, '-m', 'fma_sim.cli.main', 'bag', 'scene', str(BAG),
                          '-o', str(out)], capture_output=True, text=True, cwd=ROOT)
    assert cli.returncode == 2 and 'exists' in cli.stderr


def test_ball_estimates_do_not_make_a_ball_a_vehicle():
    from fma_sim.cli.bag_scene import _bodies
    kinds = {'/ball1/estimate/odom': ('estimate', 'ball1'), '/ball1/truth/odom': ('truth', 'ball1'),
             '/cf1/rotors': ('rotors', 'cf1'), '/cf1/truth/odom': ('truth', 'cf1'),
             '/mocap/ball1/point': ('mocap_point', 'ball1')}
    assert _bodies(kinds, ['cf1'], ['ball1']) == (['cf1'], ['ball1'])
