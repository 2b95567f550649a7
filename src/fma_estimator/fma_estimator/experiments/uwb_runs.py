"""The P6 experiments on the in-process closed loop (:mod:`.uwb_loop`): hover, the fast
rectangle, a UWB outage, outlier injection and the NEES ensembles. Every run takes its
settings from ``config/params/uwb.yaml`` (the nodes' file), so both paths fly the same filter.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from fma_estimator.core.uwb import EstimatorSettings, VehicleParams
from fma_estimator.experiments.uwb_loop import UwbClosedLoop
from fma_msgs_py.config import ConfigError, load_yaml
from fma_msgs_py.records import Trajectory, TrajectoryPoint
from fma_planner.core.primitives import generate
from fma_msgs_py.anchors import load_anchors
from fma_sim.core.uwb_ranging import RangingSettings

WORLD = 'config/worlds/single.yaml'
PARAMS = 'config/params/uwb.yaml'
HOVER = (0.0, 0.0, 1.0)
# P6 §6: 4 x 3 m horizontal rectangle, 2.2 s per long and 1.9 s per short edge, 11 laps
RECTANGLE = dict(size=(4.0, 3.0), height=1.0, long_edge_s=2.2, short_edge_s=1.9, laps=11)
THESIS = {'hover_std_mm': {'horizontal': 36.0, 'vertical': 53.0},
          'hover_mean_mm': {'horizontal': 50.0, 'vertical': 244.0},
          'rectangle_mm': {'mean': 41.0, 'std': 123.0, 'max_speed_m_s': 3.4}}
_EST_KEYS = {'mass', 'thrust_coefficient', 'kappa_perp', 'kappa_par', 'gravity', 'gyro_var', 'accel_var',
             'accel_process_var', 'range_variance', 'gate_threshold', 'gate_squared', 'reset_mode',
             'exact_error_kinematics', 'use_accelerometer', 'max_imu_gap', 'rotor_timeout',
             'max_range_age', 'initial_position', 'initial_yaw_deg', 'yaw_warn_std_deg'}


def load_settings(repo: str | Path = '.', **estimator_overrides) -> tuple:
    """``(anchors, RangingSettings, EstimatorSettings)`` from the nodes' parameter file."""
    path = Path(repo) / PARAMS
    data = load_yaml(path)
    try:
        radio = data['uwb']['ros__parameters']
        ekf = dict(data['uwb_ekf']['ros__parameters'])
    except (KeyError, TypeError):
        raise ConfigError(f'{path}: needs uwb.ros__parameters and uwb_ekf.ros__parameters') from None
    anchors = load_anchors(Path(repo) / radio.get('anchors_file', 'config/uwb/p6_default.yaml'))
    ranging = RangingSettings(
        rate_hz=radio.get('rate_hz', 200.0), reply_delay=radio.get('reply_delay', 1e-3),
        timing_noise=1e-9 * radio.get('timing_noise_ns', 0.17),
        clock_rate_std_ppm=radio.get('clock_rate_std_ppm', 10.0),
        clock_drift_ppm_per_sqrt_s=radio.get('clock_drift_ppm_per_sqrt_s', 0.05),
        delay_filter_gain=radio.get('delay_filter_gain', 0.05),
        nlos_bias_mean=radio.get('nlos_bias_mean', 0.5))
    ekf.update(estimator_overrides)
    v = VehicleParams(**{k: ekf[k] for k in ('mass', 'thrust_coefficient', 'kappa_perp', 'kappa_par', 'gravity')
                         if k in ekf})
    kw = {k: ekf[k] for k in _EST_KEYS & set(ekf) if k not in
          ('mass', 'thrust_coefficient', 'kappa_perp', 'kappa_par', 'gravity', 'initial_yaw_deg',
           'yaw_warn_std_deg', 'initial_position')}
    for k in ('gyro_var', 'accel_var'):
        if k in kw:
            kw[k] = tuple(float(x) for x in kw[k])
    est = EstimatorSettings(vehicle=v, **kw)
    if 'yaw_warn_std_deg' in ekf:
        est.yaw_warn_std = math.radians(ekf['yaw_warn_std_deg'])
    for k in ('initial_std', 'initial_yaw_std'):
        if k in estimator_overrides:
            setattr(est, k, estimator_overrides[k])
    return anchors, ranging, est


def _loop(repo, seed: int, ranging_changes: dict | None = None, air_drag=None, profile=None,
          **overrides) -> UwbClosedLoop:
    anchors, ranging, est = load_settings(repo, **overrides)
    ranging = dataclasses.replace(ranging, **(ranging_changes or {}))
    return UwbClosedLoop(Path(repo) / WORLD, anchors, seed=seed, ranging=ranging, estimator=est,
                         air_drag=air_drag, profile=profile)


