"""Catch detection (P1 §9): does a ball's centre enter a vehicle's net slowly enough?

The net is fixed to the vehicle body: a cylinder about body z whose centre lies
``offset`` (0.18 m in P1 §9, Fig. 1.6) above the centre of mass, of radius ``radius`` and
height ``depth``. A ball is caught when its centre is inside that cylinder and its speed
relative to the net point, ``|v_ball - (v + omega x R r_net)|``, is at most the net's
``catch_speed_limit``. A faster ball is not held (the arena reports it once per entry as
``net_too_fast``). Pure numpy; R maps body to world coordinates.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fma_msgs_py.config import NetConfig


@dataclass(frozen=True)
class NetContact:
    """Where a ball is relative to a net: inside the region, and how fast relative to it."""

    inside: bool
    relative_speed: float              # m/s, ball velocity minus net-point velocity
    local_position: NDArray[np.float64]  # ball centre in net coordinates (body axes, m)

    def caught(self, net: NetConfig) -> bool:
        return self.inside and self.relative_speed <= net.catch_speed_limit


def net_centre(position: ArrayLike, rotation: NDArray[np.float64], net: NetConfig
               ) -> NDArray[np.float64]:
    """World position of the net centre: p + R (0, 0, offset)."""
    return np.asarray(position, dtype=float) + rotation[:, 2] * net.offset


def net_velocity(velocity: ArrayLike, rotation: NDArray[np.float64],
                 body_rates: ArrayLike, net: NetConfig) -> NDArray[np.float64]:
    """World velocity of the net centre: v + R (omega_B x (0, 0, offset))."""
    w = np.asarray(body_rates, dtype=float)
    lever = np.array([w[1] * net.offset, -w[0] * net.offset, 0.0])   # omega x (0, 0, d)
    return np.asarray(velocity, dtype=float) + rotation @ lever


def inside_net(local: NDArray[np.float64], net: NetConfig) -> NDArray[np.bool_]:
    """Whether net-frame point(s) ``local`` (3,) or (N, 3) lie in the net cylinder."""
    local = np.asarray(local, dtype=float)
    radial = np.hypot(local[..., 0], local[..., 1])
    return (radial <= net.radius) & (np.abs(local[..., 2]) <= net.depth / 2)


def net_contact(ball_position: ArrayLike, ball_velocity: ArrayLike, position: ArrayLike,
                rotation: NDArray[np.float64], velocity: ArrayLike, body_rates: ArrayLike,
                net: NetConfig) -> NetContact:
    """Ball relative to the net of a vehicle at ``position`` with attitude ``rotation``,
    world ``velocity`` and body angular velocity ``body_rates``."""
    local = rotation.T @ (np.asarray(ball_position, dtype=float)
                          - net_centre(position, rotation, net))
    rel = np.asarray(ball_velocity, dtype=float) - net_velocity(velocity, rotation, body_rates,
                                                                net)
    return NetContact(inside=bool(inside_net(local, net)),
                      relative_speed=float(np.linalg.norm(rel)), local_position=local)


def reach_radius(net: NetConfig, margin: float = 0.05) -> float:
    """Radius about the centre of mass that holds the net region for any attitude:
    offset + half-diagonal of the cylinder + ``margin``."""
    return net.offset + float(np.hypot(net.radius, net.depth / 2)) + margin


def could_reach(ball_position: ArrayLike, position: ArrayLike, net: NetConfig,
                margin: float = 0.05) -> bool:
    """Cheap pre-test: the ball is within :func:`reach_radius` of the centre of mass."""
    d = np.asarray(ball_position, dtype=float) - np.asarray(position, dtype=float)
    return float(d @ d) <= reach_radius(net, margin) ** 2
