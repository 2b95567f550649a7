"""Entry into the relaxed hover from a level hover: batched nonlinear rollouts + search [ours].

P3 starts its three-lost simulations at the relaxed hover itself. Here the question is whether
a vehicle with one propeller left can *get there* from the conventional hover it was flying
when the other three were lost. Everything is on the nonlinear model of
:mod:`fma_failsafe.core.multicopter` ((3.1)-(3.8)), batched over candidates with numpy:

* rigid body (3.1)-(3.3) with the rotor angular momentum and its spin-up term, drag (3.8),
  first-order motor lag on the body-relative propeller speed (P3 §5.3), thrust and torque
  from the air-relative speed (3.4)-(3.6), forces limited to [thrust_min, thrust_max];
* a thrust profile (piecewise constant, one value per working propeller and segment) from the
  state at detection, then the onboard reduced-attitude LQR of
  :mod:`fma_failsafe.core.attitude_lqr` ((3.21)-(3.27), the law of
  :mod:`fma_failsafe.core.onboard_relaxed_hover`) holding n vertical;
* a cross-entropy search over profiles (:func:`search_profiles`) for a profile after which the
  LQR holds the relaxed hover, or for the largest yaw rate a profile can build.

Two properties of the rate equations (3.3) used by the analysis: they are homogeneous
(omega -> k omega, f -> k^2 f, t -> t / k leaves them unchanged, the rotor momentum being
proportional to sqrt(f)), so the constant-force equilibria form the branch
omega_eq(f) = omega_bar sqrt(f / f_bar) (:func:`spin_branch`); and the rate equations do not
depend on the attitude, so which rates are reachable is a question of the thrust profile alone.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from fma_failsafe.core.attitude_lqr import AttitudeDesign
from fma_failsafe.core.multicopter import Z_B, Multicopter

DT = 2.5e-3                     # s, integration step of the rollouts (MuJoCo: 1.25 ms)


@dataclass(frozen=True)
class EntryState:
    """State at the start of a rollout (B candidates share it)."""

    omega: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))  # body, rad/s
    rotation: NDArray[np.float64] = field(default_factory=lambda: np.eye(3))  # R^EB
    velocity: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))  # world, m/s
    forces: NDArray[np.float64] | None = None       # working-propeller thrusts now (N)


@dataclass
class Rollout:
    """Outcome of a batch of rollouts (arrays over candidates)."""

    omega: NDArray[np.float64]            # (B, 3) final body rates
    tilt: NDArray[np.float64]             # (B,) final angle of n from the vertical, rad
    rate_error: NDArray[np.float64]       # (B,) max ||omega - omega_bar|| / ||omega_bar||,
                                          #      over the last 0.5 s
    tilt_max_end: NDArray[np.float64]     # (B,) max tilt over the last 0.5 s
    height_change: NDArray[np.float64]    # (B,) final height - start height, m
    lowest: NDArray[np.float64]           # (B,) lowest height relative to the start, m
    vertical_velocity: NDArray[np.float64]  # (B,) final vertical velocity, m/s
    max_yaw_rate: NDArray[np.float64]     # (B,) largest body yaw rate r during the profile
    rotation: NDArray[np.float64]         # (B, 3, 3) final R^EB
    velocity: NDArray[np.float64]         # (B, 3) final world velocity
    forces: NDArray[np.float64]           # (B, N_w) final thrusts

    def state(self, k: int = 0) -> EntryState:
        """Final state of candidate ``k`` (to chain rollouts)."""
        return EntryState(omega=self.omega[k].copy(), rotation=self.rotation[k].copy(),
                          velocity=self.velocity[k].copy(), forces=self.forces[k].copy())

    def recovered(self, rate_tol: float = 0.1, tilt_tol: float = np.radians(10.0)
                  ) -> NDArray[np.bool_]:
        """The LQR holds the relaxed hover at the end: rates and n near the solution."""
        return (self.rate_error < rate_tol) & (self.tilt_max_end < tilt_tol)


class SpinUpModel:
    """Nonlinear rollouts of one vehicle with a given set of lost propellers."""

    def __init__(self, vehicle: Multicopter, design: AttitudeDesign,
                 motor_time_constant: float = 0.015) -> None:
        self.vehicle = vehicle
        self.design = design
        self.model = design.model
        self.solution = design.model.solution
        self.idx = self.solution.working
        self.tau_m = motor_time_constant
        self.n_body = self.solution.thrust_direction
        self.omega_bar = self.solution.omega
        self.f_bar = self.solution.forces[self.idx]

    # --- model pieces ----------------------------------------------------------------------
    def _thrust(self, speeds: NDArray[np.float64], r: NDArray[np.float64]) -> NDArray[np.float64]:
        s = speeds + r[:, None]                                  # air-relative (3.6)
        return self.vehicle.spins[self.idx] * self.vehicle.thrust_coefficient * s * np.abs(s)

    def _speed_command(self, forces: NDArray[np.float64], r: NDArray[np.float64]
                       ) -> NDArray[np.float64]:
        s = self.vehicle.spins[self.idx] * np.sqrt(np.maximum(forces, 0.0)
                                                   / self.vehicle.thrust_coefficient)
        return s - r[:, None]

    def lqr_forces(self, omega: NDArray[np.float64], rotation: NDArray[np.float64],
                   total: float | None = None) -> NDArray[np.float64]:
        """The onboard law (n_des vertical): (B, N_w) forces, clipped to the motor range."""
        c_cb = self.model.c_cb
        eta = np.einsum('ij,bj->bi', c_cb, rotation[:, 2, :])   # C^CB R^T e_z
        back = eta[:, 2] < 0.0
        norm = np.maximum(np.hypot(eta[:, 0], eta[:, 1]), 1e-9)
        eta[back, :2] /= norm[back, None]
        alpha = omega @ c_cb.T
        xi = np.column_stack([eta[:, 0], eta[:, 1], alpha[:, 0], alpha[:, 1],
                              alpha[:, 2] - self.model.spin_rate])
        u = -xi @ self.design.gain.T
        f_bar = self.f_bar if total is None else self.f_bar * total / self.f_bar.sum()
        forces = f_bar[None, :] + u @ self.model.input_map.T
        return np.clip(forces, self.vehicle.thrust_min, self.vehicle.thrust_max)

    def tilt(self, rotation: NDArray[np.float64]) -> NDArray[np.float64]:
        """Angle between n (world) and the vertical, rad."""
        return np.arccos(np.clip((rotation @ self.n_body)[:, 2], -1.0, 1.0))

    # --- rollouts --------------------------------------------------------------------------
    def rollout(self, profiles: NDArray[np.float64], segment: float, lqr_time: float = 2.0,
                start: EntryState | None = None, dt: float = DT) -> Rollout:
        """Profiles (B, K, N_w) of forces (N), ``segment`` s each, then ``lqr_time`` s of LQR."""
        v = self.vehicle
        start = start or EntryState()
        profiles = np.clip(np.asarray(profiles, dtype=float), v.thrust_min, v.thrust_max)
        b, k = profiles.shape[:2]
        omega = _batch(start.omega, b, (3,))
        rot = _batch(start.rotation, b, (3, 3))
        vel = _batch(start.velocity, b, (3,))
        height = np.zeros(b)
        f0 = (np.full(len(self.idx), v.mass * v.gravity / len(self.idx))
              if start.forces is None else start.forces)
        f0 = _batch(f0, b, (len(self.idx),))
        speeds = self._speed_command(f0, omega[:, 2])
        steps_seg = max(int(round(segment / dt)), 1)
        n_profile, n_lqr = k * steps_seg, int(round(lqr_time / dt))
        tail = n_profile + n_lqr - int(round(0.5 / dt))
        lag = 1.0 - np.exp(-dt / self.tau_m)
        moment_arms = np.cross(v.positions[self.idx], Z_B)        # (N_w, 3)
        ratio = v.torque_coefficient / v.thrust_coefficient
        lowest, max_r = np.zeros(b), omega[:, 2].copy()
        f = f0.copy()
        rate_err, tilt_end = np.zeros(b), np.zeros(b)
        w_norm = float(np.linalg.norm(self.omega_bar))
        for i in range(n_profile + n_lqr):
            if i < n_profile:
                command = profiles[:, i // steps_seg, :]
            else:
                command = self.lqr_forces(omega, rot)
            r = omega[:, 2]
            new = speeds + lag * (self._speed_command(command, r) - speeds)
            speed_rates, speeds = (new - speeds) / dt, new
            f = self._thrust(speeds, r)
            s = speeds + r[:, None]
            torque = f @ moment_arms
            torque[:, 2] += (-v.spins[self.idx] * ratio * f).sum(axis=1)      # (3.5)
            torque -= np.linalg.norm(omega, axis=1)[:, None] * (omega @ v.drag.T)   # (3.8)
            h = omega @ v.inertia.T
            h[:, 2] += v.rotor_inertia * s.sum(axis=1)
            torque -= np.cross(omega, h)                                       # (3.3)
            torque[:, 2] -= v.rotor_inertia * speed_rates.sum(axis=1)
            omega = omega + dt * torque @ v.inertia_inv.T
            rot = rot @ _exp_batch(omega * dt)
            accel = rot[:, :, 2] * (f.sum(axis=1) / v.mass)[:, None]
            accel[:, 2] -= v.gravity
            vel = vel + dt * accel
            height = height + dt * vel[:, 2]
            lowest = np.minimum(lowest, height)
            if i < n_profile:
                max_r = np.maximum(max_r, omega[:, 2])
            if i >= tail:
                rate_err = np.maximum(rate_err, np.linalg.norm(omega - self.omega_bar, axis=1)
                                      / w_norm)
                tilt_end = np.maximum(tilt_end, self.tilt(rot))
        return Rollout(omega=omega, tilt=self.tilt(rot), rate_error=rate_err,
                       tilt_max_end=tilt_end, height_change=height, lowest=lowest,
                       vertical_velocity=vel[:, 2], max_yaw_rate=max_r, rotation=rot,
                       velocity=vel, forces=f)


def _batch(value, b: int, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """One value for every candidate, or already one per candidate."""
    a = np.asarray(value, dtype=float)
    if a.shape == (b, *shape):
        return a.copy()
    return np.tile(a.reshape(shape), (b,) + (1,) * len(shape))


def _exp_batch(w: NDArray[np.float64]) -> NDArray[np.float64]:
    """exp([w]) for a batch of rotation vectors (Rodrigues, (3.10))."""
    theta = np.linalg.norm(w, axis=1)
    k = w / np.maximum(theta, 1e-12)[:, None]
    kx = np.zeros((len(w), 3, 3))
    kx[:, 0, 1], kx[:, 0, 2], kx[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    kx[:, 1, 0], kx[:, 2, 0], kx[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    return (np.eye(3)[None] + np.sin(theta)[:, None, None] * kx
            + (1.0 - np.cos(theta))[:, None, None] * (kx @ kx))


def spin_branch(vehicle: Multicopter, design: AttitudeDesign, forces: NDArray[np.float64]
                ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Constant-force rate equilibria omega_eq(f) = omega_bar sqrt(f / f_bar) (homogeneity)
    for scalar force levels ``forces`` (fractions of the solution's forces), with the
    residual ||omega_dot|| of (3.3) at each (a check of the scaling law)."""
    sol = design.model.solution
    idx = sol.working
    levels = np.atleast_1d(np.asarray(forces, dtype=float))
    omegas = sol.omega[None, :] * np.sqrt(levels)[:, None]
    res = np.array([np.linalg.norm(vehicle.angular_acceleration(sol.forces[idx] * lv, idx, w))
                    for lv, w in zip(levels, omegas)])
    return omegas, res


