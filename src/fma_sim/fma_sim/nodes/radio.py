"""radio: the command radio (50 Hz, latency, loss) and the 10 Hz data channel (P4 §2.2).

Carries ``/<v>/cmd`` (offboard controller) to ``/<v>/radio/cmd`` (the vehicle) and
``/<v>/estimate/odom`` to ``/<v>/radio/data`` (offboard estimate updates for the
onboard failsafe). Faults are parameters settable while running:
``command_down`` / ``data_down`` (channel off), ``command_loss_probability``,
``data_loss_probability``, latencies; per vehicle ``<channel>_down_vehicles`` (e.g.
``command_down_vehicles: [cf2]``) and ``<channel>_loss_vehicles`` (``['cf2:0.3']``, the
vehicle's own loss probability); every change is announced on /fma/events. A malformed command
is refused before it goes on air and counted by kind on /diagnostics (1 Hz, status ``radio``:
``refused_command_<kind>``, e.g. ``refused_command_thrust_non_finite``, and per link ``sent`` /
``lost``); the command subscription keeps ``command_queue_depth`` messages, so that a flood of
refused commands cannot push the controller's command out of the queue before it is read. Scheduled faults,
decided per slot at its sim time: ``<channel>_down_windows: ['cf2@12.0..12.5', '*@20..21']``
and ``<channel>_loss_windows: ['*@12.0..13.0=0.3']`` (:mod:`fma_sim.core.fault_windows`).
"""
from __future__ import annotations

import time

import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from sensor_msgs.msg import Joy

from fma_msgs_py import topics
from fma_msgs_py.conversions import MessageError, diagnostic_array, event_to_msg, joy_to_command
from fma_msgs_py.node_process import (ParameterError, declare, run_node, runtime_parameters,
                                      string_list)
from fma_msgs_py.records import ArenaEvent
from fma_msgs_py.validation import RefusalCounter
from fma_sim.core.body_values import parse_body_probabilities
from fma_sim.core.fault_windows import FaultSchedule, window_events
from fma_sim.core.profile import equip_radio, load_profile
from fma_sim.core.radio_link import ChannelSettings, RadioChannel, refusal_kind

_CHANNELS = ('command', 'data')


