"""Relaxed hover solutions of a multicopter (P3 §3): constant body rate and propeller speeds.

Unknowns: the forces of the working propellers and the body rate omega^B. Conditions:

* total thrust (3.15): sum f = m ||g|| ||omega|| / |z_B . omega|  (sum f = m g at omega = 0),
* zero angular acceleration (3.17) (see :mod:`fma_failsafe.core.multicopter`),
* attitude (3.16): omega parallel to gravity; it only fixes the attitude, not the unknowns.

That leaves N_working - 1 free parameters, chosen by the least total mechanical power (3.7)
as P3 §5.2 does. Solved with SLSQP from a handful of starting rates (both spin directions,
tilted and untilted), the conventional hover (omega = 0) tried as one more candidate; the
feasible solution of least power wins. With one working propeller the problem is square and is
solved by Powell's hybrid (Newton-type) method from the same starts. The hover circle radius is (3.19).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize, root

from fma_failsafe.core.multicopter import Z_B, Multicopter

_RESIDUAL_TOL = 1e-6


class NoHoverSolution(ValueError):
    """No relaxed hover solution was found for this failure set."""


@dataclass(frozen=True)
class HoverSolution:
    """One relaxed hover solution (body frame B, SI units)."""

    failed: tuple[int, ...]                   # lost propellers, 1-based
    forces: NDArray[np.float64]               # (N,) f_i, 0 for lost propellers
    air_speeds: NDArray[np.float64]           # (N,) s_i = Omega_i + r (what makes thrust)
    speeds: NDArray[np.float64]               # (N,) body-relative Omega_i (what an ESC controls)
    omega: NDArray[np.float64]                # omega_bar_BE^B, rad/s
    power: float                              # P_Sigma, W (3.7)
    thrust_direction: NDArray[np.float64]     # n^B: unit, along omega, positive z_B component
    hover_radius: float                       # r_hvr, m (3.19)
    residual: float                           # max |constraint| at the solution

    @property
    def working(self) -> NDArray[np.intp]:
        return np.flatnonzero([i + 1 not in self.failed for i in range(len(self.forces))])

    @property
    def total_thrust(self) -> float:
        return float(self.forces.sum())

    @property
    def spin_rate(self) -> float:
        """n . omega_bar: the rate about the thrust direction (state offset of (3.24))."""
        return float(self.thrust_direction @ self.omega)

    @property
    def period(self) -> float:
        """T_hvr = 2 pi / ||omega_bar|| (inf for the conventional hover)."""
        w = float(np.linalg.norm(self.omega))
        return 2 * math.pi / w if w > 1e-9 else math.inf

    @property
    def thrust_axis_cosine(self) -> float:
        """z_B . n, the constant factor of (3.20)."""
        return float(self.thrust_direction[2])

    def reported_speeds(self, spins: NDArray[np.float64]) -> NDArray[np.float64]:
        """P3's sign-flipped speeds (e.g. {-Omega_1, Omega_2, -Omega_3, Omega_4}, §5.2)."""
        return spins * self.speeds