def detection_state(model: SpinUpModel, latency: float, dt: float = DT) -> EntryState:
    """State when the loss is detected: from a level hover at rest, ``latency`` s with the
    remaining propellers at their hover force (the normal controller's command)."""
    v = model.vehicle
    f_hover = np.full((1, 1, len(model.idx)), v.mass * v.gravity / v.num_propellers)
    if latency <= 0:
        return EntryState(forces=f_hover[0, 0])
    res = model.rollout(f_hover, latency, lqr_time=0.0,
                        start=EntryState(forces=f_hover[0, 0]), dt=dt)
    return res.state()


def lqr_region_of_attraction(model: SpinUpModel, scales: NDArray[np.float64],
                             tilts_deg: NDArray[np.float64], samples: int = 64,
                             lqr_time: float = 3.0, seed: int = 0) -> NDArray[np.float64]:
    """Monte Carlo of the LQR on the nonlinear model: fraction recovered, (scales x tilts).

    Start: rates ``scale x omega_bar`` plus a random rate error of 5 % of ||omega_bar||, n
    tilted ``tilt`` from the vertical in a random direction, forces at the solution, no
    profile (the LQR from the first step)."""
    rng = np.random.default_rng(seed)
    out = np.zeros((len(scales), len(tilts_deg)))
    w_bar = model.omega_bar
    no_profile = np.zeros((samples, 0, len(model.idx)))
    for i, scale in enumerate(scales):
        for j, tilt in enumerate(tilts_deg):
            noise = rng.standard_normal((samples, 3)) * 0.05 * np.linalg.norm(w_bar)
            rots = _tilted_rotations(model.n_body, np.radians(tilt), rng, samples)
            res = model.rollout(no_profile, 0.1, lqr_time=lqr_time,
                                start=EntryState(omega=scale * w_bar + noise, rotation=rots,
                                                 forces=model.f_bar))
            out[i, j] = float(res.recovered().mean())
    return out


