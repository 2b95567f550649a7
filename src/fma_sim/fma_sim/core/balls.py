"""Ball flight (P1 §9): a point mass under gravity and quadratic air drag.

The ball's equation of motion, in world coordinates with z up::

    dp/dt = v,    dv/dt = g - k |v| v,    g = (0, 0, -9.81),  k = drag / mass  (1/m)

P1 §9 models the ball this way for its prediction but gives no drag value; the project's
default (``fma_msgs_py.config.BallConfig``) is 1/2 rho C_d A / m for a 30 g, 35 mm-radius
ball: k = 0.037 1/m, i.e. 2.3 m/s^2 of deceleration at 8 m/s.

The arena applies :func:`drag_force` to each ball's MuJoCo body every physics step;
:func:`integrate_flight` is an independent reference (scipy's adaptive RK45) used by the
thrower to aim and by tests to check the MuJoCo flight. A ball moves through the states
of :class:`BallPhase`.
"""
from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp


class BallPhase(enum.Enum):
    """Where a ball is in its life: out of play, flying, in a net, or on the floor."""

    PARKED = 'parked'      # out of the arena, held still, not published
    FLYING = 'flying'      # thrown, not yet caught or landed
    CAUGHT = 'caught'      # attached to a vehicle's net
    LANDED = 'landed'      # touched the floor (a miss); left to roll and rest


def drag_acceleration(velocity: ArrayLike, drag_per_mass: float) -> NDArray[np.float64]:
    """-k |v| v for one velocity (3,) or a batch (N, 3)."""
    v = np.asarray(velocity, dtype=float)
    speed = np.linalg.norm(v, axis=-1, keepdims=True)
    return -drag_per_mass * speed * v


def drag_force(velocity: ArrayLike, drag_coefficient: float) -> NDArray[np.float64]:
    """Quadratic drag force (N) -c |v| v of a ball with drag coefficient c (kg/m)."""
    return drag_acceleration(velocity, drag_coefficient)


def flight_derivative(state: NDArray[np.float64], drag_per_mass: float,
                      gravity: float = 9.81) -> NDArray[np.float64]:
    """d/dt of the stacked state [p, v] (6,) of the point-mass model."""
    v = state[3:6]
    a = drag_acceleration(v, drag_per_mass)
    a[2] -= gravity
    return np.concatenate([v, a])


@dataclass(frozen=True)
class Flight:
    """A sampled flight: ``times`` (M,), ``positions`` and ``velocities`` (M, 3)."""

    times: NDArray[np.float64]
    positions: NDArray[np.float64]
    velocities: NDArray[np.float64]
    landed: bool                 # the flight reached the floor height before t_max

    def at(self, t: float | ArrayLike) -> NDArray[np.float64]:
        """Position at time(s) ``t`` (linear interpolation of the dense samples)."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.times, self.positions[:, i]) for i in range(3)],
                        axis=-1)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])


def integrate_flight(position: ArrayLike, velocity: ArrayLike, drag_per_mass: float,
                     gravity: float = 9.81, t_max: float = 5.0, floor_z: float = 0.0,
                     sample_dt: float = 0.005, rtol: float = 1e-9,
                     atol: float = 1e-10) -> Flight:
    """Integrate the point-mass model from ``position``/``velocity`` until the ball's
    centre reaches ``floor_z`` (pass floor height + radius) or ``t_max``; samples every
    ``sample_dt`` plus the landing instant."""
    y0 = np.concatenate([np.asarray(position, dtype=float), np.asarray(velocity, dtype=float)])
    if not np.all(np.isfinite(y0)):
        raise ValueError(f'ball state must be finite, got p={position}, v={velocity}')

    def hit_floor(_t: float, y: NDArray[np.float64]) -> float:
        return y[2] - floor_z
    hit_floor.terminal = True
    hit_floor.direction = -1

    times = np.arange(0.0, t_max + 1e-12, sample_dt)
    if y0[2] <= floor_z:
        return Flight(times[:1], y0[None, :3], y0[None, 3:], landed=True)
    sol = solve_ivp(lambda _t, y: flight_derivative(y, drag_per_mass, gravity), (0.0, t_max),
                    y0, method='RK45', t_eval=times, events=hit_floor, rtol=rtol, atol=atol,
                    dense_output=True)
    t, y = sol.t, sol.y
    landed = bool(sol.t_events[0].size)
    if landed:
        t_land = float(sol.t_events[0][0])
        keep = t < t_land
        t = np.append(t[keep], t_land)
        y = np.column_stack([y[:, keep], sol.sol(t_land)])
    return Flight(times=t, positions=y[:3].T.copy(), velocities=y[3:].T.copy(), landed=landed)
