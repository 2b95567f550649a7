"""Checking and recovering MCAP files: truncated (recorder killed), corrupt, or without summary.

:func:`scan_file` reads an MCAP file record by record from the start (no index needed), keeps
every complete record and stops at the first one that is cut off or damaged, saying where.
A file that ends without its footer is what a recorder killed with SIGKILL leaves; the
schemas and channels are at the start of the data, so every complete chunk is recovered.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import struct
import zlib

MAGIC = b'\x89MCAP0\r\n'


@dataclass
class ChannelScan:
    topic: str
    msgtype: str
    qos_yaml: str
    count: int = 0


@dataclass
class FileScan:
    """What a sequential scan of one MCAP file found."""

    path: Path
    size: int
    channels: dict[int, ChannelScan] = field(default_factory=dict)
    messages: int = 0
    start_ns: int | None = None
    end_ns: int | None = None
    complete: bool = False            # footer and closing magic present
    damaged_chunks: int = 0           # chunks skipped: cut, undecodable or failing their CRC
    problem: str = ''                 # why the scan stopped early ('' = read to the end)

    @property
    def status(self) -> str:
        if self.complete:
            return 'complete'
        return f'incomplete: {self.problem}' if self.problem else 'incomplete'


def check_magic(path: Path) -> None:
    """Raise ValueError naming the file when it is not an MCAP file at all."""
    with path.open('rb') as f:
        head = f.read(8)
    if head != MAGIC:
        raise ValueError(f'{path}: not an MCAP file (starts with {head[:8]!r}, '
                         f'expected {MAGIC!r})')


def has_footer(path: Path) -> bool:
    """True when the file ends with the closing magic (the writer finished it)."""
    size = path.stat().st_size
    if size < 2 * len(MAGIC):
        return False
    with path.open('rb') as f:
        f.seek(size - len(MAGIC))
        return f.read() == MAGIC


class _Cut(Exception):
    """The data ends inside a record."""


class _Buf:
    def __init__(self, data: bytes | memoryview, pos: int = 0) -> None:
        self.data, self.pos = memoryview(data), pos

    def take(self, n: int) -> memoryview:
        if self.pos + n > len(self.data):
            raise _Cut()
        out = self.data[self.pos:self.pos + n]
        self.pos += n
        return out

    def u16(self) -> int:
        return struct.unpack('<H', self.take(2))[0]

    def u32(self) -> int:
        return struct.unpack('<I', self.take(4))[0]

    def u64(self) -> int:
        return struct.unpack('<Q', self.take(8))[0]

    def string(self) -> str:
        return bytes(self.take(self.u32())).decode('utf-8', errors='replace')


def _schema(b: _Buf) -> tuple[int, str]:
    sid, name = b.u16(), b.string()
    return sid, name


def _channel(b: _Buf) -> tuple[int, int, str, dict[str, str]]:
    cid, sid, topic = b.u16(), b.u16(), b.string()
    b.string()                                           # message encoding
    meta_end = b.u32() + b.pos
    meta = {}
    while b.pos < meta_end:
        key = b.string()
        meta[key] = b.string()
    return cid, sid, topic, meta


def _decompress(compression: str, data: bytes, size: int) -> bytes:
    if compression == '':
        return data
    if compression == 'zstd':
        import zstandard
        return zstandard.ZstdDecompressor().decompress(data, max_output_size=size)
    if compression == 'lz4':
        import lz4.frame
        return lz4.frame.decompress(data)
    raise ValueError(f'unsupported chunk compression {compression!r}')


def _records(data: bytes, scan: FileScan, base: int = 0,
             in_chunk: bool = False) -> Iterator[tuple[int, memoryview]]:
    """``(opcode, body)`` of every complete record; a cut chunk is opened as far as it goes."""
    b = _Buf(data, 0 if in_chunk else len(MAGIC))
    while b.pos < len(b.data):
        start, opcode = b.pos, None
        try:
            opcode, length = b.take(1)[0], b.u64()
            body = b.take(length)
        except _Cut:
            if opcode == 0x06 and not in_chunk:          # a chunk cut short: salvage it
                yield from _cut_chunk(b.data[start + 9:], scan, base + start)
            scan.problem = scan.problem or (f'file ends inside a record at byte {base + start} '
                                            f'(of {scan.size}): truncated')
            return
        if opcode == 0x06 and not in_chunk:
            yield from _chunk(body, scan, base + start)
            continue
        yield opcode, body
        if opcode == 0x02 and not in_chunk:              # footer: the closing magic follows
            scan.complete = bytes(b.data[b.pos:]) == MAGIC
            if not scan.complete:
                scan.problem = f'{len(b.data) - b.pos} bytes after the footer (expected the magic)'
            return


def _chunk_header(c: _Buf) -> tuple[int, int, str, int]:
    c.u64(), c.u64()                                     # message start/end time
    size, crc, compression = c.u64(), c.u32(), c.string()
    length = c.u64()
    return size, crc, compression, length


def _chunk(body: memoryview, scan: FileScan, offset: int) -> Iterator[tuple[int, memoryview]]:
    c = _Buf(body)
    try:
        size, crc, compression, length = _chunk_header(c)
        raw = _decompress(compression, bytes(c.take(length)), size)
    except (_Cut, ValueError, ImportError) as exc:
        scan.problem = scan.problem or f'damaged chunk at byte {offset}: {exc or "cut"}'
        scan.damaged_chunks += 1
        return
    if crc and zlib.crc32(raw) != crc:
        scan.problem = scan.problem or f'chunk at byte {offset} fails its CRC check (corrupt)'
        scan.damaged_chunks += 1
        return
    yield from _records(raw, scan, offset, in_chunk=True)


def _cut_chunk(part: memoryview, scan: FileScan, offset: int) -> Iterator[tuple[int, memoryview]]:
    c = _Buf(part)
    try:
        _, _, compression, _ = _chunk_header(c)
    except _Cut:
        return
    if compression:                                      # a compressed fragment is useless
        return
    yield from _records(part[c.pos:], scan, offset, in_chunk=True)


def scan_file(path: str | Path, messages: bool = False) -> Iterator[tuple[str, int, bytes]] | FileScan:
    """Scan ``path``; returns its :class:`FileScan` (or, with ``messages``, an iterator).

    Raises ValueError when the file is not MCAP at all.
    """
    path = Path(path)
    check_magic(path)
    scan = FileScan(path, path.stat().st_size)
    if messages:
        return _iter_messages(path, scan)
    for _ in _iter_messages(path, scan):
        pass
    return scan


def _iter_messages(path: Path, scan: FileScan) -> Iterator[tuple[str, int, bytes]]:
    schemas: dict[int, str] = {}
    data = path.read_bytes()
    for opcode, body in _records(data, scan):
        b = _Buf(body)
        try:
            if opcode == 0x03:
                sid, name = _schema(b)
                schemas[sid] = name
            elif opcode == 0x04:
                cid, sid, topic, meta = _channel(b)
                if cid not in scan.channels:
                    scan.channels[cid] = ChannelScan(topic, schemas.get(sid, ''),
                                                     meta.get('offered_qos_profiles', ''))
            elif opcode == 0x05:
                cid, _, t, _ = b.u16(), b.u32(), b.u64(), b.u64()
                channel = scan.channels.get(cid)
                if channel is None:
                    continue
                payload = bytes(body[b.pos:])
        except _Cut:
            scan.problem = scan.problem or f'damaged record (opcode {opcode:#x})'
            continue
        if opcode != 0x05 or channel is None:
            continue
        channel.count += 1
        scan.messages += 1
        scan.start_ns = t if scan.start_ns is None else min(scan.start_ns, t)
        scan.end_ns = t if scan.end_ns is None else max(scan.end_ns, t)
        yield channel.topic, t, payload