def smallest_recovered_yaw_rate(model: SpinUpModel, samples: int = 2000, lqr_time: float = 3.0,
                                seed: int = 0) -> tuple[float, float]:
    """Monte Carlo over rates uniform in the box |p|, |q| <= 2 ||omega_bar||, r between 0 and
    1.2 r_bar, n vertical: (smallest |r| the LQR recovered from, fraction recovered)."""
    rng = np.random.default_rng(seed)
    w_norm = float(np.linalg.norm(model.omega_bar))
    r_bar = float(model.omega_bar[2])
    omega = np.column_stack([rng.uniform(-2 * w_norm, 2 * w_norm, (samples, 2)),
                             rng.uniform(0.0, 1.2 * r_bar, samples)])
    rots = _tilted_rotations(model.n_body, 0.0, rng, samples)
    res = model.rollout(np.zeros((samples, 0, len(model.idx))), 0.1, lqr_time=lqr_time,
                        start=EntryState(omega=omega, rotation=rots, forces=model.f_bar))
    ok = res.recovered()
    smallest = float(np.abs(omega[ok, 2]).min()) if ok.any() else float('inf')
    return smallest, float(ok.mean())


def _tilted_rotations(n_body: NDArray[np.float64], tilt: float, rng: np.random.Generator,
                      count: int) -> NDArray[np.float64]:
    """R^EB with n (body) at ``tilt`` from the vertical, random azimuth and yaw."""
    from scipy.spatial.transform import Rotation
    from fma_failsafe.core.attitude_lqr import control_frame
    base = Rotation.from_matrix(control_frame(n_body))            # maps n to e_z
    out = np.empty((count, 3, 3))
    for k in range(count):
        az, yaw = rng.uniform(0, 2 * np.pi, 2)
        tilt_rot = Rotation.from_rotvec(tilt * np.array([np.cos(az), np.sin(az), 0.0]))
        out[k] = (tilt_rot * Rotation.from_rotvec([0, 0, yaw]) * base).as_matrix()
    return out


