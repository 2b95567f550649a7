"""Faults of the arena as parameter changes of the nodes that own them (pure Python, no rclpy).

A :class:`Fault` names the node and the parameter values that start it; :func:`plan_fault`
builds it from the command-line / scenario arguments and the node's current parameters, and
also returns the values that undo it (the previous ones). ``fma inject`` and ``fma scenario``
both go through here, so a scenario's fault is exactly the command-line one.

Owners (see README "Faults while flying"): mocap ``occluded`` / ``outage`` /
``dropout_probability``; radio ``<channel>_down`` / ``<channel>_loss_probability``; arena
``propeller_failures`` (``'<vehicle>:<propeller>'``, the complete set); uwb ``outage``.

A fault with a duration is a *window* the owner times itself (:mod:`fma_sim.core.fault_windows`):
:meth:`Fault.window_values` appends ``'<target>@<from>..<until>'`` to the owner's ``*_windows``
parameter in one SetParameters call, and the owner applies it per frame / slot / step at the
exact sim times, in lockstep and live alike. Without a duration the fault is the plain
parameter change above (``start``; ``restore`` undoes it).

With vehicles named, every fault hits those vehicles only: mocap-outage occludes them,
mocap-loss sets their own ``dropout_bodies`` entries, radio faults their
``<channel>_down_vehicles`` / ``<channel>_loss_vehicles``; the other vehicles fly on.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from fma_sim.core.body_values import format_body_probabilities, parse_body_probabilities
from fma_sim.core.fault_windows import ALL, OPEN_END_NS, FaultWindow, add_windows, to_ns

MOCAP, RADIO, ARENA, UWB = 'mocap', 'radio', 'arena', 'uwb'
CHANNELS = ('command', 'data')

# fault name -> (owning node, one-line help)
FAULTS: dict[str, tuple[str, str]] = {
    'mocap-dropout': (MOCAP, 'hide vehicles/balls from the motion capture (occlusion)'),
    'mocap-outage': (MOCAP, 'the whole motion-capture system stops (all bodies; with '
                            '--vehicle only those)'),
    'mocap-loss': (MOCAP, 'random mocap frame dropouts with a probability (all bodies or '
                          '--vehicle)'),
    'radio-dropout': (RADIO, 'radio channel(s) down: nothing arrives (all vehicles or '
                             '--vehicle)'),
    'radio-loss': (RADIO, 'radio packets lost with a probability (all vehicles or --vehicle)'),
    'propeller-failure': (ARENA, 'vehicle loses propellers (1 front, 2 left, 3 rear, 4 right)'),
    'propeller-restore': (ARENA, 'give a vehicle (or every vehicle) its propellers back'),
    'uwb-outage': (UWB, 'the UWB radios stop ranging (all tags or --vehicle)'),
}

# the parameters each plan needs to read first
READS: dict[str, tuple[str, ...]] = {
    MOCAP: ('vehicles', 'points', 'occluded', 'outage', 'dropout_probability', 'dropout_bodies',
            'outage_windows', 'loss_windows'),
    RADIO: ('vehicles',) + tuple(f'{c}_{f}' for c in CHANNELS for f in (
        'down', 'loss_probability', 'down_vehicles', 'loss_vehicles', 'down_windows',
        'loss_windows')),
    ARENA: ('propeller_failures', 'propeller_failure_windows'),
    UWB: ('vehicles', 'outage', 'outage_windows'),
}
# a window's parameter -> its (target, value) entries; see Fault.windows
Targets = tuple[tuple[str, 'float | None'], ...]


class FaultError(ValueError):
    """Arguments that do not describe a valid fault; the message says why."""


@dataclass(frozen=True)
class Fault:
    """Parameter values on ``node`` that start a fault, and those that end it."""

    name: str
    node: str
    start: dict[str, Any]
    restore: dict[str, Any]
    vehicles: tuple[str, ...] = ()
    details: dict[str, str] = field(default_factory=dict)
    windows: dict[str, Targets] = field(default_factory=dict)   # parameter -> (target, value)
    current: dict[str, Any] = field(default_factory=dict)       # the owner's values read

    def window_values(self, start: float, end: float, now: float) -> dict[str, list[str]]:
        """The owner's ``*_windows`` parameters with this fault's window ``[start, end)`` (sim s;
        ``end`` may be inf) added and the windows ended before ``now`` dropped: one
        SetParameters call."""
        if not self.windows:
            raise FaultError(f'{self.name} has no window (it takes no --duration)')
        end_ns = to_ns(end) if end < float('inf') else OPEN_END_NS    # inf: until changed
        return {param: add_windows(_string_list(self.current.get(param)),
                                   [FaultWindow(t, to_ns(start), end_ns, v) for t, v in targets],
                                   now)
                for param, targets in self.windows.items()}

    @property
    def kind(self) -> str:
        """Event kind: ``mocap-dropout`` -> ``mocap_dropout``."""
        return self.name.replace('-', '_')

    def describe(self) -> str:
        values = ', '.join(f'{k} = {v!r}' for k, v in self.start.items())
        return f'{self.name}: /{self.node} {values}'


def check_window(duration: float | None, start_in: float) -> None:
    """Raise :class:`FaultError` for a negative/NaN duration or start offset."""
    if duration is not None and not duration >= 0.0:
        raise FaultError(f'--duration must be >= 0 seconds, got {duration:g}')
    if not start_in >= 0.0:
        raise FaultError(f'--start-in must be >= 0 seconds, got {start_in:g}')


def _check_probability(p: float | None) -> float:
    if p is None:
        raise FaultError('--probability is required (a number in [0, 1])')
    if not 0.0 <= p <= 1.0:
        raise FaultError(f'--probability must be in [0, 1], got {p:g}')
    return float(p)


def _string_list(value: Any) -> list[str]:
    return [str(v) for v in (value or []) if str(v)]


def _check_known(names: list[str], known: list[str], what: str) -> None:
    if not names:
        raise FaultError(f'give at least one --vehicle (known: {", ".join(known) or "none"})')
    unknown = [n for n in names if n not in known]
    if unknown:
        raise FaultError(f'unknown vehicle {", ".join(map(repr, unknown))} '
                         f'({what}: {", ".join(known) or "none"})')


def _channels(channel: str) -> tuple[str, ...]:
    if channel == 'both':
        return CHANNELS
    if channel not in CHANNELS:
        raise FaultError(f"--channel must be command, data or both, got {channel!r}")
    return (channel,)


def _as_param_list(names: list[str]) -> list[str]:
    """A string array the nodes accept: ``['']`` means nobody / none (as in parameter files)."""
    return sorted(names) or ['']


def _plan_mocap(name: str, node: str, current: dict[str, Any], vehicles: list[str],
                probability: float | None) -> Fault:
    known = _string_list(current.get('vehicles')) + _string_list(current.get('points'))
    if name == 'mocap-outage' and not vehicles:
        return Fault(name, node, {'outage': True}, {'outage': bool(current.get('outage'))})
    if name == 'mocap-loss' and not vehicles:
        p = _check_probability(probability)
        return Fault(name, node, {'dropout_probability': p},
                     {'dropout_probability': float(current.get('dropout_probability') or 0.0)},
                     details={'probability': f'{p:g}'})
    _check_known(vehicles, known, 'mocap tracks')
    if name == 'mocap-loss':        # these bodies' own probability
        p = _check_probability(probability)
        before = _string_list(current.get('dropout_bodies'))
        after = {**_body_values(before, known, 'dropout_bodies'), **{v: p for v in vehicles}}
        return Fault(name, node, {'dropout_bodies': format_body_probabilities(after)},
                     {'dropout_bodies': before or ['']}, tuple(vehicles),
                     {'probability': f'{p:g}'})
    before = _string_list(current.get('occluded'))    # dropout / outage of these bodies
    after = sorted(set(before) | set(vehicles))
    return Fault(name, node, {'occluded': _as_param_list(after)},
                 {'occluded': _as_param_list(before)}, tuple(vehicles))


def _body_values(entries: list[str], known: list[str], what: str) -> dict[str, float]:
    try:
        return parse_body_probabilities(entries, known, what)
    except ValueError as exc:
        raise FaultError(f'the node reports an unusable {what}: {exc}') from None


def _plan_radio(name: str, node: str, current: dict[str, Any], vehicles: list[str],
                probability: float | None, channel: str) -> Fault:
    chans = _channels(channel)
    p = _check_probability(probability) if name == 'radio-loss' else None
    details = {'channel': channel, **({'probability': f'{p:g}'} if p is not None else {})}
    if not vehicles:               # the channel settings shared by every vehicle's link
        if name == 'radio-dropout':
            start = {f'{c}_down': True for c in chans}
            restore = {f'{c}_down': bool(current.get(f'{c}_down')) for c in chans}
        else:
            start = {f'{c}_loss_probability': p for c in chans}
            restore = {f'{c}_loss_probability': float(current.get(f'{c}_loss_probability')
                                                      or 0.0) for c in chans}
        return Fault(name, node, start, restore, (), details)
    served = _string_list(current.get('vehicles'))
    _check_known(vehicles, served, 'the radio serves')
    start, restore = {}, {}
    for c in chans:
        if name == 'radio-dropout':
            key = f'{c}_down_vehicles'
            before = _string_list(current.get(key))
            start[key] = _as_param_list(sorted(set(before) | set(vehicles)))
        else:
            key = f'{c}_loss_vehicles'
            before = _string_list(current.get(key))
            after = {**_body_values(before, served, key), **{v: p for v in vehicles}}
            start[key] = format_body_probabilities(after)
        restore[key] = before or ['']
    return Fault(name, node, start, restore, tuple(vehicles), details)


def plan_fault(name: str, current: dict[str, Any], vehicles: list[str] | None = None,
               probability: float | None = None, channel: str = 'command',
               props: list[int] | None = None, propeller_counts: dict[str, int] | None = None
               ) -> Fault:
    """The :class:`Fault` ``name`` given the owning node's ``current`` parameters.

    ``current`` holds the :data:`READS` parameters of the owner; ``propeller_counts``
    (vehicle -> number of propellers) validates propeller-failure (default 4 each for the
    vehicles in ``current['vehicles']`` or those named in the failures).
    """
    if name not in FAULTS:
        raise FaultError(f'unknown fault {name!r} (known: {", ".join(FAULTS)})')
    node = FAULTS[name][0]
    vehicles = list(vehicles or [])
    if name in ('mocap-dropout', 'mocap-outage', 'mocap-loss'):
        fault = _plan_mocap(name, node, current, vehicles, probability)
    elif name in ('radio-dropout', 'radio-loss'):
        fault = _plan_radio(name, node, current, vehicles, probability, channel)
    elif name == 'uwb-outage':
        fault = _plan_uwb(name, node, current, vehicles)
    else:
        fault = _plan_propellers(name, node, current, vehicles, props, propeller_counts)
    return replace(fault, current=dict(current),
                   windows=_window_targets(fault, probability, channel, props))


def _window_targets(fault: Fault, probability: float | None, channel: str,
                    props: list[int] | None) -> dict[str, Targets]:
    """The owner's window parameters for ``fault`` and the entries it adds to them."""
    who = fault.vehicles or (ALL,)
    name = fault.name
    if name in ('mocap-dropout', 'mocap-outage', 'uwb-outage'):
        return {'outage_windows': tuple((v, None) for v in who)}
    if name == 'mocap-loss':
        return {'loss_windows': tuple((v, float(probability)) for v in who)}
    if name == 'radio-dropout':
        return {f'{c}_down_windows': tuple((v, None) for v in who) for c in _channels(channel)}
    if name == 'radio-loss':
        return {f'{c}_loss_windows': tuple((v, float(probability)) for v in who)
                for c in _channels(channel)}
    if name == 'propeller-failure':
        return {'propeller_failure_windows': tuple((f'{fault.vehicles[0]}:{p}', None)
                                                   for p in sorted(set(props or [])))}
    return {}                                            # propeller-restore: no window


