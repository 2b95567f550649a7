"""Config dataclasses and node parameters, declared once: a core's config fields made with
:func:`param` carry the description and range a node declares (:func:`declare_dataclass`, the
only function here that needs ROS, imported lazily); :func:`dataclass_from_params` builds the
same dataclass from a flat parameter mapping (a node's YAML values read without ROS)."""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, TypeVar

T = TypeVar('T')


def dataclass_from_params(cls: type[T], params: Mapping[str, Any], prefix: str = '',
                          **extra: Any) -> T:
    """``cls`` from the entries of ``params`` named ``prefix + field`` (lists become tuples);
    ``extra`` fields override them."""
    names = {f.name for f in dataclasses.fields(cls)}
    values = {n: params[prefix + n] for n in names if prefix + n in params}
    values = {n: tuple(v) if isinstance(v, list) else v for n, v in values.items()}
    return cls(**(values | extra))


def param(default: Any, description: str, *, minimum: float | None = None,
          maximum: float | None = None, length: int | None = None, degrees: bool = False) -> Any:
    """A config dataclass field that is also a node parameter: its default, the description and
    range the node declares (``length``: a fixed-length number list; ``degrees``: an angle in
    radians declared in degrees as ``<name>_deg``, the range in degrees)."""
    return dataclasses.field(default=default, metadata={
        'description': description, 'minimum': minimum, 'maximum': maximum, 'length': length,
        'degrees': degrees})


def declare_dataclass(node: Any, cls: type[T], prefix: str = '', **fixed: Any) -> T:
    """Declare every field of ``cls`` made with :func:`param` as the node parameter
    ``prefix + name`` (description and range from the field) and build ``cls`` from the values
    (``fixed`` fields are not declared). A bad value or a ``ValueError`` of ``cls`` becomes a
    one-line :class:`~fma_msgs_py.node_process.ParameterError` naming the parameter."""
    from fma_msgs_py.node_process import ParameterError, declare
    values: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        meta = f.metadata
        if f.name in fixed or 'description' not in meta:
            continue
        name = prefix + f.name
        if isinstance(f.default, tuple):
            raw = declare(node, name, [float(v) for v in f.default], meta['description'])
            value = tuple(float(v) for v in raw)
            if (meta['length'] is not None and len(value) != meta['length']) \
                    or not all(map(math.isfinite, value)):
                raise ParameterError(f'parameter {node.get_name()}.{name}: expected '
                                     f'{meta["length"] or "some"} finite numbers, got {list(raw)}')
        elif meta['degrees']:
            value = math.radians(declare(node, name + '_deg', math.degrees(f.default),
                                         meta['description'], minimum=meta['minimum'],
                                         maximum=meta['maximum']))
        else:
            value = declare(node, name, f.default, meta['description'],
                            minimum=meta['minimum'], maximum=meta['maximum'])
        values[f.name] = value
    try:
        return cls(**values, **fixed)
    except ValueError as exc:
        raise ParameterError(str(exc)) from None
