"""Raw access to a bag directory, intact or not: topics, QoS and ``(topic, log_ns, cdr)``.

An intact bag (``metadata.yaml`` final, every file finished) is read through rosbags'
indexed reader. Otherwise (no ``metadata.yaml``, a checkpoint marked ``fma.incomplete``, or a
file without its footer) the MCAP files are scanned from the start and :attr:`BagSource.recovery`
says what was recovered and what was lost. Anything that cannot be read raises
:class:`BagError` naming the file and the problem.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator

import yaml
from rosbags.rosbag2 import Reader

from fma_sim.bag.metadata import INCOMPLETE
from fma_sim.bag.recovery import FileScan, check_magic, has_footer, scan_file


class BagError(ValueError):
    """A bag that cannot be read; the message names the path and the problem."""


@dataclass
class SourceTopic:
    name: str
    msgtype: str
    offered_qos: list[dict] = field(default_factory=list)   # v9 dicts (reliability: ...)
    count: int = 0


@dataclass
class Recovery:
    """How an unfinished bag was read."""

    files: list[FileScan]
    checkpoint_count: int | None       # messages the recorder's last checkpoint listed
    checkpoint_end_ns: int | None

    @property
    def recovered(self) -> int:
        return sum(f.messages for f in self.files)

    @property
    def lost(self) -> int:
        """Messages the checkpoint had counted that are not in the files (0 if unknown)."""
        return max(0, (self.checkpoint_count or 0) - self.recovered)

    def describe(self) -> str:
        text = (f'recovered {self.recovered} messages from {len(self.files)} unfinished '
                f'file(s) ({"; ".join(f"{f.path.name}: {f.status}" for f in self.files)})')
        if self.checkpoint_count is None:
            return text + '; no checkpoint metadata: the number lost is unknown'
        text += (f'; the last checkpoint counted {self.checkpoint_count}: '
                 f'{self.lost} of those lost')
        return text + ', plus whatever arrived after that checkpoint (about a second of recording at most)'


def _one_line(exc: Exception) -> str:
    """A YAML/decoding error as one line: where and what (no parser dump)."""
    mark = getattr(exc, 'problem_mark', None)
    problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
    if mark is not None:
        return f'line {mark.line + 1}, column {mark.column + 1}: {problem}'
    return problem


def read_metadata(path: Path) -> dict[str, Any] | None:
    """The ``rosbag2_bagfile_information`` section, None when there is no metadata.yaml."""
    meta = path / 'metadata.yaml'
    if not meta.is_file():
        return None
    try:
        data = yaml.safe_load(meta.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise BagError(f'{meta}: unreadable metadata: {_one_line(exc)}') from None
    info = data.get('rosbag2_bagfile_information') if isinstance(data, dict) else None
    if not isinstance(info, dict):
        raise BagError(f'{meta}: no rosbag2_bagfile_information section')
    return info


def _qos_list(value: Any) -> list[dict]:
    if isinstance(value, str):                       # version <= 8 and MCAP channel metadata
        value = yaml.safe_load(value) or []
    return list(value or [])


class BagSource:
    """A bag directory opened for raw reading (see module doc)."""

    def __init__(self, path: str | Path, verify: bool = False) -> None:
        """``verify``: scan every file of a finished bag too (CRCs, counts vs metadata)."""
        self.path = Path(path)
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag')
        self.single_file = self.path.is_file()
        if self.single_file and self.path.suffix != '.mcap':
            raise BagError(f'{self.path}: a bag is a directory (with metadata.yaml and .mcap '
                           f'files) or one .mcap file')
        self.metadata = None if self.single_file else read_metadata(self.path)
        self.topics: dict[str, SourceTopic] = {}
        self.recovery: Recovery | None = None
        self.scanned = False                # read by scanning (no usable metadata/index)
        files = [self.path] if self.single_file else self._files()
        for f in files:
            try:
                check_magic(f)
            except ValueError as exc:
                raise BagError(str(exc)) from None
        incomplete = self.metadata is None or \
            str((self.metadata.get('custom_data') or {}).get(INCOMPLETE, '')) == 'true'
        if incomplete or not all(has_footer(f) for f in files):
            self._scan(files)
        else:
            self._files_list = files
            for entry in self.metadata.get('topics_with_message_count') or []:
                meta = entry.get('topic_metadata', {})
                self.topics[meta['name']] = SourceTopic(
                    meta['name'], meta['type'], _qos_list(meta.get('offered_qos_profiles')),
                    int(entry.get('message_count', 0)))
            if verify:
                self._verify(files)

    def _verify(self, files: list[Path]) -> None:
        total = 0
        for f in files:
            scan = scan_file(f)
            if scan.problem or scan.damaged_chunks or not scan.complete:
                raise BagError(f'{f}: {scan.problem or "incomplete"}')
            total += scan.messages
        listed = int(self.metadata.get('message_count', 0))
        if total != listed:
            raise BagError(f'{self.path}: metadata.yaml lists {listed} messages, the files '
                           f'hold {total}')

    def _files(self) -> list[Path]:
        if self.metadata is not None:
            if str(self.metadata.get('storage_identifier', 'mcap')) != 'mcap':
                raise BagError(f'{self.path}: storage {self.metadata["storage_identifier"]!r} '
                               f'is not supported (only mcap)')
            names = self.metadata.get('relative_file_paths') or []
            missing = [n for n in names if not (self.path / n).is_file()]
            if missing:
                raise BagError(f'{self.path}: file(s) listed in metadata.yaml missing: '
                               f'{", ".join(missing)}')
            if names:
                return [self.path / n for n in names]
        found = sorted(self.path.glob('*.mcap'), key=lambda p: (len(p.name), p.name))
        if not found:
            raise BagError(f'{self.path}: not a rosbag2 directory (no metadata.yaml, '
                           f'no .mcap file)')
        return found

    def _scan(self, files: list[Path]) -> None:
        """Read the topics by scanning; an unfinished file or checkpoint makes a recovery."""
        scans = [scan_file(f) for f in files]
        self.scanned = True
        checkpoint = None if self.metadata is None else int(self.metadata.get('message_count', 0))
        qos_by_topic: dict[str, list[dict]] = {}
        for entry in (self.metadata or {}).get('topics_with_message_count') or []:
            meta = entry.get('topic_metadata', {})
            qos_by_topic[meta.get('name')] = _qos_list(meta.get('offered_qos_profiles'))
        for scan in scans:
            for ch in scan.channels.values():
                t = self.topics.setdefault(ch.topic, SourceTopic(
                    ch.topic, ch.msgtype, qos_by_topic.get(ch.topic) or _qos_list(ch.qos_yaml)))
                t.count += ch.count
        end = None if self.metadata is None else (
            int(self.metadata.get('starting_time', {}).get('nanoseconds_since_epoch', 0))
            + int(self.metadata.get('duration', {}).get('nanoseconds', 0)))
        self._files_list = files
        self.scan_results = scans
        unfinished = any(not f.complete for f in scans) or self.metadata is not None
        self.recovery = Recovery(scans, checkpoint, end) if unfinished else None

    @property
    def files(self) -> list[Path]:
        return list(self._files_list)

    def message_count(self) -> int:
        return sum(t.count for t in self.topics.values())

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[tuple[str, int, bytes]]:
        """``(topic, log_time_ns, cdr bytes)`` in log-time order (per file when recovered)."""
        wanted = None if topics is None else set(topics)
        if self.scanned:
            for f in self._files_list:
                items = [m for m in scan_file(f, messages=True)
                         if wanted is None or m[0] in wanted]
                items.sort(key=lambda m: m[1])
                yield from items
            return
        try:
            with Reader(self.path) as reader:
                conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
                if not conns:
                    return
                for conn, stamp, raw in reader.messages(connections=conns):
                    yield conn.topic, stamp, bytes(raw)
        except (KeyError, OSError) as exc:
            raise BagError(f'{self.path}: {exc}') from None
        except Exception as exc:   # rosbags' ReaderError and friends
            if type(exc).__module__.startswith(('rosbags', 'mcap')):
                raise BagError(f'{self.path}: {exc}') from None
            raise
