"""Lost propellers in the arena: the static ``propeller_failures`` set and the scheduled
``propeller_failure_windows`` (:mod:`fma_sim.core.fault_windows`), applied at the physics step
of their start and end and announced on ``/fma/events``."""
from __future__ import annotations

from rcl_interfaces.msg import SetParametersResult

from fma_msgs_py.conversions import event_to_msg
from fma_msgs_py.node_process import ParameterError, string_list
from fma_sim.core.fault_windows import window_events
from fma_sim.core.propeller_faults import PropellerSchedule, parse_propeller_failures


class ArenaPropellers:
    """Mixin of :class:`fma_sim.nodes.arena.ArenaNode`."""

    def _apply_propeller_failures(self, entries: list[str]) -> list[str]:
        """Set the failed propellers of every vehicle; returns the vehicles that changed."""
        failed = parse_propeller_failures(entries, self.sim.propeller_counts())
        changed = []
        for name, lost in failed.items():
            if set(self.sim.failed_propellers(name)) != lost:
                self.sim.set_failed_propellers(name, lost)
                changed.append(name)
        return changed

    def _declare_propellers(self, failures: list[str]) -> None:
        windows = string_list(self, 'propeller_failure_windows', [],
                              "scheduled propeller failures "
                              "'<vehicle>:<propeller>@<from>..<until>' "
                              '(sim s), beside propeller_failures')
        self.propellers = PropellerSchedule(self.sim.propeller_counts())
        try:
            self.propellers.set(failures, windows)
            self._apply_propeller_failures(self.propellers.entries(self.sim.time))
        except ValueError as exc:
            raise ParameterError(f'parameter arena.{exc}') from None

    def _on_set_propellers(self, params) -> SetParametersResult | None:
        """A change of ``propeller_failures`` / ``propeller_failure_windows`` among ``params``:
        applied and announced (None), or refused with the reason."""
        new = {p.name: list(p.value or []) for p in params
               if p.name in ('propeller_failures', 'propeller_failure_windows')}
        if not new:
            return None
        try:
            self.propellers.set(new.get('propeller_failures', self.propellers.static),
                                new.get('propeller_failure_windows'))
            changed = self._apply_propeller_failures(self.propellers.entries(self.sim.time))
        except (TypeError, ValueError) as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self._announce_propellers(changed)
        return None

    def _scheduled_propellers(self) -> None:
        """A propeller window started or ended at this step: apply and announce it."""
        events = window_events('arena', 'propeller_failure_windows', self.propellers.windows,
                               self.sim.time)
        for e in events:
            self.event_pub.publish(event_to_msg(e))
        if events:
            self._announce_propellers(self._apply_propeller_failures(
                self.propellers.entries(self.sim.time)))

    def _announce_propellers(self, changed: list[str]) -> None:
        for name in changed:
            lost = self.sim.failed_propellers(name)
            text = ','.join(map(str, lost)) or 'none'
            self._event('propeller_failure', body=name, level=2 if lost else 0,
                        message=f'{name}: lost propellers {text}', values={'failed': text})
            self.get_logger().warn(f'{name}: lost propellers {text}')
