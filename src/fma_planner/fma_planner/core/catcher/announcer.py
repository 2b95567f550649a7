"""What the catcher tells the arena about a throw, decided once per planning cycle from the
supervisor's output (:class:`~.catch_supervisor.SupervisorOutput`): the mode changes as events
(``tracking``, ``committed``), a warning when the ball is lost during a catch, and -- after
``infeasible_report_cycles`` cycles in a row without any feasible catch, once per throw -- a
``no_feasible_catch`` warning and event. The node only logs and publishes what this returns."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from fma_planner.core.catcher.catch_supervisor import Mode, SupervisorOutput
from fma_planner.core.catcher.search import CatchPlan


@dataclass(frozen=True)
class Announcement:
    """One thing to say: an event (``kind`` set) and/or a warning line (``warning`` set)."""

    kind: str = ''                       # event kind on /fma/events ('' = none)
    message: str = ''                    # the event's message
    values: dict[str, str] = field(default_factory=dict)
    level: int = 0                       # 0 info, 1 warning
    warning: str = ''                    # a line for the node's log ('' = none)


class CatchAnnouncer:
    """The report policy of one catcher (module docstring)."""

    def __init__(self, ball: str, infeasible_report_cycles: int) -> None:
        if infeasible_report_cycles < 1:
            raise ValueError(f'infeasible_report_cycles must be >= 1, got {infeasible_report_cycles}')
        self.ball = ball
        self.infeasible_report_cycles = int(infeasible_report_cycles)
        self._last_mode = Mode.WAITING
        self._reported_infeasible = False
        self._infeasible_cycles = 0

    def on_throw(self) -> None:
        """A new throw: its no-feasible-catch report may come again."""
        self._reported_infeasible = False

    def update(self, out: SupervisorOutput, plan: CatchPlan | None,
               why_not_in_flight: Callable[[float], str]) -> list[Announcement]:
        """The announcements of one cycle, in the order to make them."""
        said = []
        if out.mode is not self._last_mode:
            if out.mode is Mode.TRACKING:
                self._reported_infeasible = False
                said.append(Announcement('tracking', f'{self.ball} in flight: planning catches'))
            elif out.mode is Mode.COMMITTED:
                values = {} if plan is None else {
                    'catch_time': f'{plan.catch_time:.4f}', 'end_time': f'{plan.end_time:.4f}'}
                said.append(Announcement('committed',
                                         f'flying the plan to the end ({out.status})', values))
            self._last_mode = out.mode
        if out.status == 'ball_lost':
            said.append(Announcement(warning=f'{self.ball} lost during the catch: '
                                     f'{why_not_in_flight(out.time)}; flying the plan'))
        self._infeasible_cycles = (self._infeasible_cycles + 1
                                   if out.status == 'no_feasible_catch' else 0)
        if (self._infeasible_cycles == self.infeasible_report_cycles
                and not self._reported_infeasible):
            self._reported_infeasible = True
            stats = out.stats
            said.append(Announcement(
                'no_feasible_catch', 'no feasible catch: holding hover',
                {'evaluated': str(stats.evaluated)}, level=1,
                warning=f'no feasible catch for {self.ball}: {stats.evaluated} candidates, '
                        f'{stats.survivors} survive; holding the current reference'))
        return said
