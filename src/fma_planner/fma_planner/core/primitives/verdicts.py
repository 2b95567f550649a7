"""Verdict codes of the primitive tests (a leaf: the numpy code, the numba kernels and the
callers share them). Plain ints for the kernels, enums for everyone else."""
from __future__ import annotations

from enum import IntEnum, IntFlag

FEASIBLE, INDETERMINABLE, INFEASIBLE = 0, 1, 2          # InputFeasibility values
UNDECIDED = 3                                           # a section that needs splitting
THRUST_HIGH, THRUST_LOW, BODY_RATE = 1, 2, 4            # InfeasibilityReason flags


class InputFeasibility(IntEnum):
    """Verdict of the input test; INDETERMINABLE must be treated like INFEASIBLE."""

    FEASIBLE = FEASIBLE
    INDETERMINABLE = INDETERMINABLE
    INFEASIBLE = INFEASIBLE


class InfeasibilityReason(IntFlag):
    """Why a primitive is not feasible: for INFEASIBLE the violated limit(s), for
    INDETERMINABLE the bounds that could not be proven on the deciding section."""

    NONE = 0
    THRUST_HIGH = THRUST_HIGH
    THRUST_LOW = THRUST_LOW
    BODY_RATE = BODY_RATE