def drag(repo='.', hover_s: float = 20.0, laps: int = 3, seed: int = 5, profile=None,
         **overrides) -> dict:
    """P6's drag force added to the simulated vehicle; the filter with P6's kappa (the
    accelerometer update (6.18) on) against the filter without the drag model (kappa = 0):
    estimate error and yaw standard deviation in hover, then over ``laps`` fast rectangle laps
    (with drag, body velocity from the accelerometer + world velocity from the ranges make yaw
    observable in motion, P6 §6). With a ``profile`` that has aerodynamics the arena's own drag
    is the one flown (no force is added)."""
    from fma_sim.core.profile import load_profile
    arena_drag = load_profile(profile).aerodynamics.active
    p6 = VehicleParams()
    out = {'kappa_perp': p6.kappa_perp, 'kappa_par': p6.kappa_par, 'hover_s': hover_s, 'laps': laps}
    a, b = RECTANGLE['size'][0] / 2, RECTANGLE['size'][1] / 2
    for name, kappa in (('with_drag_model', (p6.kappa_perp, p6.kappa_par)), ('without_drag_model', (0.0, 0.0))):
        loop = _loop(repo, seed, air_drag=None if arena_drag else (p6.kappa_perp, p6.kappa_par),
                     kappa_perp=kappa[0], kappa_par=kappa[1], profile=profile, **overrides)
        loop.take_off((-a, -b, RECTANGLE['height']), settle=5.0)
        t0 = loop.time
        loop.run_for(hover_s)
        yaw_hover = math.degrees(loop.estimator.yaw_std())
        traj = rectangle_trajectory(loop.time + 0.1, laps=laps)
        loop.fly_trajectory(traj)
        t1 = traj.start
        loop.run_for(traj.points[-1].time + 0.5)
        tr = loop.trace.arrays()
        out[name] = {'hover': error_stats(tr, t0, t1), 'rectangle': error_stats(tr, t1),
                     'yaw_std_end_of_hover_deg': round(yaw_hover, 2),
                     'yaw_std_end_of_rectangle_deg': round(math.degrees(loop.estimator.yaw_std()), 2),
                     'accel_updates': loop.estimator.counters['accel_updates']}
    return out


def error_stats(trace: dict, t0: float, t1: float = math.inf) -> dict:
    """Per-axis estimate error (estimate - truth) mean / std and the error norm, in mm."""
    m = (trace['t'] >= t0) & (trace['t'] <= t1)
    e = np.column_stack([trace['ex'] - trace['x'], trace['ey'] - trace['y'], trace['ez'] - trace['z']])[m]
    n = np.linalg.norm(e, axis=1)
    yaw = np.degrees(np.angle(np.exp(1j * (trace['eyaw'] - trace['yaw']))))[m]
    return {'samples': int(m.sum()),
            'mean_mm': np.round(e.mean(axis=0) * 1e3, 1).tolist(),
            'std_mm': np.round(e.std(axis=0) * 1e3, 1).tolist(),
            'norm_mean_mm': round(float(n.mean()) * 1e3, 1), 'norm_std_mm': round(float(n.std()) * 1e3, 1),
            'rms_mm': round(float(np.sqrt((n ** 2).mean())) * 1e3, 1),
            'yaw_error_mean_deg': round(float(yaw.mean()), 2), 'yaw_error_std_deg': round(float(yaw.std()), 2)}


def _tracking(trace: dict, t0: float, target=HOVER) -> float:
    m = trace['t'] >= t0
    d = np.column_stack([trace['x'], trace['y'], trace['z']])[m] - np.asarray(target)
    return round(float(np.sqrt((d ** 2).sum(axis=1).mean())) * 1e3, 1)


def hover(repo='.', duration: float = 60.0, seed: int = 1, profile=None,
          **overrides) -> tuple[dict, dict]:
    """Take off to 1 m, settle 5 s, hover ``duration`` s on the UWB estimate."""
    loop = _loop(repo, seed, profile=profile, **overrides)
    loop.take_off(HOVER, settle=5.0)
    t0 = loop.time
    loop.run_for(duration)
    tr = loop.trace.arrays()
    out = error_stats(tr, t0)
    out.update(duration_s=duration, tracking_rms_mm=_tracking(tr, t0), counters=loop.estimator.counters,
               yaw_std_final_deg=round(math.degrees(loop.estimator.yaw_std()), 2),
               meets_goal=bool(max(out['std_mm'][:2]) <= THESIS['hover_std_mm']['horizontal']))
    return out, tr


