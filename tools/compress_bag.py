"""Copy a rosbag2 MCAP directory with zstd-compressed chunks (the same messages, stamps, schemas,
channels and metadata.yaml), e.g. to keep a sample bag under bags/ small.

MCAP readers (ros2 bag, rosbags, Foxglove, the mcap library, fma) decompress chunks themselves.

    python tools/compress_bag.py out/scenarios/fleet_faults-... bags/fleet_faults
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

from mcap.reader import make_reader
from mcap.writer import CompressionType, Writer


def compress_file(src: Path, dst: Path) -> int:
    """Rewrite one MCAP file; returns the number of messages copied."""
    count = 0
    with src.open('rb') as inp, dst.open('xb') as out:
        reader = make_reader(inp)
        summary = reader.get_summary()
        header = reader.get_header()
        writer = Writer(out, compression=CompressionType.ZSTD, chunk_size=1 << 20)
        writer.start(profile=header.profile, library=header.library)
        schemas = {sid: writer.register_schema(s.name, s.encoding, s.data)
                   for sid, s in summary.schemas.items()}
        channels = {cid: writer.register_channel(c.topic, c.message_encoding,
                                                 schemas.get(c.schema_id, 0), c.metadata)
                    for cid, c in summary.channels.items()}
        for _, channel, message in reader.iter_messages(log_time_order=False):
            writer.add_message(channels[channel.id], message.log_time, message.data,
                               message.publish_time, message.sequence)
            count += 1
        for meta in reader.iter_metadata():
            writer.add_metadata(meta.name, meta.metadata)
        writer.finish()
    return count


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('source', type=Path, help='bag directory (metadata.yaml + .mcap files)')
    ap.add_argument('output', type=Path, help='new bag directory (must not exist)')
    args = ap.parse_args()
    files = sorted(args.source.glob('*.mcap'))
    if not (args.source / 'metadata.yaml').is_file() or not files:
        print(f'error: {args.source} is not a rosbag2 MCAP directory', file=sys.stderr)
        return 2
    if args.output.exists():
        print(f'error: {args.output} exists already', file=sys.stderr)
        return 2
    args.output.mkdir(parents=True)
    metadata = (args.source / 'metadata.yaml').read_text()
    for f in files:
        name = f.name.replace(args.source.name, args.output.name, 1)
        n = compress_file(f, args.output / name)
        metadata = metadata.replace(f.name, name)
        print(f'{f} -> {args.output / name}: {n} messages, '
              f'{f.stat().st_size / 1e6:.1f} -> {(args.output / name).stat().st_size / 1e6:.1f} MB')
    (args.output / 'metadata.yaml').write_text(metadata)
    for extra in args.source.iterdir():
        if extra.suffix not in ('.mcap',) and extra.name != 'metadata.yaml' and extra.is_file():
            shutil.copy2(extra, args.output / extra.name)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
