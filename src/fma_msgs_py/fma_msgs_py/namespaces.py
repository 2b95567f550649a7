"""Per-vehicle node namespaces: a node in ``/<vehicle>`` works on that vehicle by default.

A fleet runs one copy of each per-vehicle node (estimator, controller, mission, failsafes)
per vehicle, each in the vehicle's namespace (``/cf2/controller``). Topic names stay
absolute (``/cf2/cmd``), so the namespace only names the node; the node's ``vehicle``
parameter defaults to the namespace, and one parameter file serves the whole fleet
(``/**/controller:`` for every vehicle, ``/cf2/controller:`` for one). At the root
namespace the default stays ``cf1``, as before.
"""
from __future__ import annotations

import re
from typing import Any

ROOT_DEFAULT_VEHICLE = 'cf1'
_VEHICLE_RE = re.compile(r'^[A-Za-z][A-Za-z0-9_]*$')


def vehicle_from_namespace(namespace: str, default: str = ROOT_DEFAULT_VEHICLE) -> str:
    """The vehicle a node's namespace names: ``'/cf2'`` -> ``'cf2'``, ``'/'`` -> ``default``.

    Only the last segment counts (``/arena1/cf2`` -> ``cf2``); a segment that is not a vehicle
    name (it must start with a letter) gives ``default``.
    """
    last = namespace.rstrip('/').rsplit('/', 1)[-1]
    return last if _VEHICLE_RE.match(last) else default


def declare_vehicle(node: Any, description: str) -> str:
    """Declare the node's ``vehicle`` parameter with its namespace as the default."""
    from fma_msgs_py.node_process import declare

    return declare(node, 'vehicle', vehicle_from_namespace(node.get_namespace()),
                   f'{description} (default: the node namespace, {ROOT_DEFAULT_VEHICLE} at /)')