def rectangle_trajectory(start: float, corner0=None, **spec) -> Trajectory:
    """The P6 rectangle as one trajectory of rest-to-rest P1 primitives through the corners."""
    s = dict(RECTANGLE, **spec)
    a, b = s['size'][0] / 2, s['size'][1] / 2
    z = s['height']
    corners = [(-a, -b, z), (a, -b, z), (a, b, z), (-a, b, z)]
    durations = [s['long_edge_s'], s['short_edge_s']] * 2
    points, t = [], 0.0
    for _ in range(s['laps']):
        for i in range(4):
            p0, p1, T = np.array(corners[i]), np.array(corners[(i + 1) % 4]), durations[i]
            P = generate(p0, np.zeros(3), np.zeros(3), T, pos=p1, vel=np.zeros(3), acc=np.zeros(3))
            times = np.arange(0.0, T, 0.02)
            pos, vel, acc = P.position(times)[0], P.velocity(times)[0], P.acceleration(times)[0]
            for k, tk in enumerate(times):
                points.append(TrajectoryPoint(time=t + float(tk), position=tuple(map(float, pos[k])),
                                              velocity=tuple(map(float, vel[k])),
                                              acceleration=tuple(map(float, acc[k]))))
            t += T
    points.append(TrajectoryPoint(time=t, position=corners[0]))
    return Trajectory(start=start, points=tuple(points))


def rectangle(repo='.', seed: int = 2, laps: int = RECTANGLE['laps'], profile=None,
              **overrides) -> tuple[dict, dict]:
    """P6 §6 fast rectangle: take off to the first corner, fly ``laps`` laps on the estimate."""
    loop = _loop(repo, seed, profile=profile, **overrides)
    a, b = RECTANGLE['size'][0] / 2, RECTANGLE['size'][1] / 2
    loop.take_off((-a, -b, RECTANGLE['height']), settle=6.0)
    traj = rectangle_trajectory(loop.time + 0.1, laps=laps)
    loop.fly_trajectory(traj)
    t0 = traj.start
    loop.run_for(traj.points[-1].time + 0.5)
    tr = loop.trace.arrays()
    out = error_stats(tr, t0, t0 + traj.points[-1].time)
    m = tr['t'] >= t0
    speed = np.linalg.norm(np.diff(np.column_stack([tr['x'], tr['y']])[m], axis=0), axis=1) / np.diff(tr['t'][m])
    out.update(laps=laps, max_speed_m_s=round(float(speed.max()), 2), counters=loop.estimator.counters,
               max_commanded_speed_m_s=round(max(math.hypot(*p.velocity[:2]) for p in traj.points), 2))
    return out, tr


def outage(repo='.', seed: int = 3, start: float = 10.0, length: float = 5.0, after: float = 15.0,
           profile=None, **overrides) -> tuple[dict, dict]:
    """Hover, no ranges for ``length`` s, then ranges again: covariance growth, recovery."""
    loop = _loop(repo, seed, profile=profile, **overrides)
    loop.take_off(HOVER, settle=5.0)
    t_begin = loop.time + start
    t_end = t_begin + length

    def switch(lp: UwbClosedLoop) -> None:
        lp.ranging.settings.outage = t_begin <= lp.time < t_end
    loop.run_for(start + length + after, on_step=switch)
    tr = loop.trace.arrays()
    before = error_stats(tr, t_begin - 5.0, t_begin)
    sig = np.sqrt(tr['sx'] ** 2 + tr['sy'] ** 2)
    err = np.hypot(tr['ex'] - tr['x'], tr['ey'] - tr['y'])
    pre = (tr['t'] >= t_begin - 5.0) & (tr['t'] < t_begin)
    sig0, err0 = float(sig[pre].mean()), float(np.sqrt((err[pre] ** 2).mean()))
    post = tr['t'] >= t_end
    band = max(3.0 * err0, 0.03)
    outside = np.flatnonzero(post & (err > band))
    rec_err = 0.0 if outside.size == 0 else float(tr['t'][outside[-1]] - t_end)
    sig_back = np.flatnonzero(post & (sig <= 1.5 * sig0))
    rec_sig = float(tr['t'][sig_back[0]] - t_end) if sig_back.size else None
    during = (tr['t'] >= t_begin) & (tr['t'] < t_end)
    out = {'outage_s': [round(t_begin, 2), round(t_end, 2)], 'before': before,
           'horizontal_sigma_before_mm': round(sig0 * 1e3, 1),
           'horizontal_sigma_at_end_mm': round(float(sig[during][-1]) * 1e3, 1),
           'horizontal_error_at_end_mm': round(float(err[during][-1]) * 1e3, 1),
           'max_horizontal_error_mm': round(float(err[during | post].max()) * 1e3, 1),
           'recovery_band_mm': round(band * 1e3, 1),
           'error_recovery_s': round(rec_err, 3), 'sigma_recovery_s': None if rec_sig is None else round(rec_sig, 3),
           'after': error_stats(tr, t_end + max(rec_err, 1.0))}
    return out, tr


