"""`fma inject uwb-outage --vehicle cf1 --duration 0.5` on the running uwb node: no range of cf1
stamped inside the window, the exchanges right before and at its end are there (the owner times
it per exchange, 200 Hz), and the owner announces start and end at the window's times."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from fma_msgs_py import topics
from fma_msgs_py.conversions import msg_to_events, seconds
from fma_sim.graph import NodeGraph
from probe import Probe

pytestmark = [pytest.mark.integration, pytest.mark.timeout(180)]
FMA = str(Path(sys.executable).parent / 'fma')
PERIOD = 0.005                       # uwb rate_hz 200


def test_uwb_outage_window_is_exact_per_exchange(repo_root):
    with NodeGraph(['arena', 'uwb'], workdir=repo_root,
                   overrides={'arena': {'start_delay': 0.0}}):
        probe = Probe('uwb_window_probe')
        try:
            ranges = probe.record(topics.UWB_RANGE, vehicle='cf1')
            events = probe.record(topics.EVENTS)
            probe.wait_for(lambda: len(probe.messages(ranges)) > 100, 30, 'ranges')
            r = subprocess.run([FMA, 'inject', 'uwb-outage', '--vehicle', 'cf1', '--duration',
                                '0.5'], capture_output=True, text=True, timeout=60,
                               env=dict(os.environ))
            assert r.returncode == 0, r.stderr

            def all_events():
                return [e for m in probe.messages(events) for e in msg_to_events(m)]
            probe.wait_for(lambda: len([e for e in all_events() if e.source == 'uwb']) >= 2,
                           20, 'the window start and end')
            w = [e for e in all_events() if e.source == 'inject'][-1]
            t0, t1 = float(w.values['from']), float(w.values['until'])
            probe.wait_for(lambda: seconds(probe.messages(ranges)[-1].header.stamp) > t1 + 0.2,
                           20, 'ranges after the window')
            st = np.array([seconds(m.header.stamp) for m in probe.messages(ranges)])
            uwb = {e.values['phase']: e.stamp for e in all_events() if e.source == 'uwb'}
        finally:
            probe.close()
    assert t1 - t0 == pytest.approx(0.5, abs=1e-9)
    assert not np.any((st >= t0 - 1e-9) & (st < t1 - 1e-9))
    assert st[st < t0].max() == pytest.approx(t0 - PERIOD, abs=1e-6)
    assert st[st >= t1 - 1e-9].min() == pytest.approx(t1, abs=1e-6)
    assert uwb == {'start': pytest.approx(t0, abs=1e-9), 'end': pytest.approx(t1, abs=1e-9)}
