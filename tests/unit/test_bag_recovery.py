"""Unfinished and damaged bags: recovery by scanning, what was lost, clear errors; splitting."""
from __future__ import annotations

import shutil

import pytest

from fma_sim.bag import BagWriter, QosSpec, bag_info, read_messages
from fma_sim.bag.reader import BagError
from fma_sim.bag.source import BagSource
from fma_sim.cli.main import main
from test_bag_roundtrip import POSE, pose_cdr


def write_poses(bag: BagWriter, n: int, start: int = 0) -> None:
    for i in range(start, start + n):
        bag.write('/p', 1_000_000_000 + i * 5_000_000, pose_cdr(1 + i * 0.005, float(i)))


def killed_bag(tmp_path, flushed: int = 3000, unflushed: int = 200):
    """A bag as a recorder killed after a checkpoint leaves it (copied before close)."""
    bag = BagWriter(tmp_path / 'live')
    bag.add_topic('/p', POSE, [QosSpec(reliability=2)])
    write_poses(bag, flushed)
    bag.flush()                               # data on disk + checkpoint metadata.yaml
    write_poses(bag, unflushed, flushed)      # still in the open chunk when "killed"
    shutil.copytree(tmp_path / 'live', tmp_path / 'killed')
    bag.close()
    return tmp_path / 'killed'


def test_flushes_rewrite_the_checkpoint_for_a_new_topic_or_after_a_second(tmp_path, monkeypatch):
    from fma_sim.bag import writer
    clock = [100.0]
    monkeypatch.setattr(writer.time, 'monotonic', lambda: clock[0])
    bag = BagWriter(tmp_path / 'b')
    bag.add_topic('/p', POSE, [QosSpec()])
    write_poses(bag, 10)
    bag.flush()

    def checkpoint_count() -> int:
        return BagSource(tmp_path / 'b').recovery.checkpoint_count

    assert checkpoint_count() == 10
    write_poses(bag, 10, 10)
    clock[0] += 0.5
    bag.flush()                                  # chunk flushed, checkpoint kept (0.5 s old)
    assert checkpoint_count() == 10
    bag.add_topic('/q', POSE, [QosSpec()])
    bag.flush()                                  # a new topic: at once
    assert checkpoint_count() == 20
    write_poses(bag, 5, 20)
    clock[0] += writer.CHECKPOINT_PERIOD_S
    bag.flush()                                  # a second later
    assert checkpoint_count() == 25
    assert (tmp_path / 'b' / 'metadata.yaml').read_text().startswith('{')   # JSON: YAML too
    bag.close()
    assert (tmp_path / 'b' / 'metadata.yaml').read_text().startswith(
        'rosbag2_bagfile_information:\n')                                    # as ros2 bag writes
    assert bag_info(tmp_path / 'b').message_count == 25


def test_a_killed_recorder_leaves_a_bag_that_info_recovers(tmp_path, capsys):
    path = killed_bag(tmp_path)
    info = bag_info(path)
    assert info.recovery is not None
    assert info.message_count == 3000 == info.recovery.recovered
    assert info.recovery.checkpoint_count == 3000 and info.recovery.lost == 0
    assert info.topics['/p'].offered_qos[0]['reliability'] == 'best_effort'
    xs = [m.pose.position.x for _, m in read_messages(path)['/p']]
    assert xs == [float(i) for i in range(3000)]
    assert main(['bag', 'info', str(path)]) == 0
    out = capsys.readouterr().out
    assert 'unfinished bag: recovered 3000 messages' in out and '0 of those lost' in out


def test_truncated_file_is_read_up_to_the_cut_and_the_loss_is_counted(tmp_path, capsys):
    path = killed_bag(tmp_path)
    mcap = path / 'live.mcap'        # the copy keeps the recorder's file name
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3])        # disk lost the end of the file
    info = bag_info(path)
    assert 0 < info.message_count < 3000
    assert info.recovery.lost == 3000 - info.message_count
    assert 'truncated' in info.recovery.describe()
    xs = [m.pose.position.x for _, m in read_messages(path)['/p']]
    assert xs == [float(i) for i in range(len(xs))]        # a clean prefix
    assert main(['bag', 'info', str(path)]) == 0
    assert f'{3000 - info.message_count} of those lost' in capsys.readouterr().out


def test_corrupt_chunk_is_a_clear_error_naming_the_file(tmp_path, capsys):
    bag = BagWriter(tmp_path / 'b')
    bag.add_topic('/p', POSE)
    write_poses(bag, 3000)
    bag.close()
    mcap = tmp_path / 'b' / 'b.mcap'
    data = bytearray(mcap.read_bytes())
    data[len(data) // 3: len(data) // 3 + 64] = b'\x00' * 64
    mcap.write_bytes(bytes(data))
    with pytest.raises(BagError, match=r'b\.mcap: .*(CRC|damaged)'):
        BagSource(tmp_path / 'b', verify=True)
    assert main(['bag', 'info', str(tmp_path / 'b')]) == 2
    err = capsys.readouterr().err
    assert 'b.mcap' in err and 'Traceback' not in err


def test_not_a_bag_and_missing_files_are_named(tmp_path, capsys):
    (tmp_path / 'junk').mkdir()
    (tmp_path / 'junk' / 'junk.mcap').write_bytes(b'not an mcap file at all')
    with pytest.raises(BagError, match=r'junk\.mcap: not an MCAP file'):
        bag_info(tmp_path / 'junk')
    bag = BagWriter(tmp_path / 'b')
    bag.add_topic('/p', POSE)
    write_poses(bag, 10)
    bag.close()
    (tmp_path / 'b' / 'b.mcap').unlink()
    with pytest.raises(BagError, match=r'missing: b\.mcap'):
        bag_info(tmp_path / 'b')
    (tmp_path / 'y').mkdir()
    (tmp_path / 'y' / 'metadata.yaml').write_text('rosbag2_bagfile_information: [oops')
    assert main(['bag', 'info', str(tmp_path / 'y')]) == 2
    assert 'unreadable metadata' in capsys.readouterr().err


def test_split_by_size_and_duration(tmp_path):
    bag = BagWriter(tmp_path / 'big', max_bytes=300_000)
    bag.add_topic('/p', POSE)
    write_poses(bag, 6000)
    bag.close()
    info = bag_info(tmp_path / 'big', verify=True)
    assert len(info.files) >= 3 and info.message_count == 6000
    assert [f.name for f in info.files][:2] == ['big.mcap', 'big_1.mcap']
    xs = [m.pose.position.x for _, m in read_messages(tmp_path / 'big')['/p']]
    assert xs == [float(i) for i in range(6000)]
    timed = BagWriter(tmp_path / 'timed', max_duration_ns=10_000_000_000)
    timed.add_topic('/p', POSE)
    write_poses(timed, 6000)                 # 30 s of log time
    timed.close()
    assert len(bag_info(tmp_path / 'timed').files) == 3
