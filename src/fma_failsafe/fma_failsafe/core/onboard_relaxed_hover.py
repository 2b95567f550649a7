"""Onboard relaxed-hover attitude controller: runs in the firmware at every cycle (800 Hz).

Plugged into :mod:`fma_sim.core.firmware` through its onboard-controller extension point
(entry point ``relaxed_hover`` of group ``fma_sim.onboard_controllers``). Per cycle:

1. attitude: the offboard estimate R^EB carried by the command (at the command's stamp) is
   propagated to now with the stored gyro samples (re-basing, as P4 (4.21) does for its
   estimate), then with each new gyro sample, R <- R exp([omega dt]) (3.2);
2. reduced attitude (3.21)-(3.24): n_des^C = C^CB R^T n_des^E = (eta_1, eta_2, eta_3),
   alpha = C^CB omega_gyro, xi = (eta_1, eta_2, alpha_1, alpha_2, alpha_3 - n . omega_bar);
   when n_des points away from n (eta_3 < 0) (eta_1, eta_2) is pushed to unit length so the
   controller keeps turning towards it;
3. u = -K xi (LQR of :mod:`fma_failsafe.core.attitude_lqr`);
4. mixing (3.25)-(3.26): working forces f_bar f_Sigma / sum f_bar + T u, with f_Sigma = m x
   the command's mass-normalised thrust, clipped to [thrust_min, thrust_max]; lost
   propellers get 0.

The hover solution and gain are computed on the first command for a failure set and cached.
"""
from __future__ import annotations

import math
from collections import deque

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.core.relaxed_hover_design import RelaxedHoverPlanner

HISTORY_SECONDS = 0.2


def _exp_so3(w: NDArray[np.float64], dt: float) -> NDArray[np.float64]:
    """exp([w dt]) by Rodrigues' formula (3.10)."""
    theta = float(np.linalg.norm(w)) * dt
    if theta < 1e-12:
        return np.eye(3)
    k = w / np.linalg.norm(w)
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(theta) * kx + (1.0 - math.cos(theta)) * (kx @ kx)


class GyroAttitude:
    """R^EB from re-based offboard attitudes and the gyro (see the module doc, step 1)."""

    def __init__(self) -> None:
        self.rotation: NDArray[np.float64] | None = None
        self.time = -math.inf
        self.history: deque[tuple[float, NDArray[np.float64]]] = deque()

    def gyro(self, omega: NDArray[np.float64], now: float) -> None:
        if self.rotation is not None and self.history:
            self.rotation = self.rotation @ _exp_so3(self.history[-1][1], now - self.time)
            self.time = now
        self.history.append((now, np.array(omega, dtype=float)))
        while self.history and self.history[0][0] < now - HISTORY_SECONDS:
            self.history.popleft()

    def rebase(self, rotation: NDArray[np.float64], stamp: float, now: float) -> None:
        """The attitude was ``rotation`` at ``stamp``: replay the gyro from there to now."""
        r = np.array(rotation, dtype=float)
        samples = list(self.history)
        for k, (t_k, w_k) in enumerate(samples):
            t_next = samples[k + 1][0] if k + 1 < len(samples) else now
            overlap = min(t_next, now) - max(t_k, stamp)
            if overlap > 0:
                r = r @ _exp_so3(w_k, overlap)
        u, _, vt = np.linalg.svd(r)          # re-orthonormalise
        self.rotation, self.time = u @ vt, now


class RelaxedHoverOnboard:
    """The onboard controller object the firmware calls in relaxed-hover mode."""

    def __init__(self, model, vehicle: Multicopter | None = None) -> None:
        self.model = model
        self.vehicle = vehicle or Multicopter.from_vehicle_model(model)
        self.planner = RelaxedHoverPlanner(self.vehicle)
        self.attitude = GyroAttitude()
        self._stamp = -math.inf
        self.last_xi = np.zeros(5)

    def update(self, command, gyro: NDArray[np.float64], now: float) -> NDArray[np.float64]:
        rh = command.relaxed_hover
        design = self.planner.design(rh.failed)            # ValueError if none: motors off
        model = design.model
        gyro = np.asarray(gyro, dtype=float)
        self.attitude.gyro(gyro, now)
        if command.stamp != self._stamp:
            self._stamp = command.stamp
            self.attitude.rebase(Rotation.from_quat(rh.attitude).as_matrix(),
                                 command.stamp, now)
        n_des = np.asarray(rh.direction, dtype=float)
        n_des = n_des / np.linalg.norm(n_des)
        eta = model.c_cb @ (self.attitude.rotation.T @ n_des)
        if eta[2] < 0.0:
            eta[:2] = eta[:2] / max(float(np.hypot(eta[0], eta[1])), 1e-9)
        alpha = model.c_cb @ gyro
        xi = np.array([eta[0], eta[1], alpha[0], alpha[1], alpha[2] - model.spin_rate])
        self.last_xi = xi
        u = -design.gain @ xi
        forces = model.forces_for(u, total=self.vehicle.mass * max(command.thrust, 0.0))
        forces = np.clip(forces, self.vehicle.thrust_min, self.vehicle.thrust_max)
        out = np.zeros(self.vehicle.num_propellers)
        out[model.solution.working] = forces
        return out


def create(model) -> RelaxedHoverOnboard:
    """Entry point ``fma_sim.onboard_controllers: relaxed_hover``."""
    return RelaxedHoverOnboard(model)
