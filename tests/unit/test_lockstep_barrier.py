"""The lockstep barrier's bookkeeping (fma_msgs_py.lockstep_barrier), without ROS: a toy graph
of a clock source, a sensor, a filter and a controller exchanging counted messages."""
from __future__ import annotations

from fma_msgs_py.lockstep_barrier import LockstepBarrier

MS = 1_000_000


def _joined(barrier: LockstepBarrier) -> None:
    barrier.hello('arena', {'/cmd': 1}, {'/truth': 1}, {'/cmd': [1, -1], '/truth': [-1, 1]}, None)
    barrier.hello('sensor', {'/truth': 1}, {'/pose': 1}, {'/truth': [1, -1], '/pose': [-1, 1]},
                  5 * MS)
    barrier.hello('filter', {'/pose': 1}, {'/est': 1}, {'/pose': [1, -1], '/est': [-1, 1]}, None)
    barrier.hello('ctl', {'/est': 1}, {'/cmd': 1}, {'/est': [1, -1], '/cmd': [-1, 1]}, 20 * MS)


def test_waits_for_every_member_and_for_discovery() -> None:
    barrier = LockstepBarrier(expected_members=4)
    barrier.hello('arena', {'/cmd': 1}, {'/truth': 1}, {'/cmd': [0, -1], '/truth': [-1, 1]},
                  None)
    assert not barrier.ready_to_start()
    _joined(barrier)
    assert barrier.ready_to_start()
    barrier.hello('ctl', {'/est': 1}, {'/cmd': 1}, {'/est': [1, -1], '/cmd': [-1, 0]}, 20 * MS)
    assert not barrier.ready_to_start()
    assert any('/cmd' in m and 'ctl' in m for m in barrier.unmatched())


def test_a_chain_of_replies_finishes_inside_the_quantum() -> None:
    barrier = LockstepBarrier(expected_members=4)
    _joined(barrier)
    gos = barrier.start()
    assert {g.member for g in gos} == {'arena', 'sensor', 'filter', 'ctl'}
    for g in gos:
        barrier.report(g.member, 0, 0, {}, {'sensor': 5 * MS, 'ctl': 20 * MS}.get(g.member))
    assert barrier.next_round() == []                     # quantum 0: nothing sent
    barrier.members['arena'].sent['/truth'] = 1           # the physics step published truth
    gos = barrier.advance(5 * MS)
    assert [(g.member, g.totals) for g in gos] == [('sensor', {'/truth': 1})]
    assert barrier.report('sensor', 5 * MS, 0, {'/pose': 1}, 10 * MS)
    gos = barrier.next_round()
    assert [(g.member, g.round, g.totals) for g in gos] == [('filter', 1, {'/pose': 1})]
    assert barrier.report('filter', 5 * MS, 1, {'/est': 1}, None)
    gos = barrier.next_round()
    assert [(g.member, g.round) for g in gos] == [('ctl', 2)]
    assert barrier.report('ctl', 5 * MS, 2, {}, 20 * MS)
    assert barrier.next_round() == []                     # quiet: the quantum is done


def test_stale_and_duplicate_reports_do_not_complete_a_round() -> None:
    barrier = LockstepBarrier(expected_members=4)
    _joined(barrier)
    barrier.start()
    assert not barrier.report('sensor', 0, 1, {}, None)   # wrong round
    assert not barrier.report('nobody', 0, 0, {}, None)
    assert not barrier.report('sensor', 0, 0, {}, 5 * MS)
    assert not barrier.report('sensor', 0, 0, {}, 5 * MS)  # duplicate
    assert barrier.waiting == {'arena', 'filter', 'ctl'}


def test_a_timer_due_wakes_a_member_without_messages() -> None:
    barrier = LockstepBarrier(expected_members=4)
    _joined(barrier)
    for g in barrier.start():
        barrier.report(g.member, 0, 0, {}, {'sensor': 5 * MS, 'ctl': 20 * MS}.get(g.member))
    barrier.next_round()
    targets = {t: {g.member for g in barrier.advance(t)} for t in (5 * MS,)}
    assert targets[5 * MS] == {'sensor'}
    barrier.report('sensor', 5 * MS, 0, {}, 10 * MS)
    for t in (10 * MS, 15 * MS):
        assert {g.member for g in barrier.advance(t)} == {'sensor'}
        barrier.report('sensor', t, 0, {}, t + 5 * MS)
    assert {g.member for g in barrier.advance(20 * MS)} == {'sensor', 'ctl'}


def test_dropping_a_member_releases_the_round() -> None:
    barrier = LockstepBarrier(expected_members=4)
    _joined(barrier)
    barrier.start()
    for name in ('arena', 'sensor', 'filter'):
        barrier.report(name, 0, 0, {}, None)
    assert barrier.waiting == {'ctl'}
    barrier.drop(['ctl'])
    assert not barrier.waiting and barrier.dropped == ['ctl']
    barrier.members['arena'].sent['/truth'] = 3
    assert all(g.member != 'ctl' for g in barrier.advance(5 * MS))


def test_a_subscription_made_while_running_starts_from_the_current_total() -> None:
    barrier = LockstepBarrier(expected_members=4)
    _joined(barrier)
    for g in barrier.start():
        barrier.report(g.member, 0, 0, {}, None)
    barrier.members['arena'].sent['/truth'] = 7
    gos = barrier.advance(5 * MS)
    assert [g.member for g in gos] == ['sensor']
    barrier.report('sensor', 5 * MS, 0, {}, None)
    barrier.next_round()
    # the controller now also listens to the truth: the 7 sent before are not for it
    barrier.members['ctl'].subscriptions['/truth'] = 0
    barrier.members['ctl'].subscriptions.pop('/truth')
    barrier.members['ctl'].next_due_ns = None
    barrier.t_ns, barrier.round = 10 * MS, 0
    barrier.waiting = {'ctl'}
    barrier.report('ctl', 10 * MS, 0, {}, None, subscriptions={'/est': 1, '/truth': 1})
    assert barrier.members['ctl'].delivered['/truth'] == 7
    assert barrier.next_round() == []