def _plan_uwb(name: str, node: str, current: dict[str, Any], vehicles: list[str]) -> Fault:
    if not vehicles:
        return Fault(name, node, {'outage': True}, {'outage': bool(current.get('outage'))})
    _check_known(vehicles, _string_list(current.get('vehicles')), 'uwb tags')
    return Fault(name, node, {}, {}, tuple(vehicles))    # a window only (no per-tag switch)


def _plan_propellers(name: str, node: str, current: dict[str, Any], vehicles: list[str],
                     props: list[int] | None, propeller_counts: dict[str, int] | None) -> Fault:
    # propeller failures
    before = _string_list(current.get('propeller_failures'))
    counts = dict(propeller_counts or {})
    if counts:
        known = list(counts)
        if name == 'propeller-failure' or vehicles:
            _check_known(vehicles, known, 'the arena has')
    if name == 'propeller-restore':       # the static set and the windows of those vehicles
        after = [e for e in before if vehicles and e.split(':')[0] not in vehicles]
        windows = _string_list(current.get('propeller_failure_windows'))
        kept = [w for w in windows if vehicles and w.split(':')[0] not in vehicles]
        start = {'propeller_failures': _as_param_list(after)}
        if kept != windows:
            start['propeller_failure_windows'] = kept or ['']
        return Fault(name, node, start, {'propeller_failures': _as_param_list(before)},
                     tuple(vehicles))
    if len(vehicles) != 1:
        raise FaultError('propeller-failure takes exactly one --vehicle')
    vehicle = vehicles[0]
    if not props:
        raise FaultError('give the lost propellers with --props, e.g. --props 1 or --props 1 3')
    n = counts.get(vehicle, 4)
    bad = [p for p in props if not 1 <= p <= n]
    if bad:
        raise FaultError(f'--props {bad}: {vehicle} has propellers 1..{n}')
    lost = {int(e.split(':')[1]) for e in before if e.split(':')[0] == vehicle} | set(props)
    if len(lost) >= n:
        raise FaultError(f'{vehicle} cannot lose all {n} propellers (lost: {sorted(lost)})')
    after = sorted(set(before) | {f'{vehicle}:{p}' for p in props})
    return Fault(name, node, {'propeller_failures': _as_param_list(after)},
                 {'propeller_failures': _as_param_list(before)}, (vehicle,),
                 {'props': ','.join(map(str, sorted(set(props))))})


