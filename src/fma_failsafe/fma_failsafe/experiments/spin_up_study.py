"""Can the relaxed hover be entered from a level hover? The evidence, as numbers [ours].

Three parts, all on the nonlinear model of :mod:`fma_failsafe.experiments.spin_up_reachability`:

1. **Yaw-rate bound** (analytic, holds for every admissible thrust profile): the yaw angular
   momentum H = I_zz r + I_P sum Omega changes only by the reaction torques (3.5) and the yaw
   drag (3.8) (the gyroscopic z term is (I_yy - I_xx) p q = 0 for I_xx = I_yy). While r has
   the sign of the hover spin the drag only slows it, so from a start with r ~ 0

       |r(t)| <= (I_P Delta_s + (kappa_tau / kappa_f) f_max N_w t) / (I_zz - I_P N_w),

   Delta_s = sqrt(f_max / kappa_f) - sqrt(f_min / kappa_f) (the most the rotors can lend by
   spinning up). Any entry takes at least the time this bound needs to reach the yaw rate the
   LQR needs.
2. **LQR region of attraction** (Monte Carlo): starting rates scale x omega_bar (+5 % noise),
   n tilted from the vertical; the fraction the LQR brings to the relaxed hover; and random
   rates in a box around omega_bar: the smallest yaw rate the LQR recovers from.
3. **Search over thrust profiles** (cross-entropy, thousands of candidates per horizon) from the
   state at detection: (a) a profile followed by the LQR that ends in the relaxed hover,
   (b) the largest yaw rate any profile builds (then polished by L-BFGS-B).
4. **Reachable set on a grid** (:func:`yaw_rate_reachable_grid`, one working propeller): the
   largest yaw rate reachable from the detection state over *any* horizon, by value iteration
   V(x) = max(r~(x), max_f V(x + dt F(x, f))) on a (p, q, r~) grid, f held 20 ms, r~ the yaw
   momentum per inertia (motor lag dropped, so thrust jumps pass the rotor's kick to r). Its
   linear interpolation spreads the maximum over cells, so it over-estimates and falls as the
   grid is refined.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from fma_failsafe.core.attitude_lqr import AttitudeDesign
from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.experiments.spin_up_reachability import (SpinUpModel, detection_state,
                                                     lqr_region_of_attraction, recovery_cost,
                                                     search_profiles,
                                                     smallest_recovered_yaw_rate, spin_branch,
                                                     yaw_rate_cost)

SEGMENT = 0.05                       # s, profile resolution of the search


def yaw_rate_bound(vehicle: Multicopter, design: AttitudeDesign, t: np.ndarray) -> np.ndarray:
    """Upper bound on |r(t)| (rad/s) from r ~ 0 over every admissible profile (part 1)."""
    idx = design.model.solution.working
    n_w = len(idx)
    kf = vehicle.thrust_coefficient
    delta_s = np.sqrt(vehicle.thrust_max / kf) - np.sqrt(vehicle.thrust_min / kf)
    ratio = vehicle.torque_coefficient / kf
    izz = vehicle.inertia[2, 2] - vehicle.rotor_inertia * n_w
    return (vehicle.rotor_inertia * delta_s * n_w
            + ratio * vehicle.thrust_max * n_w * np.asarray(t, dtype=float)) / izz


def time_to_yaw_rate(vehicle: Multicopter, design: AttitudeDesign, rate: float) -> float:
    """Least time (s) in which any profile can build the yaw rate ``rate`` (inverse bound)."""
    at_zero = float(yaw_rate_bound(vehicle, design, np.array(0.0)))
    slope = float(yaw_rate_bound(vehicle, design, np.array(1.0))) - at_zero
    return max((abs(rate) - at_zero) / slope, 0.0)


def yaw_rate_reachable_grid(vehicle: Multicopter, design: AttitudeDesign,
                            start_omega: np.ndarray, start_force: float,
                            shape: tuple[int, int, int] = (41, 51, 25),
                            forces=(0.2, 1.0, 2.5, 5.0, 7.44, 10.0), hold: float = 0.02,
                            iterations: int = 400) -> dict:
    """Part 4 for a single working propeller: the largest yaw rate reachable (rad/s)."""
    from scipy.interpolate import RegularGridInterpolator
    sol = design.model.solution
    if len(sol.working) != 1:
        raise ValueError('the grid reachability is for one working propeller')
    i = int(sol.working[0])
    kf, ip = vehicle.thrust_coefficient, vehicle.rotor_inertia
    inertia, drag = np.diag(vehicle.inertia), np.diag(vehicle.drag)
    arm = vehicle.positions[i]
    spin = float(vehicle.spins[i])
    eps = ip / inertia[2]                       # r~ = (1 - eps) r + eps s

    def deriv(x: np.ndarray, f: float) -> np.ndarray:
        s = spin * np.sqrt(f / kf)
        p, q, r = x[..., 0], x[..., 1], (x[..., 2] - eps * s) / (1 - eps)
        norm, h = np.sqrt(p * p + q * q + r * r), ip * s
        tx = -norm * drag[0] * p - (q * (inertia[2] * r + h) - r * inertia[1] * q) + arm[1] * f
        ty = -norm * drag[1] * q - (r * inertia[0] * p - p * (inertia[2] * r + h)) - arm[0] * f
        tz = -spin * vehicle.torque_coefficient / kf * f - norm * drag[2] * r
        return np.stack([tx / inertia[0], ty / inertia[1], tz / inertia[2]], axis=-1)

    w_max = np.sqrt(np.linalg.norm(arm[:2]) * vehicle.thrust_max / drag[0])  # tumble rate
    axes = (np.linspace(-0.65 * w_max, 0.65 * w_max, shape[0]),
            np.linspace(-1.12 * w_max, 0.5 * w_max, shape[1]),
            np.linspace(-6.0, 1.25 * abs(sol.omega[2]), shape[2]))
    grid = np.stack(np.meshgrid(*axes, indexing='ij'), axis=-1)
    lo, hi = [a[0] for a in axes], [a[-1] for a in axes]
    dt = hold / 2
    targets = []
    for f in forces:
        x = grid
        for _ in range(2):                      # Heun steps
            k1 = deriv(x, f)
            x = x + dt / 2 * (k1 + deriv(x + dt * k1, f))
        targets.append(np.clip(x, lo, hi))
    value = grid[..., 2].copy()
    change = np.inf
    for it in range(iterations):
        interp = RegularGridInterpolator(axes, value)
        new = np.maximum(grid[..., 2], np.max([interp(x) for x in targets], axis=0))
        change, value = float(np.abs(new - value).max()), new
        if change < 1e-3:
            break
    s0 = spin * np.sqrt(start_force / kf)
    x0 = [start_omega[0], start_omega[1], (1 - eps) * start_omega[2] + eps * s0]
    best = float(RegularGridInterpolator(axes, value)(x0)[0])
    kick = eps * np.sqrt(vehicle.thrust_max / kf)
    return {'grid': list(shape), 'iterations': it + 1, 'last_change': round(change, 4),
            'max_yaw_momentum_rate': round(best, 2),
            'max_yaw_rate': round(float((best + kick) / (1 - eps)), 2)}


def entry_study(vehicle: Multicopter, design: AttitudeDesign, motor_time_constant: float,
                detection_latency: float = 0.02, horizons=(0.25, 0.5, 1.0, 1.5, 2.0),
                population: int = 300, iterations: int = 25, roa_samples: int = 32,
                box_samples: int = 2000, grid: tuple[int, int, int] | None = (61, 81, 41),
                seed: int = 0, progress: Callable[[str], None] = print) -> dict:
    """Parts 1-3 for one vehicle and failure set; a JSON-ready dict."""
    model = SpinUpModel(vehicle, design, motor_time_constant)
    sol = design.model.solution
    start = detection_state(model, detection_latency)
    r_bar = abs(float(sol.omega[2]))
    out: dict = {'failed': [int(i) for i in sol.failed],
                 'thrust_range_n': [vehicle.thrust_min, vehicle.thrust_max],
                 'hover_rates': np.round(sol.omega, 3).tolist(),
                 'hover_force_n': np.round(sol.forces[sol.working], 3).tolist(),
                 'detection_latency_s': detection_latency,
                 'rates_at_detection': np.round(start.omega, 3).tolist()}
    _, residual = spin_branch(vehicle, design, np.array([0.03, 0.25, 1.0]))
    out['spin_branch_residual'] = float(residual.max())

    scales = np.array([0.0, 0.25, 0.5, 0.75, 0.9, 1.0])
    tilts = np.array([0.0, 20.0, 45.0, 90.0])
    progress(f'  LQR region of attraction: {len(scales)} x {len(tilts)} x {roa_samples} '
             f'nonlinear runs ...')
    roa = lqr_region_of_attraction(model, scales, tilts, samples=roa_samples, seed=seed)
    out['lqr_region_of_attraction'] = {
        'rate_scales': scales.tolist(), 'tilts_deg': tilts.tolist(),
        'fraction_recovered': np.round(roa, 3).tolist()}
    needed = next((float(s) for s, row in zip(scales, roa) if row[0] >= 0.5), None)
    out['lqr_needs_rate_scale'] = needed
    smallest, fraction = smallest_recovered_yaw_rate(model, box_samples, seed=seed)
    out['lqr_box_monte_carlo'] = {'samples': box_samples, 'fraction_recovered': round(fraction, 3),
                                  'smallest_yaw_rate_recovered': round(smallest, 2)}
    progress(f'  LQR from {box_samples} random rates (n vertical): {fraction:.0%} recover, '
             f'none with a yaw rate below {smallest:.1f} rad/s')
    bound = yaw_rate_bound(vehicle, design, np.array(horizons))
    t_needed = (time_to_yaw_rate(vehicle, design, smallest) if np.isfinite(smallest)
                else None)
    out['min_time_to_lqr_yaw_rate_s'] = None if t_needed is None else round(t_needed, 3)
    rows = []
    for h, b in zip(horizons, bound):
        t0 = time.monotonic()
        k = max(int(round(h / SEGMENT)), 1)
        rec = search_profiles(model, h, k, recovery_cost, start=start, lqr_time=2.0,
                              population=population, iterations=iterations, seed=seed)
        yaw = search_profiles(model, h, k, yaw_rate_cost, start=start, lqr_time=0.0,
                              population=population, iterations=iterations, seed=seed + 1,
                              polish=True)
        row = {'horizon_s': h, 'segments': k,
               'candidates': rec.evaluated + yaw.evaluated,
               'recovered': rec.recovered,
               'best_rate_error': round(float(rec.best.rate_error[0]), 3),
               'best_tilt_deg': round(float(np.degrees(rec.best.tilt_max_end[0])), 1),
               'max_yaw_rate': round(-yaw.best_cost, 2),
               'max_yaw_rate_polish_steps': yaw.polish_steps,
               'yaw_rate_bound': round(float(b), 2),
               'wall_s': round(time.monotonic() - t0, 1)}
        rows.append(row)
        progress(f"  profiles over {h:.2f} s: {row['recovered']} of {rec.evaluated} recover; "
                 f"largest yaw rate {row['max_yaw_rate']:.1f} rad/s (bound "
                 f"{row['yaw_rate_bound']:.1f}, hover {r_bar:.1f}) ({row['wall_s']} s)")
    out['search'] = rows
    if grid is not None and len(sol.working) == 1:
        progress(f'  reachable set on a {grid} grid ...')
        out['grid_reachability'] = yaw_rate_reachable_grid(
            vehicle, design, start.omega, float(start.forces[0]), tuple(grid))
        progress(f"  grid: largest reachable yaw rate {out['grid_reachability']['max_yaw_rate']} "
                 f"rad/s (an over-estimate)")
    out['largest_yaw_rate_found'] = max(r['max_yaw_rate'] for r in rows)
    out['entry_possible'] = any(r['recovered'] > 0 for r in rows)
    return out
