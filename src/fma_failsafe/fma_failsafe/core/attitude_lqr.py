"""Reduced-attitude model about a relaxed hover solution and its LQR (P3 §4.2, §5.3).

Control frame C (3.21): fixed in B, the smallest rotation taking n^B to (0, 0, 1).
State (3.24): xi = (eta_1, eta_2, alpha_1, alpha_2, alpha_3 - n . omega_bar), with
n_des^C = (eta_1, eta_2, eta_3) and omega^C = (alpha_1, alpha_2, alpha_3) (3.22).
Inputs (3.25)-(3.26): the forces of the working propellers are f = f_bar + T u, T mapping
the N_w - 1 inputs so that the total thrust stays fixed (N_w = 1: the single force itself).

Linearisation (3.27), with dn_des^E/dt = 0 and the spin-up term neglected:

* rows 1-2 from (3.23): eta_1' = alpha_bar_3 eta_2 - alpha_2, eta_2' = alpha_1 - alpha_bar_3 eta_1;
* rows 3-5 from (3.3): J_w = I_B^-1 (-K_d (||w|| I + w w^T / ||w||) - [[w]] I_B + [[I_B w + h z]]),
  h = I_P sum s_i; J_f[:, i] = I_B^-1 (r_i x z + z dtau_i/df_i - I_P (w x z) ds_i/df_i);
  A[2:, 2:] = C^CB J_w C^BC, B[2:] = C^CB J_f T.

LQR (continuous, scipy.linalg.solve_continuous_are) with P3's weights: 20 on each of eta_1,
eta_2, 0 on the three rates, R = identity (N^-2). When the rate about n is marginally stable and
costs nothing (no failure: omega_bar = 0), there is no stabilising Riccati solution; then a
small cost ``fallback_rate_cost`` on alpha_3 is added and the design says so.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from fma_failsafe.core.hover_solution import HoverSolution
from fma_failsafe.core.multicopter import Z_B, Multicopter, skew

P3_NORMAL_COST = 20.0
P3_RATE_COST = 0.0


def control_frame(n_body: NDArray[np.float64]) -> NDArray[np.float64]:
    """C^CB: the smallest rotation with C^CB n^B = (0, 0, 1) (3.21)."""
    n = np.asarray(n_body, dtype=float) / np.linalg.norm(n_body)
    axis = np.cross(n, Z_B)
    s, c = float(np.linalg.norm(axis)), float(n @ Z_B)
    if s < 1e-12:
        return np.eye(3)
    return Rotation.from_rotvec(axis / s * np.arctan2(s, c)).as_matrix()


def input_map(n_working: int) -> NDArray[np.float64]:
    """T of (3.25)-(3.26): N_w x (N_w - 1), last force takes minus the sum (N_w = 1: [[1]])."""
    if n_working == 1:
        return np.ones((1, 1))
    return np.vstack([np.eye(n_working - 1), -np.ones((1, n_working - 1))])


@dataclass(frozen=True)
class AttitudeModel:
    """Everything the reduced-attitude controller needs about one hover solution."""

    vehicle: Multicopter
    solution: HoverSolution
    c_cb: NDArray[np.float64]          # C^CB
    input_map: NDArray[np.float64]     # T
    a: NDArray[np.float64]             # (5, 5) of (3.27)
    b: NDArray[np.float64]             # (5, N_w - 1)

    @property
    def spin_rate(self) -> float:
        return self.solution.spin_rate

    def forces_for(self, u: NDArray[np.float64], total: float | None = None) -> NDArray[np.float64]:
        """Working-propeller forces f_bar (scaled to ``total``) + T u."""
        f_bar = self.solution.forces[self.solution.working]
        if total is not None:
            f_bar = f_bar * (total / f_bar.sum())
        return f_bar + self.input_map @ np.atleast_1d(u)

    def derivative(self, xi: NDArray[np.float64], u: NDArray[np.float64]) -> NDArray[np.float64]:
        """Nonlinear xi' (n_des fixed in E), used to check the linearisation."""
        eta = np.array([xi[0], xi[1], np.sqrt(max(1.0 - xi[0] ** 2 - xi[1] ** 2, 0.0))])
        alpha = np.array([xi[2], xi[3], xi[4] + self.spin_rate])
        omega_b = self.c_cb.T @ alpha
        idx = self.solution.working
        omega_dot = self.vehicle.angular_acceleration(self.forces_for(u), idx, omega_b)
        eta_dot = -np.cross(alpha, eta)                                     # (3.23)
        return np.concatenate([eta_dot[:2], self.c_cb @ omega_dot])


