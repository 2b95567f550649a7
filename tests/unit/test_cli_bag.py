"""fma bag info / export, and the argument checks of fma record / replay (no ROS needed)."""
from __future__ import annotations

import csv
from pathlib import Path

import pytest

from fma_sim.bag import bag_info
from fma_sim.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
HOVER = ROOT / 'bags' / 'takeoff_hover'
DROPOUT = ROOT / 'bags' / 'hover_mocap_dropout'


def test_info_prints_what_ros2_bag_info_does(capsys):
    assert main(['bag', 'info', str(DROPOUT)]) == 0
    out = capsys.readouterr().out
    info = bag_info(DROPOUT)
    assert f'Messages:          {info.message_count}' in out
    assert 'Storage id:        mcap (rosbag2 version 9)' in out
    for name, t in info.topics.items():
        assert any(line.split()[:1] == [name] and str(t.count) in line and t.msgtype in line
                   for line in out.splitlines()), name
    assert 'QoS best_effort/volatile' in out and 'reliable/transient_local' in out
    assert 'WARNING' not in out


def test_export_writes_one_csv_per_standard_topic_and_a_png(tmp_path, capsys):
    assert main(['bag', 'export', str(DROPOUT), '--csv', '--png', '-o', str(tmp_path)]) == 0
    info = bag_info(DROPOUT)
    with (tmp_path / 'mocap__cf1__pose.csv').open() as f:
        rows = list(csv.reader(f))
    assert rows[0][:5] == ['log_t', 't', 'x', 'y', 'z']
    assert len(rows) - 1 == info.topics['/mocap/cf1/pose'].count
    with (tmp_path / 'cf1__cmd.csv').open() as f:
        cmd = list(csv.DictReader(f))
    assert len(cmd) == info.topics['/cf1/cmd'].count and {'c', 'armed', 'mocap_lost'} <= set(cmd[0])
    with (tmp_path / 'fma__events.csv').open() as f:
        names = [r['name'] for r in csv.DictReader(f)]
    assert 'inject/mocap_dropout' in names or 'scenario/mocap_dropout' in names
    png = tmp_path / 'cf1.png'
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b'\x89PNG'
    assert main(['bag', 'export', str(HOVER)]) == 2
    assert 'say what to export' in capsys.readouterr().err


@pytest.mark.parametrize('argv, text', [
    (['replay', '/no/such/bag'], 'no such bag'),
    (['replay', str(HOVER), '--topics', '/nope'], 'not in the bag: /nope'),
    (['replay', str(HOVER), '--rate', '0'], 'rate must be > 0'),
    (['replay', str(HOVER), '--remap', 'a=b'], 'expected /old/topic:=/new/topic'),
    (['record', '-o', str(HOVER)], 'exists already'),
    (['record', '-o', '/tmp/fma_never', '--all', '/a'], 'either TOPIC names or --all'),
    (['record', '-o', '/tmp/fma_never', '--exclude', '('], 'invalid regular expression'),
    (['record', '-o', '/tmp/fma_never', 'no_slash'], 'topic names start with /'),
])
def test_bad_arguments_are_refused_before_any_node_starts(argv, text, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and 'Traceback' not in err
