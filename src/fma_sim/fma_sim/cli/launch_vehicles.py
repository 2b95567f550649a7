"""Per-vehicle node groups of ``fma launch``: one copy of each node per vehicle, namespaced.

A launch file's ``per_vehicle:`` list holds node entries like ``nodes:``; the launcher starts
each of them once for every vehicle, in the vehicle's namespace (``/cf2/controller``), so one
parameter file serves the fleet through ``/**/controller:`` and ``/cf2/controller:`` keys.
The vehicles are those of the world file (launch key ``world:`` or ``fma launch --world``),
or the ``--vehicles`` list / launch key ``vehicles:`` (which must be vehicles of the world
when one is given).

Substitutions in every node's ``args``: ``$(world)`` the world file (absolute path),
``$(vehicles)`` the vehicle list as a ROS string array (``[cf1,cf2]``); in per-vehicle
nodes also ``$(vehicle)``. E.g. ``-p arena:world_file:=$(world)``, ``-p mocap:vehicles:=$(vehicles)``,
``-r /$(vehicle)/cmd:=/$(vehicle)/nominal/cmd``.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable, Sequence

from fma_msgs_py.config import ConfigError, load_world

SUBSTITUTION_RE = re.compile(r'\$\(([^)]*)\)')
VEHICLE_NAME_RE = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')
KNOWN = ('world', 'vehicles', 'vehicle')


def world_vehicles(world: Path) -> list[str]:
    """The vehicle names of a world file (the file is fully validated)."""
    return load_world(world).vehicle_names


def fleet(world: Path | None, vehicles: Sequence[str] | None, origin: str) -> list[str]:
    """The vehicles to expand for: ``vehicles`` (checked against the world) or the world's."""
    if vehicles:
        bad = [v for v in vehicles if not VEHICLE_NAME_RE.match(v)]
        if bad:
            raise ConfigError(f'{origin}: --vehicles: {bad[0]!r} is not a vehicle name')
        dup = sorted({v for v in vehicles if list(vehicles).count(v) > 1})
        if dup:
            raise ConfigError(f'{origin}: --vehicles: {", ".join(dup)} given twice')
        if world is not None:
            known = world_vehicles(world)
            unknown = [v for v in vehicles if v not in known]
            if unknown:
                raise ConfigError(f'{origin}: --vehicles: {", ".join(unknown)} not in '
                                  f'{world} (it has {", ".join(known)})')
        return list(vehicles)
    if world is None:
        raise ConfigError(f'{origin}: per_vehicle: needs the vehicles: give world: in the '
                          f'launch file, --world FILE or --vehicles V ...')
    return world_vehicles(world)


def substitute(args: Iterable[str], values: dict[str, str], where: str) -> tuple[str, ...]:
    """Replace ``$(name)`` in every argument; an unknown or unavailable name is an error."""
    def one(match: re.Match) -> str:
        name = match.group(1).strip()
        if name not in KNOWN:
            raise ConfigError(f'{where}: unknown substitution $({name}) (known: '
                              f'{", ".join(f"$({k})" for k in KNOWN)})')
        if name not in values:
            why = ('only in per_vehicle nodes' if name == 'vehicle' else
                   'no world file (world: or --world)' if name == 'world' else
                   'no vehicles (world:, --world or --vehicles)')
            raise ConfigError(f'{where}: $({name}) is not available here ({why})')
        return values[name]

    return tuple(SUBSTITUTION_RE.sub(one, a) for a in args)


def ros_string_array(names: Sequence[str]) -> str:
    """``['cf1', 'cf2']`` -> ``[cf1,cf2]`` (the ``-p name:=value`` YAML form)."""
    return '[' + ','.join(names) + ']'