def _unpack(x: NDArray[np.float64], n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    return x[:n], x[n:]


def _constraints(vehicle: Multicopter, idx: NDArray[np.intp], x: NDArray[np.float64],
                 conventional: bool) -> NDArray[np.float64]:
    """Residuals of (3.15) and (3.17), scaled to comparable magnitudes."""
    forces, omega = _unpack(x, len(idx))
    weight = vehicle.mass * vehicle.gravity
    if conventional:
        thrust = forces.sum() - weight
    else:
        norm = max(float(np.linalg.norm(omega)), 1e-9)
        thrust = forces.sum() * abs(omega[2]) / norm - weight
    accel = vehicle.angular_acceleration(forces, idx, omega) * 1e-2
    return np.concatenate([[thrust], accel])


def _starts(vehicle: Multicopter, n_working: int) -> list[NDArray[np.float64]]:
    weight = vehicle.mass * vehicle.gravity
    rates = [np.array([a, b, c]) for c in (25.0, -25.0)
             for a, b in ((0.0, 0.0), (15.0, 0.0), (-15.0, 0.0), (0.0, 15.0), (0.0, -15.0))]
    f0 = np.full(n_working, 1.2 * weight / n_working)
    return [np.concatenate([f0, w]) for w in rates]


def _solve_from(vehicle: Multicopter, idx: NDArray[np.intp], x0: NDArray[np.float64],
                conventional: bool) -> NDArray[np.float64] | None:
    n = len(idx)
    if n == 1 and not conventional:               # square system (no free parameter): Newton
        sol = root(lambda x: _constraints(vehicle, idx, x, False), x0, method='hybr')
        x = sol.x
        ok = (np.all(np.isfinite(x)) and x[0] > 0
              and np.max(np.abs(_constraints(vehicle, idx, x, False))) <= _RESIDUAL_TOL)
        return x if ok else None

    def objective(x):
        forces, omega = _unpack(x, n)
        return vehicle.power(forces, idx, float(omega[2])) * 1e-2

    cons = [{'type': 'eq', 'fun': lambda x: _constraints(vehicle, idx, x, conventional)}]
    bounds = [(1e-3, None)] * n + ([(0.0, 0.0)] * 3 if conventional else [(-200.0, 200.0)] * 3)
    res = minimize(objective, x0, method='SLSQP', bounds=bounds, constraints=cons,
                   options={'maxiter': 300, 'ftol': 1e-12})
    x = res.x
    if not np.all(np.isfinite(x)):
        return None
    if np.max(np.abs(_constraints(vehicle, idx, x, conventional))) > _RESIDUAL_TOL:
        return None
    return x


def _build(vehicle: Multicopter, failed: tuple[int, ...], idx: NDArray[np.intp],
           x: NDArray[np.float64], conventional: bool) -> HoverSolution:
    n_all = vehicle.num_propellers
    forces_w, omega = _unpack(x, len(idx))
    omega = np.array(omega, dtype=float)
    forces = np.zeros(n_all)
    forces[idx] = forces_w
    air = np.zeros(n_all)
    air[idx] = vehicle.air_speeds(forces_w, idx)
    speeds = np.zeros(n_all)
    speeds[idx] = air[idx] - omega[2]
    norm = float(np.linalg.norm(omega))
    if norm < 1e-9:
        n_dir, radius = Z_B.copy(), 0.0
    else:
        n_dir = omega / norm * (1.0 if omega[2] >= 0 else -1.0)
        ratio = norm / abs(omega[2])
        radius = vehicle.gravity / norm ** 2 * math.sqrt(max(ratio ** 2 - 1.0, 0.0))   # (3.19)
    residual = float(np.max(np.abs(_constraints(vehicle, idx, x, conventional)
                                   * np.array([1.0, 100.0, 100.0, 100.0]))))
    return HoverSolution(failed=failed, forces=forces, air_speeds=air, speeds=speeds,
                         omega=omega, power=vehicle.power(forces_w, idx, float(omega[2])),
                         thrust_direction=n_dir, hover_radius=radius, residual=residual)


def solve_hover(vehicle: Multicopter, failed: tuple[int, ...] | list[int] = ()) -> HoverSolution:
    """Least-power relaxed hover solution with the propellers ``failed`` (1-based) lost."""
    failed = tuple(sorted(set(int(i) for i in failed)))
    idx = vehicle.working(failed)
    candidates: list[HoverSolution] = []
    x0 = np.concatenate([np.full(len(idx), vehicle.mass * vehicle.gravity / len(idx)),
                         np.zeros(3)])
    x = _solve_from(vehicle, idx, x0, conventional=True)
    if x is not None:
        candidates.append(_build(vehicle, failed, idx, x, True))
    for start in _starts(vehicle, len(idx)):
        x = _solve_from(vehicle, idx, start, conventional=False)
        if x is not None and np.linalg.norm(x[len(idx):]) > 1e-3:
            candidates.append(_build(vehicle, failed, idx, x, False))
    if not candidates:
        raise NoHoverSolution(f'no relaxed hover solution found with propellers '
                              f'{list(failed)} lost')
    return min(candidates, key=lambda s: s.power)


def all_failure_sets(num_propellers: int, max_failed: int) -> list[tuple[int, ...]]:
    """Every set of 1..max_failed lost propellers (1-based), smallest first."""
    return [c for k in range(1, max_failed + 1)
            for c in itertools.combinations(range(1, num_propellers + 1), k)]