@dataclass
class SearchResult:
    best_profile: NDArray[np.float64]     # (K, N_w)
    best_cost: float
    best: Rollout                          # rollout of the best profile (batch of one)
    evaluated: int
    recovered: int                         # candidates (of all evaluated) the LQR recovered
    polish_steps: int = 0                  # L-BFGS-B iterations after the search (0: none or
                                           # the search's best already satisfies KKT)


def search_profiles(model: SpinUpModel, horizon: float, segments: int,
                    cost: Callable[[Rollout], NDArray[np.float64]],
                    start: EntryState | None = None, lqr_time: float = 2.0,
                    population: int = 300, elite: int = 30, iterations: int = 25,
                    seed: int = 0, progress: Callable[[str], None] | None = None,
                    polish: bool = False) -> SearchResult:
    """Cross-entropy search over piecewise-constant profiles (``segments`` over ``horizon``
    s) in the motor range; a quarter of each generation is bang-bang (min/max force).
    ``polish``: then L-BFGS-B (scipy) from the best, finite-difference gradients evaluated
    as one batch, to check that it is a local optimum of the bound-constrained problem."""
    v = model.vehicle
    lo, hi = v.thrust_min, v.thrust_max
    rng = np.random.default_rng(seed)
    shape = (segments, len(model.idx))
    mean = rng.uniform(lo, hi, shape)
    std = np.full(shape, (hi - lo) / 2)
    best_x, best_c, evaluated, recovered = None, np.inf, 0, 0
    seg = horizon / segments
    for it in range(iterations):
        x = np.clip(mean + std * rng.standard_normal((population, *shape)), lo, hi)
        nb = population // 4
        x[:nb] = np.where(rng.random((nb, *shape)) < 0.5, lo, hi)
        if best_x is not None:
            x[-1] = best_x
        res = model.rollout(x, seg, lqr_time=lqr_time, start=start)
        c = cost(res)
        evaluated += population
        recovered += int(res.recovered().sum())
        order = np.argsort(c)[:elite]
        if c[order[0]] < best_c:
            best_c, best_x = float(c[order[0]]), x[order[0]].copy()
        mean = 0.7 * x[order].mean(axis=0) + 0.3 * mean
        std = np.maximum(x[order].std(axis=0), 0.02 * (hi - lo))
        if progress is not None and (it % 5 == 0 or it == iterations - 1):
            progress(f'    horizon {horizon:.2f} s, generation {it + 1}/{iterations}: '
                     f'best cost {best_c:.3f}')
    steps = 0
    if polish:
        best_x, best_c, steps, extra = _polish(model, best_x, best_c, seg, cost, lqr_time, start)
        evaluated += extra
    best = model.rollout(best_x[None], seg, lqr_time=lqr_time, start=start)
    recovered += int(best.recovered()[0]) if polish and steps else 0
    return SearchResult(best_profile=best_x, best_cost=best_c, best=best,
                        evaluated=evaluated, recovered=recovered, polish_steps=steps)