class RadioNode(Node):
    def __init__(self) -> None:
        super().__init__('radio')
        self.vehicles = string_list(self, 'vehicles', ['cf1'], 'vehicles with a radio link')
        if not self.vehicles:
            raise ParameterError('radio: parameter vehicles is empty')
        defaults = {'command': (50.0, 0.005), 'data': (10.0, 0.02)}
        self.settings: dict[str, ChannelSettings] = {}
        for ch in _CHANNELS:
            rate, latency = defaults[ch]
            self.settings[ch] = ChannelSettings(
                rate_hz=declare(self, f'{ch}_rate_hz', rate, f'{ch} channel slot rate (Hz)',
                                minimum=0.1, maximum=1000.0),
                latency=declare(self, f'{ch}_latency', latency, f'{ch} channel latency (s)',
                                minimum=0.0, maximum=5.0),
                loss_probability=declare(self, f'{ch}_loss_probability', 0.0,
                                         f'probability that a {ch} packet is lost',
                                         minimum=0.0, maximum=1.0),
                down=declare(self, f'{ch}_down', False, f'{ch} channel out (nothing arrives)'))
        seed = declare(self, 'seed', 2, 'random seed', minimum=0)
        depth = declare(self, 'command_queue_depth', 100, 'commands the subscription holds '
                        'before the radio reads them (a flood of refused ones cannot push the '
                        'good one out)', minimum=1, maximum=10000, read_only=True)
        command_qos = topics.qos_profile(topics.COMMAND.qos)
        command_qos.depth = depth
        self.refused = RefusalCounter()
        self._next_warning = 0.0
        rng = np.random.default_rng(seed)
        profile = load_profile(declare(self, 'profile', '', "realism profile for burst losses "
                                       "('' = ideal)"))
        lab_rng = np.random.default_rng(seed + 2000)
        self.links: dict[str, dict[str, RadioChannel]] = {}
        self.out: dict[str, dict[str, object]] = {}
        for v in self.vehicles:
            self.links[v] = {ch: RadioChannel(f'{v} {ch}', self.settings[ch], rng, target=v)
                             for ch in _CHANNELS}
            for link in self.links[v].values():
                equip_radio(profile, link, lab_rng)
            self.out[v] = {
                'command': topics.create_publisher(self, topics.RADIO_COMMAND, vehicle=v),
                'data': topics.create_publisher(self, topics.RADIO_DATA, vehicle=v)}
            self.create_subscription(topics.message_class(topics.COMMAND.msg_type),
                                     topics.COMMAND.name(vehicle=v),
                                     lambda msg, n=v: self._on_command(n, msg), command_qos)
            # the data channel forwards the newest estimate as it is (10 Hz of 200): raw
            # bytes in, raw bytes out, no Python message built per sample
            topics.create_subscription(self, topics.ESTIMATE_ODOM,
                                       lambda msg, n=v: self.links[n]['data'].offer(msg),
                                       raw=True, vehicle=v)
        self.windows: dict[tuple[str, str], FaultSchedule] = {}   # (channel, down|loss)
        for ch in _CHANNELS:
            down = string_list(self, f'{ch}_down_vehicles', [],
                               f'vehicles whose {ch} channel alone is out')
            loss = string_list(self, f'{ch}_loss_vehicles', [],
                               f"own {ch} loss probability per vehicle, e.g. ['cf2:0.3']")
            try:
                self._apply_vehicle_faults(ch, 'down', self._down_set(down))
                self._apply_vehicle_faults(ch, 'loss', parse_body_probabilities(
                    loss, self.vehicles, f'{ch}_loss_vehicles'))
                for kind in ('down', 'loss'):
                    name = f'{ch}_{kind}_windows'
                    self._set_windows(ch, kind, FaultSchedule.parse(string_list(
                        self, name, [], f"scheduled {ch} faults '<vehicle>@<from>..<until>"
                        f"{'=<p>' if kind == 'loss' else ''}' (sim s; '*' = every vehicle)"),
                        self.vehicles, kind == 'loss', name))
            except ValueError as exc:
                raise ParameterError(f'radio: {exc}') from None
        self.event_pub = topics.create_publisher(self, topics.EVENTS)
        self.diag_pub = topics.create_publisher(self, topics.DIAGNOSTICS)
        self.create_timer(1.0, self._diagnostics)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        runtime_parameters(self, [f'{ch}_*' for ch in _CHANNELS])   # every channel setting
        self.create_timer(0.001, self._update)
        c = self.settings['command']
        self.get_logger().info(f'radio: {", ".join(self.vehicles)}; commands {c.rate_hz:g} Hz, '
                               f'{c.latency * 1e3:.1f} ms')

    def _on_command(self, vehicle: str, msg: Joy) -> None:
        try:
            joy_to_command(msg)        # validate here so a bad packet never goes on air
        except MessageError as exc:
            self.refused.refuse(f'command_{refusal_kind(str(exc))}')
            now = time.monotonic()
            if now >= self._next_warning:      # checked here: rclpy's throttle inspects the
                self._next_warning = now + 1.0  # caller's frame on every call (slow in a flood)
                self.get_logger().warn(f'{vehicle}: dropping malformed command: {exc} '
                                       f'({self.refused.total} refused so far)')
            return
        self.links[vehicle]['command'].offer(msg)

    def _update(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        if now <= 0.0:
            return
        for (ch, kind), schedule in self.windows.items():
            if schedule.watching:
                for event in window_events('radio', f'{ch}_{kind}_windows', schedule, now):
                    self.event_pub.publish(event_to_msg(event))
        for v, links in self.links.items():
            for ch, link in links.items():
                for msg in link.update(now):
                    self.out[v][ch].publish(msg)

    def _diagnostics(self) -> None:
        now = self.get_clock().now().nanoseconds * 1e-9
        values: dict[str, object] = dict(self.refused.values())
        for v, links in self.links.items():
            for ch, link in links.items():
                values[f'{v}.{ch}.sent'], values[f'{v}.{ch}.lost'] = link.sent, link.lost
        total = self.refused.total
        self.diag_pub.publish(diagnostic_array(
            now, 'radio', f'{total} malformed commands refused' if total else 'ok', 'radio',
            1 if total else 0, values))

    def _set_windows(self, ch: str, kind: str, schedule: FaultSchedule) -> None:
        if (ch, kind) in self.windows:
            schedule.replacing(self.windows[(ch, kind)])
        self.windows[(ch, kind)] = schedule
        for links in self.links.values():
            setattr(links[ch], f'{kind}_windows', schedule)

    def _down_set(self, names: list[str]) -> set[str]:
        names = [n for n in names if n]
        unknown = [n for n in names if n not in self.vehicles]
        if unknown:
            raise ValueError(f'unknown vehicle {", ".join(map(repr, unknown))} (the radio '
                             f'serves: {", ".join(self.vehicles)})')
        return set(names)

    def _apply_vehicle_faults(self, ch: str, kind: str, value) -> None:
        for v, links in self.links.items():
            if kind == 'down':
                links[ch].down = v in value
            else:
                links[ch].loss_probability = value.get(v)

    def _parse_vehicle_parameter(self, ch: str, kind: str, value) -> set[str] | dict[str, float]:
        if kind == 'down':
            return self._down_set(list(value or []))
        return parse_body_probabilities(value or [], self.vehicles, f'{ch}_loss_vehicles')

    def _announce_vehicle_faults(self, ch: str, kind: str, parsed) -> None:
        text = ','.join(sorted(parsed)) if kind == 'down' else \
            ','.join(f'{v}:{p:g}' for v, p in sorted(parsed.items()))
        now = self.get_clock().now().nanoseconds * 1e-9
        self.event_pub.publish(event_to_msg(ArenaEvent(
            stamp=now, source='radio', kind=f'{ch}_{kind}_vehicles', body=','.join(sorted(parsed)),
            level=1 if parsed else 0, message=f'radio {ch}_{kind}_vehicles = [{text}]',
            values={f'{ch}_{kind}_vehicles': text})))
        self.get_logger().info(f'radio {ch}_{kind}_vehicles = [{text}]')

    def _on_set_parameters(self, params) -> SetParametersResult:
        updates, vehicle_updates, window_updates = [], [], []
        for p in params:
            if p.name.endswith(('_down_windows', '_loss_windows')):
                ch, kind = p.name.split('_')[:2]
                if ch in _CHANNELS:
                    try:
                        window_updates.append((ch, kind, FaultSchedule.parse(
                            p.value or [], self.vehicles, kind == 'loss', p.name)))
                    except (TypeError, ValueError) as exc:
                        return SetParametersResult(successful=False, reason=str(exc))
                continue
            if p.name.endswith(('_down_vehicles', '_loss_vehicles')):
                ch, kind = p.name.split('_')[:2]
                if ch in _CHANNELS:
                    try:
                        vehicle_updates.append((ch, kind, self._parse_vehicle_parameter(
                            ch, kind, p.value)))
                    except (TypeError, ValueError) as exc:
                        return SetParametersResult(successful=False, reason=str(exc))
                continue
            ch, _, field = p.name.partition('_')
            if ch not in _CHANNELS or field not in ('rate_hz', 'latency', 'loss_probability',
                                                    'down'):
                continue
            trial = ChannelSettings(**vars(self.settings[ch]))
            try:
                setattr(trial, field, bool(p.value) if field == 'down' else float(p.value))
                trial.validate(ch)
            except (TypeError, ValueError) as exc:
                return SetParametersResult(successful=False, reason=str(exc))
            updates.append((ch, field, getattr(trial, field)))
        for ch, field, value in updates:
            setattr(self.settings[ch], field, value)   # shared by every vehicle's channel
            now = self.get_clock().now().nanoseconds * 1e-9
            bad = (field == 'down' and value) or (field == 'loss_probability' and value > 0)
            self.event_pub.publish(event_to_msg(ArenaEvent(
                stamp=now, source='radio', kind=f'{ch}_{field}', level=1 if bad else 0,
                message=f'radio {ch} {field} = {value}', values={f'{ch}_{field}': str(value)})))
            self.get_logger().info(f'radio {ch}_{field} = {value}')
        for ch, kind, parsed in vehicle_updates:
            self._apply_vehicle_faults(ch, kind, parsed)
            self._announce_vehicle_faults(ch, kind, parsed)
        for ch, kind, schedule in window_updates:
            self._set_windows(ch, kind, schedule)
            self.get_logger().info(f'radio {ch}_{kind}_windows = {schedule.texts()}')
        return SetParametersResult(successful=True)


def main(args: list[str] | None = None) -> int:
    return run_node(RadioNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
