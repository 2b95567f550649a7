"""The arena in lockstep (``lockstep:=true``): sim time advances one ``/clock`` period (one
quantum) at a time, when the coordinator says every node has handled everything due.

Parameters (on the arena): ``lockstep_members`` (how many other node processes to wait for
before starting; 0 = whoever has joined when none has for 3 s), ``lockstep_timeout`` (wall
seconds a member may take for one round before it is named on ``/fma/events``
``arena/lockstep_stalled``), ``lockstep_drop_stalled`` (then drop it and go on instead of
holding sim time), ``run_until`` (hold sim time there; ``fma launch --duration`` sets it so a
run ends at an exact sim time), ``hold_on_event`` (hold sim time once that event, e.g.
``mission/done``, has been handled: the end of a run does not depend on the launcher's speed).
"""
from __future__ import annotations

from typing import Any

from rcl_interfaces.msg import SetParametersResult

from fma_msgs_py import lockstep_member, topics
from fma_msgs_py.conversions import MessageError, msg_to_events
from fma_msgs_py.lockstep_coordinator import START_QUIET_S, LockstepCoordinator
from fma_msgs_py.node_process import declare, runtime_parameters


class ArenaLockstep:
    def __init__(self, arena: Any, physics_hz: float) -> None:
        self.arena = arena
        members = declare(arena, 'lockstep_members', 0, 'lockstep: other node processes to '
                          'wait for before sim time starts (0 = whoever joined when none has '
                          'for 3 s)', minimum=0, maximum=10000)
        timeout = declare(arena, 'lockstep_timeout', 10.0, 'lockstep: wall seconds a node may '
                          'take for one round before it is named as stalled', minimum=0.1,
                          maximum=3600.0)
        drop = declare(arena, 'lockstep_drop_stalled', False, 'lockstep: drop a stalled node '
                       'from the barrier and go on (default: hold sim time)')
        self.run_until = declare(arena, 'run_until', 0.0, 'lockstep: hold sim time at this '
                                 'sim second (0 = run on)', minimum=0.0, maximum=1e9)
        self.hold_event = declare(arena, 'hold_on_event', '', "lockstep: hold sim time once "
                                  "this event ('<source>/<kind>', e.g. mission/done) is seen")
        self.coordinator = LockstepCoordinator(
            lockstep_member.current(), expected_members=members, advance=self._advance,
            timeout_s=timeout, drop_stalled=drop, on_stall=self._on_stall,
            on_start=self._on_start, on_held=arena._publish_clock, rate=arena.rate,
            start_quiet_s=3.0 if members == 0 else START_QUIET_S)
        self._set_hold()
        if self.hold_event:
            topics.create_subscription(arena, topics.EVENTS, self._on_events)
        self._next_diag_step = 0
        self._diag_every = max(1, round(physics_hz))           # 1 s of sim time
        runtime_parameters(arena, ('run_until',))
        arena.add_on_set_parameters_callback(self._on_set_parameters)

    def _set_hold(self) -> None:
        self.coordinator.hold_at_ns = (int(round(self.run_until * 1e9)) if self.run_until > 0
                                       else None)

    def _on_set_parameters(self, params) -> SetParametersResult:
        for p in params:
            if p.name == 'run_until':
                self.run_until = float(p.value)
                self._set_hold()
                self.coordinator.release()
        return SetParametersResult(successful=True)

    def _on_events(self, msg: Any) -> None:
        try:
            events = msg_to_events(msg)
        except MessageError:
            return
        if any(f'{e.source}/{e.kind}' == self.hold_event for e in events):
            self.coordinator.holding = True

    def _advance(self) -> int:
        """One quantum of physics (and whatever is due for publication); the new sim time."""
        arena = self.arena
        for _ in range(arena.clock_every):
            arena._step_and_publish()
        if arena.sim.steps >= self._next_diag_step:
            self._next_diag_step = arena.sim.steps + self._diag_every
            arena._diagnostics()
        return int(round(arena.sim.time * 1e9))

    def _on_start(self) -> None:
        arena = self.arena
        arena.started = True
        arena._event('running', message='physics running in lockstep')

    def _on_stall(self, labels: list[str], dropped: bool) -> None:
        what = 'dropped from the barrier' if dropped else 'holding sim time'
        text = (f'lockstep: no report from {"; ".join(labels)} for '
                f'{self.coordinator.timeout_s:g} s at sim {self.arena.sim.time:.3f} s '
                f'(round {self.coordinator.barrier.round}): {what}')
        self.arena.get_logger().error(text)
        self.arena._event('lockstep_stalled', body=', '.join(labels), level=2, message=text,
                          values={'members': '; '.join(labels), 'dropped': str(dropped).lower(),
                                  'time': f'{self.arena.sim.time:.4f}'})

    def stats(self) -> dict[str, Any]:
        return self.coordinator.stats()