def _polish(model: SpinUpModel, x0: NDArray[np.float64], c0: float, segment: float,
            cost: Callable[[Rollout], NDArray[np.float64]], lqr_time: float,
            start: EntryState | None, eps: float = 1e-3
            ) -> tuple[NDArray[np.float64], float, int, int]:
    from scipy.optimize import minimize
    shape, n = x0.shape, x0.size
    lo, hi = model.vehicle.thrust_min, model.vehicle.thrust_max
    calls = [0]

    def fun(x: NDArray[np.float64]) -> tuple[float, NDArray[np.float64]]:
        xs = np.vstack([x, x + eps * np.eye(n)])
        c = cost(model.rollout(xs.reshape(n + 1, *shape), segment, lqr_time=lqr_time,
                               start=start))
        calls[0] += n + 1
        return float(c[0]), (c[1:] - c[0]) / eps

    res = minimize(fun, x0.ravel(), jac=True, method='L-BFGS-B', bounds=[(lo, hi - eps)] * n,
                   options={'maxiter': 50})
    if res.fun < c0:
        return res.x.reshape(shape), float(res.fun), int(res.nit), calls[0]
    return x0, c0, int(res.nit), calls[0]


def recovery_cost(res: Rollout) -> NDArray[np.float64]:
    """Distance from holding the relaxed hover after the hand-over (0 = recovered exactly)."""
    return res.rate_error + (1.0 - np.cos(res.tilt_max_end))


def yaw_rate_cost(res: Rollout) -> NDArray[np.float64]:
    """Minus the largest yaw rate the profile built (rad/s)."""
    return -res.max_yaw_rate
