"""The lockstep barrier's bookkeeping: who has work in which round of which quantum.

Pure Python (no rclpy): :class:`fma_msgs_py.lockstep_coordinator.LockstepCoordinator` feeds it
the members' reports and sends the "go" messages it asks for. See ``docs/lockstep.md``.

A *quantum* is one ``/clock`` period of sim time. Quantum ``t`` runs in *rounds*, bulk-
synchronously: in round ``r`` a member fires its timers that are due at ``t`` (in practice in
round 0) and then handles exactly the messages sent to it in round ``r - 1`` (in a canonical
order), publishing whatever its callbacks publish; the barrier knows from the members' reports
how many messages every topic carries, so it tells each member how many to take. When a round
ends with no message waiting anywhere, the quantum is done and sim time advances. A reply to a
message is itself a message of the next round, so chains of any length (mocap -> estimator ->
controller -> radio -> arena) finish inside the quantum, and what a member sees in a round does
not depend on which message happened to arrive first: the graph is deterministic.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class MemberState:
    """What the barrier knows of one member process."""

    name: str
    subscriptions: dict[str, int] = field(default_factory=dict)  # topic -> local subscriptions
    publishers: dict[str, int] = field(default_factory=dict)     # topic -> local publishers
    sent: dict[str, int] = field(default_factory=dict)           # topic -> messages sent
    delivered: dict[str, int] = field(default_factory=dict)      # topic -> total it was told
    next_due_ns: int | None = None                               # its earliest timer
    match: dict[str, list[int]] = field(default_factory=dict)    # topic -> [pubs seen, subs seen]
    local: set[str] = field(default_factory=set)   # topics only it publishes and subscribes


@dataclass(frozen=True)
class Go:
    """Tell ``member`` to run round ``round`` of the quantum ending at ``t_ns``; ``totals``
    gives, for each topic it subscribes, how many messages have been sent in all."""

    member: str
    t_ns: int
    round: int
    totals: dict[str, int]
    local: list[str] | None = None     # on the start go: topics it handles itself (see start)


class LockstepBarrier:
    """Round and quantum bookkeeping; every method is called from one thread."""

    def __init__(self, expected_members: int) -> None:
        self.expected_members = expected_members
        self.members: dict[str, MemberState] = {}
        self.started = False
        self.t_ns = 0
        self.round = 0
        self.waiting: set[str] = set()     # members whose report of this round is missing
        self.rounds = 0                    # rounds run in all (the barrier's own statistics)
        self.quanta = 0
        self.dropped: list[str] = []

    # --- joining ----------------------------------------------------------------------------
    def hello(self, name: str, subscriptions: dict[str, int], publishers: dict[str, int],
              match: dict[str, list[int]], next_due_ns: int | None) -> None:
        """A member announces itself (again, until the barrier has started)."""
        m = self.members.setdefault(name, MemberState(name))
        m.subscriptions, m.publishers = dict(subscriptions), dict(publishers)
        m.match, m.next_due_ns = {k: list(v) for k, v in match.items()}, next_due_ns

    def unmatched(self) -> list[str]:
        """Topics between members whose DDS discovery is not complete yet, as
        ``'<topic> (<member>)'``: a message sent before the match would be lost."""
        pubs: dict[str, int] = {}
        subs: dict[str, int] = {}
        for m in self.members.values():
            for topic, n in m.publishers.items():
                pubs[topic] = pubs.get(topic, 0) + n
            for topic, n in m.subscriptions.items():
                subs[topic] = subs.get(topic, 0) + n
        missing = []
        for m in self.members.values():
            for topic, (seen_pubs, seen_subs) in m.match.items():
                if topic in m.subscriptions and pubs.get(topic, 0) > seen_pubs >= 0:
                    missing.append(f'{topic} ({m.name} sees {seen_pubs} of '
                                   f'{pubs[topic]} publishers)')
                if topic in m.publishers and subs.get(topic, 0) > seen_subs >= 0:
                    missing.append(f'{topic} ({m.name} reaches {seen_subs} of '
                                   f'{subs[topic]} subscriptions)')
        return missing

    def ready_to_start(self) -> bool:
        return len(self.members) >= self.expected_members and not self.unmatched()

    def start(self) -> list[Go]:
        """Begin quantum 0 (sim time 0): every member drains what reached it before.

        A topic that only one member publishes and subscribes (the estimate inside a composed
        vehicle process) is handed over by that member itself, in sub-rounds of the round in
        which it was sent: no round trip through the coordinator for it."""
        self.started = True
        owners: dict[str, set[str]] = {}
        for m in self.members.values():
            for topic in (*m.subscriptions, *m.publishers):
                owners.setdefault(topic, set()).add(m.name)
        for m in self.members.values():
            m.sent, m.delivered = {}, {}
            m.local = {t for t in m.subscriptions
                       if t in m.publishers and owners.get(t) == {m.name}}
        self.t_ns, self.round = 0, 0
        gos = self._round(list(self.members))
        return [Go(g.member, g.t_ns, g.round, g.totals, sorted(self.members[g.member].local))
                for g in gos]

    # --- running ----------------------------------------------------------------------------
    def totals(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for m in self.members.values():
            for topic, n in m.sent.items():
                out[topic] = out.get(topic, 0) + n
        return out

    def report(self, name: str, t_ns: int, round_: int, sent: dict[str, int],
               next_due_ns: int | None, subscriptions: dict[str, int] | None = None) -> bool:
        """A member finished round ``round_``; True when that completed the round."""
        m = self.members.get(name)
        if m is None or (t_ns, round_) != (self.t_ns, self.round) or name not in self.waiting:
            return False                   # stale, duplicate, or from a dropped member
        m.sent.update(sent)
        for topic in m.local:            # handed over by the member itself
            m.delivered[topic] = m.sent.get(topic, 0)
        m.next_due_ns = next_due_ns
        if subscriptions is not None:
            for topic in set(subscriptions) - set(m.subscriptions):
                # a subscription made while running starts with what is sent from now on
                m.delivered[topic] = self.totals().get(topic, 0)
                self._unlocal(topic)
            m.subscriptions = dict(subscriptions)
        self.waiting.discard(name)
        return not self.waiting

    def next_round(self) -> list[Go]:
        """After a complete round: the next round's go messages, or [] when the quantum is
        done (nothing left to deliver and no timer due)."""
        totals = self.totals()
        busy = [m.name for m in self.members.values() if self._has_work(m, totals)]
        if not busy:
            return []
        self.round += 1
        return self._round(busy, totals)

    def advance(self, t_ns: int) -> list[Go]:
        """Start the quantum ending at ``t_ns`` (the physics has stepped there): round 0 for
        every member with a timer due or a message waiting."""
        self.t_ns, self.round = t_ns, 0
        self.quanta += 1
        totals = self.totals()
        return self._round([m.name for m in self.members.values()
                            if self._has_work(m, totals)], totals)

    def drop(self, names: list[str]) -> None:
        """Take members out of the barrier (they died or hang)."""
        for name in names:
            self.members.pop(name, None)
            self.waiting.discard(name)
            self.dropped.append(name)

    def _unlocal(self, topic: str) -> None:
        """A second member subscribed to a topic one member handled itself: rounds again
        (the owner keeps handing over its own sub-rounds; the newcomer counts from now)."""
        for m in self.members.values():
            if topic in m.local and sum(topic in o.subscriptions
                                        for o in self.members.values()) > 1:
                m.local.discard(topic)

    def _has_work(self, m: MemberState, totals: dict[str, int]) -> bool:
        if m.next_due_ns is not None and m.next_due_ns <= self.t_ns:
            return True
        return any(totals.get(topic, 0) > m.delivered.get(topic, 0)
                   for topic in m.subscriptions)

    def _round(self, names: list[str], totals: dict[str, int] | None = None) -> list[Go]:
        totals = self.totals() if totals is None else totals
        self.rounds += 1
        out = []
        self.waiting = set(names)
        for name in names:
            m = self.members[name]
            mine = {topic: totals.get(topic, 0) for topic in m.subscriptions}
            m.delivered.update(mine)
            out.append(Go(name, self.t_ns, self.round, mine))
        return out