def check_arguments(name: Any, vehicles: Any = None, probability: Any = None,
                    channel: Any = 'command', props: Any = None, duration: Any = None,
                    start_in: Any = 0.0) -> None:
    """Everything about a fault that can be checked without asking a node (raises
    :class:`FaultError`): the name, the vehicle names, a finite probability in [0, 1], the
    channel, propeller numbers >= 1, a finite duration and start offset >= 0. ``fma inject``
    and scenario files call it before any node is contacted."""
    import math

    if not isinstance(name, str) or name not in FAULTS:
        raise FaultError(f'unknown fault {name!r} (known: {", ".join(FAULTS)})')
    for what, value in (('--duration', duration), ('--start-in', start_in)):
        if value is None and what == '--duration':
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value) or value < 0:
            raise FaultError(f'{what} must be a finite number of seconds >= 0, got {value!r}')
    if name == 'propeller-restore' and duration is not None:
        raise FaultError('propeller-restore takes no --duration (a propeller-failure with '
                         '--duration ends by itself)')
    if vehicles is not None and (not isinstance(vehicles, (list, tuple)) or not all(
            isinstance(v, str) and v for v in vehicles)):
        raise FaultError(f'--vehicle must be vehicle names, got {vehicles!r}')
    if probability is not None or name in ('mocap-loss', 'radio-loss'):
        if isinstance(probability, bool) or not isinstance(probability, (int, float)) or \
                not 0.0 <= probability <= 1.0:
            raise FaultError(f'--probability must be in [0, 1], got {probability!r}')
    if name.startswith('radio') and channel not in (*CHANNELS, 'both'):
        raise FaultError(f"--channel must be command, data or both, got {channel!r}")
    if props is not None or name == 'propeller-failure':
        if not isinstance(props, (list, tuple)) or not props or not all(
                isinstance(p, int) and not isinstance(p, bool) and 1 <= p <= 8 for p in props):
            raise FaultError(f'--props must be propeller numbers 1..8 (1 front, 2 left, 3 rear, '
                             f'4 right), got {props!r}')
