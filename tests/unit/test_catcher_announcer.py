"""The catcher's report policy (core/catcher/announcer.py): mode events, the ball-lost warning and
the once-per-throw no-feasible-catch report after N cycles in a row."""
from __future__ import annotations

from types import SimpleNamespace

import pytest

from fma_planner.core.catcher.announcer import CatchAnnouncer
from fma_planner.core.catcher.catch_supervisor import Mode


def _out(t, mode, status):
    return SimpleNamespace(time=t, mode=mode, status=status,
                           stats=SimpleNamespace(evaluated=1400, survivors=0))


def test_no_feasible_catch_is_reported_once_per_throw_after_n_cycles():
    a = CatchAnnouncer('ball1', 3)
    said = a.update(_out(0.0, Mode.TRACKING, 'no_feasible_catch'), None, str)
    assert [s.kind for s in said] == ['tracking']
    assert a.update(_out(0.02, Mode.TRACKING, 'no_feasible_catch'), None, str) == []
    third = a.update(_out(0.04, Mode.TRACKING, 'no_feasible_catch'), None, str)
    assert [(s.kind, s.level) for s in third] == [('no_feasible_catch', 1)]
    assert '1400 candidates' in third[0].warning and third[0].values == {'evaluated': '1400'}
    for k in range(5):                                     # not again in the same throw
        assert a.update(_out(0.06 + k, Mode.TRACKING, 'no_feasible_catch'), None, str) == []
    a.on_throw()
    a.update(_out(9.0, Mode.TRACKING, 'planned'), None, str)     # a plan breaks the run
    said = [a.update(_out(9.1 + k, Mode.TRACKING, 'no_feasible_catch'), None, str) for k in range(3)]
    assert [s.kind for s in said[2]] == ['no_feasible_catch']


def test_commit_and_ball_lost():
    a = CatchAnnouncer('ball1', 5)
    plan = SimpleNamespace(catch_time=1.25, end_time=3.5)
    said = a.update(_out(1.0, Mode.COMMITTED, 'ball_lost'), plan, lambda t: f'no point since {t}')
    assert said[0].kind == 'committed' and said[0].values == {'catch_time': '1.2500', 'end_time': '3.5000'}
    assert said[1].kind == '' and said[1].warning == 'ball1 lost during the catch: no point since 1.0; flying the plan'
    with pytest.raises(ValueError, match='>= 1'):
        CatchAnnouncer('ball1', 0)
