"""Recorder load test (>= 5 000 msg/s over 12 topics from 4 processes for 60 s, 0 lost).

Takes ~90 s, so it is out of the default run: `FMA_LOAD_TEST=1 .venv/bin/pytest -n 0
tests/integration/test_record_load.py` (or `python bench/bag_throughput.py` for the JSON).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = [pytest.mark.integration, pytest.mark.timeout(400),
              pytest.mark.skipif(os.environ.get('FMA_LOAD_TEST') != '1',
                                 reason='load test: set FMA_LOAD_TEST=1 (takes ~90 s)')]
BENCH = Path(__file__).resolve().parents[2] / 'bench' / 'bag_throughput.py'


def test_recorder_keeps_up_with_5000_messages_per_second_for_60_s():
    r = subprocess.run([sys.executable, str(BENCH), '--duration', '60'], capture_output=True,
                       text=True, timeout=380, env=dict(os.environ))
    result = json.loads(r.stdout[r.stdout.index('{'):])
    assert result['offered_msg_per_s'] >= 5000 and result['topics'] >= 10
    assert result['lost'] == 0, result
    assert result['gap_free_topics'] == result['topics']
