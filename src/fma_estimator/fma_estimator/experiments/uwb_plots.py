"""PNG figures of ``fma experiment uwb`` (labelled axes, units, the thesis's numbers as
reference lines)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from fma_estimator.experiments.uwb_runs import THESIS


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _errors(tr: dict) -> np.ndarray:
    return np.column_stack([tr['ex'] - tr['x'], tr['ey'] - tr['y'], tr['ez'] - tr['z']]) * 1e3


def plot_hover(tr: dict, t0: float, path: Path, title: str) -> None:
    """Estimate error per axis (mm) over time, with the thesis's +-1 std bands (36 / 53 mm)."""
    plt = _plt()
    m = tr['t'] >= t0
    e = _errors(tr)[m]
    t = tr['t'][m]
    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    for i, (ax, name) in enumerate(zip(axes, 'xyz')):
        ax.plot(t, e[:, i], lw=0.6, label=f'{name} error (estimate - truth)')
        ref = THESIS['hover_std_mm']['vertical' if name == 'z' else 'horizontal']
        ax.axhline(ref, color='r', ls='--', lw=0.8, label=f'thesis hover std ±{ref:g} mm')
        ax.axhline(-ref, color='r', ls='--', lw=0.8)
        if 's' + name in tr:
            ax.fill_between(t, -tr['s' + name][m] * 1e3, tr['s' + name][m] * 1e3, color='0.85',
                            label='filter ±1 sigma')
        ax.set_ylabel(f'{name} error (mm)')
        ax.legend(loc='upper right', fontsize=7)
    if 'yaw' not in tr:
        axes[3].set_visible(False)
        axes[2].set_xlabel('sim time (s)')
        axes[0].set_title(title)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return
    yaw = np.degrees(np.angle(np.exp(1j * (tr['eyaw'] - tr['yaw']))))[m]
    axes[3].plot(t, yaw, lw=0.6, label='yaw error')
    axes[3].fill_between(t, -np.degrees(tr['syaw'][m]), np.degrees(tr['syaw'][m]), color='0.85',
                         label='filter ±1 sigma')
    axes[3].set_ylabel('yaw error (deg)')
    axes[3].set_xlabel('sim time (s)')
    axes[3].legend(loc='upper right', fontsize=7)
    axes[0].set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_rectangle(tr: dict, t0: float, path: Path, stats: dict) -> None:
    """Top view (truth and estimate) and the error norm with the thesis's mean / std."""
    plt = _plt()
    m = tr['t'] >= t0
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 5))
    a1.plot(tr['x'][m], tr['y'][m], lw=0.8, label='truth')
    a1.plot(tr['ex'][m], tr['ey'][m], lw=0.6, ls='--', label='UWB estimate')
    a1.set_xlabel('x (m)')
    a1.set_ylabel('y (m)')
    a1.set_aspect('equal')
    a1.legend()
    a1.set_title(f"4 x 3 m rectangle, {stats['laps']} laps, max speed {stats['max_speed_m_s']} m/s"
                 f" [profile {stats.get('profile', 'ideal')}]")
    n = np.linalg.norm(_errors(tr)[m], axis=1)
    a2.plot(tr['t'][m], n, lw=0.6, label=f"|estimate - truth|: mean {stats['norm_mean_mm']:g}, std "
                                         f"{stats['norm_std_mm']:g} mm")
    ref = THESIS['rectangle_mm']
    a2.axhline(ref['mean'], color='r', ls='--', label=f"thesis (real flight) mean {ref['mean']:g} mm")
    a2.axhline(ref['mean'] + ref['std'], color='r', ls=':', label=f"thesis mean + std {ref['mean'] + ref['std']:g} mm")
    a2.set_xlabel('sim time (s)')
    a2.set_ylabel('position estimate error (mm)')
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_outage(tr: dict, window: list[float], path: Path) -> None:
    """Filter sigma and true error of the horizontal position through the outage."""
    plt = _plt()
    t = tr['t']
    m = (t >= window[0] - 5.0) & (t <= window[1] + 10.0)
    fig, ax = plt.subplots(figsize=(9, 4.5))
    ax.semilogy(t[m], np.hypot(tr['sx'], tr['sy'])[m] * 1e3, label='filter horizontal sigma')
    ax.semilogy(t[m], np.maximum(np.hypot(tr['ex'] - tr['x'], tr['ey'] - tr['y'])[m] * 1e3, 1e-2),
                lw=0.6, label='true horizontal error')
    ax.axvspan(window[0], window[1], color='0.9', label='UWB outage')
    ax.set_xlabel('sim time (s)')
    ax.set_ylabel('mm')
    ax.legend()
    ax.set_title('5 s UWB outage in hover: covariance growth and recovery')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_nees(res: dict, path: Path) -> None:
    """Run-averaged NEES over time per reset mode with the 95 % band of the average."""
    plt = _plt()
    c = res['_curves']
    fig, ax = plt.subplots(figsize=(9, 4.5))
    for mode in [k for k in c if k != 't']:
        ax.semilogy(c['t'], c[mode], lw=0.8, label=f"reset {mode} (mean {res[mode]['mean_nees']})")
    lo, hi = res['band_95_of_run_average']
    ax.axhline(9.0, color='k', lw=0.8, label='expected 9 (9 states)')
    ax.axhspan(lo, hi, color='0.9', label=f"95 % band of a {res['runs']}-run average")
    ax.set_xlabel('sim time (s)')
    ax.set_ylabel('NEES (-)')
    ax.legend(fontsize=8)
    ax.set_title(f"NEES over {res['runs']} runs: first_order vs none reset")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
