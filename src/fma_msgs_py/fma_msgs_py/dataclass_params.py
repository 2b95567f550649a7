"""A config dataclass built from a flat parameter mapping (the ROS parameters of a node, read
from its YAML files without ROS): the fields named like parameters take their values, the others
keep their defaults."""
from __future__ import annotations

import dataclasses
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
