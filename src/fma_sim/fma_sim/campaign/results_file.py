"""The results file of a campaign: JSON lines beside the report, one per finished trial.

The first line is a header naming the campaign (experiment, settings, trial count and a hash of
the trial list); every further line is ``{"index", "seed", "params", "result"}`` of one trial,
flushed and synced as soon as the trial is back, so an interrupted campaign keeps every finished
trial. A torn last line (the process died while writing it) is ignored on resume.
"""
from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from fma_sim.campaign.trials import Trial

FORMAT = 'fma-campaign-results/1'


class ResultsFileError(ValueError):
    """A results file that does not belong to this campaign or cannot be read."""


def trials_digest(trials: list[Trial]) -> str:
    text = json.dumps([t.as_dict() for t in trials], sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def header(name: str, settings: dict, trials: list[Trial]) -> dict:
    return {'format': FORMAT, 'campaign': name, 'settings': settings, 'trials': len(trials),
            'digest': trials_digest(trials)}


def read_results(path: Path, expected_header: dict) -> dict[int, dict]:
    """Finished results by trial index of the file at ``path`` (which must be this campaign's)."""
    lines = path.read_text().splitlines()
    if not lines:
        return {}
    try:
        head = json.loads(lines[0])
    except json.JSONDecodeError:
        raise ResultsFileError(f'{path}: first line is not a campaign header') from None
    if head != expected_header:
        diff = sorted(k for k in expected_header if head.get(k) != expected_header[k])
        raise ResultsFileError(f'{path} belongs to another campaign (differs in: '
                               f'{", ".join(diff) or "format"}); drop --resume to start afresh '
                               f'or choose another --output')
    done: dict[int, dict] = {}
    for n, line in enumerate(lines[1:], start=2):
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            if n == len(lines):          # torn last line of an interrupted write
                break
            raise ResultsFileError(f'{path}:{n}: not a JSON line') from None
        done[int(row['index'])] = row
    return done


def _plain(value):
    """numpy scalars and arrays as JSON numbers and lists (trial results may hold them)."""
    import numpy as np
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f'a trial result holds a {type(value).__name__}, not JSON')


class ResultsWriter:
    """Appends trial rows; rewrites the file (header + kept rows) when opened."""

    def __init__(self, path: Path, head: dict, kept: dict[int, dict]) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(path.suffix + '.tmp')
        with tmp.open('w') as f:
            f.write(json.dumps(head) + '\n')
            for i in sorted(kept):
                f.write(json.dumps(kept[i]) + '\n')
        os.replace(tmp, path)
        self.file = path.open('a')

    def append(self, trial: Trial, result: dict) -> dict:
        """Write one finished trial; returns the row as it reads back (JSON round trip)."""
        line = json.dumps({**trial.as_dict(), 'result': result}, default=_plain)
        self.file.write(line + '\n')
        self.file.flush()
        os.fsync(self.file.fileno())
        return json.loads(line)

    def close(self) -> None:
        self.file.close()
