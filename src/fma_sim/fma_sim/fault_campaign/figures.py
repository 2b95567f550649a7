"""The figures of a fault campaign from what its probe saw (pure: no rclpy).

* node crashes: a traceback in the graph's output, or a graph that ended early;
* unintended floor contacts: the truth below 5 cm after take-off (each descent counted once);
* lost messages per input: bad messages sent, refusals the node counted on /diagnostics, and
  ``uncounted`` = sent - counted (dropped by DDS queues before any node saw them, e.g. in a
  flood on the keep-last command topic);
* bad parameters accepted (must be none) and unanswered;
* the watchdog's switch latency per radio dropout in onboard cycles past ``command_timeout``:
  ``onboard`` by the watchdog's own clock (the age of the last command it had at the switch),
  ``end_to_end`` from the stamp of the last command the radio delivered before the switch.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

RADIO_LATENCY = 0.005          # s, config/params/sim.yaml radio command_latency
FLOOR = 0.05                   # m: lower = a floor contact


@dataclass
class Flight:
    """What the probe recorded during one campaign."""

    truth: list = field(default_factory=list)            # (t, position)
    radio_commands: list = field(default_factory=list)   # stamps the radio delivered
    events: list = field(default_factory=list)           # ArenaEvent
    counted: dict = field(default_factory=dict)          # '<status>:refused_<x>' -> max count
    sent: dict = field(default_factory=dict)             # fault kind -> number
    bad_sent: dict = field(default_factory=dict)         # input node -> bad messages sent
    params_accepted: list = field(default_factory=list)
    params_unanswered: int = 0
    windows_refused: list = field(default_factory=list)
    takeoff_done: float = 0.0
    end: float = 0.0
    alive: bool = True
    output_text: str = ''


def floor_contacts(z: np.ndarray) -> int:
    contacts, below = 0, False
    for h in z:
        if h < FLOOR and not below:
            contacts += 1
        below = h < FLOOR
    return contacts


def _counted(counted: dict, node: str) -> int:
    prefix = {'controller': ('controller/',), 'mocap_estimator': ('mocap_estimator/',),
              'radio': ('radio:',), 'watchdog': ('blind_hover/',)}[node]
    return sum(v for k, v in counted.items() if k.startswith(prefix)
               and (node != 'watchdog' or k.endswith('refused_sample')))


def switch_latencies(f: Flight, cycle: float, command_timeout: float) -> dict:
    """Onboard cycles past ``command_timeout`` of each command-timeout switch (see above)."""
    switch_events = [e for e in f.events if e.source == 'blind_hover'
                     and e.kind == 'emergency_hover']
    onboard = [round((float(e.values['command_age_s']) - command_timeout) / cycle, 1)
               for e in switch_events if e.values.get('reason') == 'command_timeout'
               and 'command_age_s' in e.values]
    switches = sorted(e.stamp for e in switch_events)
    downs = sorted(e.stamp for e in f.events if e.source == 'radio'
                   and e.kind == 'command_down_window' and e.values.get('phase') == 'start')
    delivered = sorted(f.radio_commands)
    end_to_end = []
    for t_down in downs:
        after = [s for s in switches if t_down <= s <= t_down + 1.0]
        last = [t for t in delivered if after and t < after[0]]
        if after and last:
            end_to_end.append(round((after[0] - last[-1] - RADIO_LATENCY - command_timeout)
                                    / cycle, 1))
    return {'onboard': onboard, 'onboard_max': max(onboard) if onboard else None,
            'end_to_end': end_to_end,
            'end_to_end_median': float(np.median(end_to_end)) if end_to_end else None,
            'radio_dropouts': len(downs), 'switches': len(switches)}


def figures(f: Flight, hover: np.ndarray, cycle: float, command_timeout: float) -> dict:
    truth = [(t, p) for t, p in f.truth if f.takeoff_done <= t <= f.end]
    z = np.array([p[2] for _, p in truth])
    dist = np.array([np.linalg.norm(p - hover) for _, p in truth])
    lost = {}
    for node, sent in sorted(f.bad_sent.items()):
        counted = _counted(f.counted, node)
        lost[node] = {'sent': sent, 'counted': counted, 'uncounted': max(sent - counted, 0)}
    return {
        'faults': int(sum(f.sent.values())), 'faults_by_kind': dict(f.sent),
        'sim_s': round(f.end - f.takeoff_done, 1),
        'node_crashes': f.output_text.count('Traceback') + (0 if f.alive else 1),
        'graph_alive_at_end': f.alive,
        'unintended_floor_contacts': floor_contacts(z),
        'max_distance_from_hover_m': round(float(dist.max()), 3) if dist.size else None,
        'min_height_m': round(float(z.min()), 3) if z.size else None,
        'bad_messages': lost,
        'bad_messages_uncounted': sum(v['uncounted'] for v in lost.values()),
        'bad_parameters_sent': f.sent.get('parameter', 0),
        'bad_parameters_accepted': f.params_accepted,
        'bad_parameters_unanswered': f.params_unanswered,
        'fault_windows_refused': f.windows_refused,
        'watchdog_switch_latency_cycles': switch_latencies(f, cycle, command_timeout),
    }


def summary_lines(r: dict) -> list[str]:
    """The figures a person reads first (``fma campaign faults`` prints them before the JSON)."""
    lat = r['watchdog_switch_latency_cycles']
    lost = ', '.join(f'{k} {v["counted"]}/{v["sent"]} counted ({v["uncounted"]} uncounted)'
                     for k, v in r['bad_messages'].items())
    return [f'faults: {r["faults"]} over {r["sim_s"]} s of sim time '
            f'({", ".join(f"{k} {n}" for k, n in r["faults_by_kind"].items())})',
            f'node crashes: {r["node_crashes"]}; unintended floor contacts: '
            f'{r["unintended_floor_contacts"]}; max distance from hover '
            f'{r["max_distance_from_hover_m"]} m',
            f'bad messages: {lost}',
            f'bad parameters: {len(r["bad_parameters_accepted"])} of {r["bad_parameters_sent"]} '
            f'accepted, {r["bad_parameters_unanswered"]} unanswered',
            f'watchdog switch latency (cycles past command_timeout): onboard max '
            f'{lat["onboard_max"]}, end to end median {lat["end_to_end_median"]} '
            f'({lat["switches"]} switches for {lat["radio_dropouts"]} radio dropouts)']
