"""Motion primitives of P1 (Mueller, Hehn, D'Andrea 2015): closed-form jerk-minimal
trajectories in batches, the recursive input-feasibility test, exact plane/box position tests
and the rest-to-rest guarantee. ROS-free. One module per concern, each with its numpy reference
beside its numba kernel: :mod:`.generation`, :mod:`.input_feasibility`,
:mod:`.position_feasibility`; shared leaves :mod:`.polynomials`, :mod:`.verdicts`, :mod:`.jit`;
the model in :mod:`.primitive`.

    >>> from fma_planner.core.primitives import generate, InputFeasibility
    >>> P = generate(p0=(0, 0, 1), v0=(0, 0, 0), a0=(0, 0, 0), T=2.0, pos=(1, 0, 1),
    ...              vel=(0, 0, 0), acc=(0, 0, 0))
    >>> int(P.input_feasibility(5.0, 25.0, 20.0)[0]) == InputFeasibility.FEASIBLE
    True
"""
from fma_planner.core.primitives.generation import generate
from fma_planner.core.primitives.input_feasibility import input_feasibility
from fma_planner.core.primitives.polynomials import polynomial_range
from fma_planner.core.primitives.position_feasibility import box_feasible, plane_feasible
from fma_planner.core.primitives.primitive import DEFAULT_GRAVITY, Primitives
from fma_planner.core.primitives.rest_to_rest import (RestToRestBound, guaranteed_end_time,
                                                       peak_speed)
from fma_planner.core.primitives.sampling import to_trajectory
from fma_planner.core.primitives.verdicts import InfeasibilityReason, InputFeasibility

__all__ = ['DEFAULT_GRAVITY', 'InfeasibilityReason', 'InputFeasibility', 'Primitives',
           'RestToRestBound', 'box_feasible', 'generate', 'guaranteed_end_time',
           'input_feasibility', 'peak_speed', 'plane_feasible', 'polynomial_range',
           'to_trajectory']