def outliers(repo='.', seed: int = 4, duration: float = 30.0, probability: float = 0.1,
             bias_mean: float = 0.5, **overrides) -> dict:
    """Hover with NLOS outliers: share of outliers and of clean ranges that the gate rejects,
    with the literal P6 gate (y^2/S > 3), the 3-sigma reading and no gate."""
    out = {'nlos_probability': probability, 'nlos_bias_mean_m': bias_mean}
    for name, gate in (('p6_literal_d2_gt_3', dict(gate_threshold=3.0, gate_squared=True)),
                       ('three_sigma', dict(gate_threshold=3.0, gate_squared=False)),
                       ('no_gate', dict(gate_threshold=1e12, gate_squared=True))):
        loop = _loop(repo, seed, ranging_changes=dict(nlos_probability=probability, nlos_bias_mean=bias_mean),
                     **gate, **overrides)
        loop.take_off(HOVER, settle=5.0)
        t0 = loop.time
        loop.run_for(duration)
        log = np.array([r for r in loop.range_log if r[0] >= t0], dtype=float)
        nlos, used = log[:, 4] > 0.5, log[:, 5] > 0.5
        bias = log[:, 2] - log[:, 3]
        big = nlos & (bias > 0.25)
        out[name] = {'ranges': int(len(log)), 'outliers': int(nlos.sum()),
                     'outliers_rejected': round(float((~used[nlos]).mean()), 4) if nlos.any() else None,
                     'outliers_over_250mm_rejected': round(float((~used[big]).mean()), 4) if big.any() else None,
                     'clean_rejected': round(float((~used[~nlos]).mean()), 4),
                     'error': error_stats(loop.trace.arrays(), t0)}
    return out


def nees_runs(repo='.', runs: int = 6, duration: float = 20.0, reset_modes=('first_order', 'none'),
              matched: bool = True, yaw_error_std_deg: float = 20.0, progress=print) -> dict:
    """NEES of the 9-state error over ``runs`` seeds per reset mode. Each run starts with a
    yaw error drawn from the filter's own initial yaw std, takes off and flies a 1 m square
    (the motion makes yaw observable). ``matched``: the filter's noise is the simulator's
    (range 25 mm, gyro 2.8 mrad/s); otherwise P6's inflated values (NEES far below 9)."""
    sim_gyro = (1e-4 * math.sqrt(800.0)) ** 2
    over = dict(range_variance=0.0, gyro_var=(max(sim_gyro, 1e-5),) * 3, accel_process_var=4.0) if matched else {}
    over['initial_yaw_std'] = math.radians(yaw_error_std_deg)
    result = {'runs': runs, 'duration_s': duration, 'matched_noise': matched, 'dof': 9,
              'yaw_error_std_deg': yaw_error_std_deg}
    curves = {}
    for mode in reset_modes:
        all_nees, per_run = [], []
        for r in range(runs):
            rng = np.random.default_rng(100 + r)
            loop = _loop(repo, 100 + r, reset_mode=mode, **over)
            loop.estimator.settings.initial_yaw = float(rng.normal(0.0, math.radians(yaw_error_std_deg)))
            loop.run_for(0.5)
            loop.flight.set_setpoint(loop.time, np.array([0.5, 0.5, 1.0]), 0.0)
            for k, corner in enumerate([(0.5, -0.5, 1.0), (-0.5, -0.5, 1.0), (-0.5, 0.5, 1.0), (0.5, 0.5, 1.0)]):
                loop.run_for(duration / 5)
                loop.flight.set_setpoint(loop.time, np.array(corner), 0.0)
            loop.run_for(duration / 5)
            tr = loop.trace.arrays()
            all_nees.append(np.interp(np.arange(0.5, duration, 0.05), tr['t'], tr['nees']))
            per_run.append(round(float(np.nanmean(tr['nees'][tr['t'] > 3.0])), 2))
            progress(f'  nees {mode} run {r + 1}/{runs}: mean NEES {per_run[-1]}')
        A = np.array(all_nees)
        curves[mode] = A.mean(axis=0)
        late = np.arange(0.5, duration, 0.05) > 3.0
        result[mode] = {'mean_nees_per_run': per_run, 'mean_nees': round(float(A[:, late].mean()), 2),
                        'mean_nees_first_3s': round(float(A[:, ~late].mean()), 2)}
    from scipy.stats import chi2
    result['band_95_of_run_average'] = [round(float(chi2.ppf(0.025, 9 * runs)) / runs, 2),
                                        round(float(chi2.ppf(0.975, 9 * runs)) / runs, 2)]
    result['_curves'] = {'t': np.arange(0.5, duration, 0.05), **curves}
    return result