def linearise(vehicle: Multicopter, solution: HoverSolution) -> AttitudeModel:
    """A and B of (3.27) about ``solution`` (analytic Jacobians, see the module doc)."""
    idx = solution.working
    c_cb = control_frame(solution.thrust_direction)
    t_map = input_map(len(idx))
    w = solution.omega
    norm = float(np.linalg.norm(w))
    f_bar = solution.forces[idx]
    s_bar = vehicle.air_speeds(f_bar, idx)
    h = vehicle.rotor_inertia * float(s_bar.sum())
    drag = vehicle.drag @ (norm * np.eye(3) + (np.outer(w, w) / norm if norm > 1e-12 else 0.0))
    j_w = vehicle.inertia_inv @ (-drag - skew(w) @ vehicle.inertia
                                 + skew(vehicle.inertia @ w + h * Z_B))
    ds_df = vehicle.spins[idx] / (2.0 * np.sqrt(vehicle.thrust_coefficient * f_bar))
    dtau_df = -vehicle.spins[idx] * vehicle.torque_coefficient / vehicle.thrust_coefficient
    cols = (np.cross(vehicle.positions[idx], Z_B) + np.outer(dtau_df, Z_B)
            - vehicle.rotor_inertia * np.outer(ds_df, np.cross(w, Z_B)))
    j_f = vehicle.inertia_inv @ cols.T
    spin = solution.spin_rate
    a = np.zeros((5, 5))
    a[0, 1], a[0, 3] = spin, -1.0
    a[1, 0], a[1, 2] = -spin, 1.0
    a[2:, 2:] = c_cb @ j_w @ c_cb.T
    b = np.zeros((5, t_map.shape[1]))
    b[2:, :] = c_cb @ j_f @ t_map
    return AttitudeModel(vehicle=vehicle, solution=solution, c_cb=c_cb, input_map=t_map, a=a, b=b)


@dataclass(frozen=True)
class AttitudeDesign:
    """LQR gain u = -K xi for one hover solution, with its closed-loop facts."""

    model: AttitudeModel
    gain: NDArray[np.float64]                 # K, (N_w - 1, 5)
    q: NDArray[np.float64]
    r: NDArray[np.float64]
    controllable_rank: int
    open_loop_eigenvalues: NDArray[np.complex128]
    closed_loop_eigenvalues: NDArray[np.complex128]
    weights_adjusted: bool                    # True: the fallback rate cost was needed

    @property
    def stable(self) -> bool:
        return bool(np.all(self.closed_loop_eigenvalues.real < -STABILITY_MARGIN))


def controllability_rank(a: NDArray[np.float64], b: NDArray[np.float64]) -> int:
    n = a.shape[0]
    blocks = [b]
    for _ in range(n - 1):
        blocks.append(a @ blocks[-1])
    return int(np.linalg.matrix_rank(np.hstack(blocks), tol=1e-8 * max(1.0, np.abs(b).max())))


STABILITY_MARGIN = 1e-6      # 1/s: closed-loop eigenvalues must have real part below -this


def design_lqr(model: AttitudeModel, normal_cost: float = P3_NORMAL_COST,
               rate_cost: float = P3_RATE_COST, fallback_rate_cost: float = 1e-2
               ) -> AttitudeDesign:
    """Continuous LQR on (3.27) with Q = diag(normal, normal, rate x 3), R = I (P3 §5.3)."""
    m = model.b.shape[1]
    r = np.eye(m)
    adjusted = False
    for extra in (0.0, fallback_rate_cost):
        q = np.diag([normal_cost, normal_cost, rate_cost, rate_cost, rate_cost + extra])
        try:
            p = scipy.linalg.solve_continuous_are(model.a, model.b, q, r)
        except (np.linalg.LinAlgError, ValueError):
            adjusted = True
            continue
        gain = np.linalg.solve(r, model.b.T @ p)
        closed = np.linalg.eigvals(model.a - model.b @ gain)
        # a margin, not < 0: an uncontrolled mode (the yaw rate at zero spin) can come out of
        # the solver at -1e-31 on one machine and +1e-31 on another; it is not stabilised
        if np.all(closed.real < -STABILITY_MARGIN):
            break
        adjusted = True
    else:
        raise ValueError(f'no stabilising attitude controller for failure set '
                         f'{list(model.solution.failed)}')
    return AttitudeDesign(model=model, gain=gain, q=q, r=r,
                          controllable_rank=controllability_rank(model.a, model.b),
                          open_loop_eigenvalues=np.linalg.eigvals(model.a),
                          closed_loop_eigenvalues=closed, weights_adjusted=adjusted and extra > 0)
