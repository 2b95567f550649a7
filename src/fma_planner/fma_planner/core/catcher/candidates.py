"""Catching candidates of one planning cycle (P1 §9): catch times, end normals, end thrusts,
and the batch of catching primitives to them.

* **Catch times** discretise the predicted flight between ``now + min_catch_time`` and the
  moment the ball falls below ``min_catch_height``: at most ``max_catch_times``, spaced by at
  least ``min_time_step`` (the controller period), the latest possible catch always included.
* **End normals** (the thrust axis at the catch): a ``normal_grid`` x ``normal_grid`` grid of
  tilts (equal tangent steps up to ``normal_spread_deg``) about the direction opposing the
  ball's velocity at that time; normals further than ``max_end_tilt_deg`` from vertical are
  dropped (the tracking controller cannot hold them).
* **End thrusts**: ``thrust_count`` values from f_min to f_max; end acceleration
  ``a_f = f n + g`` (1.1).
* **End position**: the centre of mass ``net_offset`` behind the ball along the normal, so the
  net's centre meets the ball.
* **End velocity**: zero perpendicular to the ball's velocity, the parallel part free. Per
  catch time the primitive is solved in a frame whose first axis is the ball's velocity
  (P1 §5: the cost is frame-independent), end rows "p, a" on axis 1 and "p, v, a" on axes 2
  and 3; the coefficients are rotated back, so the batch lives in the world frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from fma_planner.core.catcher.ball_model import BallFlight
from fma_planner.core.catcher.config import CatcherConfig
from fma_planner.core.catcher.rotation import rotate_rows
from fma_planner.core.primitives import Primitives, generate


def catch_times(flight: BallFlight, now: float, config: CatcherConfig) -> NDArray[np.float64]:
    """Absolute catch times, latest first; empty when the ball is already too low."""
    start = now + config.min_catch_time
    end = flight.end
    if end < start:
        return np.zeros(0)
    n = config.max_catch_times
    span = end - start
    if n == 1 or span <= 0.0:
        return np.array([end])
    step = span / (n - 1)
    if step < config.min_time_step:
        step = config.min_time_step
        n = int(math.floor(span / step + 1e-9)) + 1
    return end - step * np.arange(n)


def _perpendicular_basis(d: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Two unit vectors (K, 3) completing the unit vectors ``d`` (K, 3) to right-handed
    bases."""
    ref = np.where(np.abs(d[:, 2:3]) < 0.9, np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    e1 = np.cross(ref, d)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(d, e1)
    return e1, e2


def _unit(v: NDArray[np.float64], fallback: NDArray[np.float64]) -> NDArray[np.float64]:
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(norm > 1e-9, v / np.maximum(norm, 1e-300), fallback)


def end_normals(ball_velocity: NDArray[np.float64], config: CatcherConfig) -> NDArray[np.float64]:
    """(K, G*G, 3) unit normals around ``-v_ball`` for ball velocities (K, 3)."""
    centre = _unit(-np.asarray(ball_velocity, dtype=float), np.array([0.0, 0.0, 1.0]))
    e1, e2 = _perpendicular_basis(centre)
    g = config.normal_grid
    tans = (np.tan(np.radians(config.normal_spread_deg)) * np.linspace(-1.0, 1.0, g)
            if g > 1 else np.zeros(1))
    ti, tj = (a.ravel() for a in np.meshgrid(tans, tans, indexing='ij'))
    n = centre[:, None, :] + ti[None, :, None] * e1[:, None, :] + tj[None, :, None] * e2[:, None, :]
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


@dataclass(frozen=True)
class CatchCandidates:
    """The catching primitives of one cycle (world frame) and what defines them."""

    primitives: Primitives               # (N,)
    catch_time: NDArray[np.float64]      # (N,) absolute
    normal: NDArray[np.float64]          # (N, 3) end thrust axis
    thrust: NDArray[np.float64]          # (N,) end mass-normalised thrust
    ball_position: NDArray[np.float64]   # (N, 3) where the ball is at the catch
    ball_velocity: NDArray[np.float64]   # (N, 3)
    enumerated: int                      # times x normals x thrusts before the tilt filter


def build_candidates(now: float, p0: NDArray, v0: NDArray, a0: NDArray, flight: BallFlight,
                     config: CatcherConfig) -> CatchCandidates | None:
    """All catching primitives of the cycle from the vehicle state (p0, v0, a0) at ``now``;
    None when there is no catch time or every normal is too steep."""
    times = catch_times(flight, now, config)
    if times.size == 0:
        return None
    ball_p, ball_v = flight.state(times)                                  # (K, 3)
    normals = end_normals(ball_v, config)                                 # (K, M, 3)
    K, M = normals.shape[:2]
    thrusts = np.linspace(config.f_min, config.f_max, config.thrust_count)
    L = thrusts.size
    enumerated = K * M * L
    upright = normals[..., 2] >= math.cos(math.radians(config.max_end_tilt_deg)) - 1e-12
    if not upright.any():
        return None
    k_idx, m_idx = np.nonzero(upright)
    k = np.repeat(k_idx, L)                                               # catch time per row
    n = np.repeat(normals[k_idx, m_idx], L, axis=0)                       # (N, 3)
    f = np.tile(thrusts, k_idx.size)
    N = k.size
    g = np.asarray(config.gravity, dtype=float)
    pf = ball_p[k] - config.net_offset * n
    af = f[:, None] * n + g
    # frame per catch time: axis 1 along the ball's velocity (R: frame -> world)
    b1 = _unit(ball_v, np.array([0.0, 0.0, -1.0]))
    b2, b3 = _perpendicular_basis(b1)
    R = np.stack([b1, b2, b3], axis=2)                                    # (K, 3, 3)
    Rt = R.transpose(0, 2, 1)

    def start_in_frame(x: NDArray) -> NDArray:                            # shared start state
        return (Rt @ np.asarray(x, dtype=float))[k]

    vel = np.zeros((N, 3))
    vel[:, 0] = np.nan
    T = times[k] - now
    local = generate(start_in_frame(p0), start_in_frame(v0), start_in_frame(a0), T,
                     pos=rotate_rows(R, k, pf, transpose=True), vel=vel,
                     acc=rotate_rows(R, k, af, transpose=True), gravity=config.gravity)
    p0, v0, a0 = (np.broadcast_to(np.asarray(x, dtype=float), (N, 3)) for x in (p0, v0, a0))
    world = Primitives(p0, v0, a0, T, rotate_rows(R, k, local.alpha),
                       rotate_rows(R, k, local.beta), rotate_rows(R, k, local.gamma), g,
                       local.cost)
    return CatchCandidates(primitives=world, catch_time=times[k], normal=n, thrust=f,
                           ball_position=ball_p[k], ball_velocity=ball_v[k],
                           enumerated=enumerated)
