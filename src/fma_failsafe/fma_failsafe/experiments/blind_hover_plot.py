"""PNG of the blind-hover experiment in the layout of thesis Fig. 4.5 (matplotlib Agg).

Top row: trajectories (x-z side view) of every run from hover, 1 m/s and 4 m/s (the three
panels of Fig. 4.5) coloured by stage: external control blue, emergency hover red, crash
landing green; the x-y projection in black. Second row: the speed history of one run per
panel (truth and onboard estimate). Bottom: the table beside the thesis, the command-loss and
recovery runs.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

STAGE_COLOURS = {0: 'tab:blue', 1: 'tab:red', 2: 'tab:green', 3: 'tab:gray', 4: 'k'}


def _stages(ax, x, y, mode) -> None:
    for code, colour in STAGE_COLOURS.items():
        sel = np.where(mode == code, y, np.nan)
        ax.plot(x, sel, color=colour, lw=0.9)


def plot(path: str | Path, traces: list[dict], table: list[dict], loss: dict,
         recovery: dict, profile: str = 'ideal') -> None:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    panels = [v for v in (0.0, 1.0, 4.0) if any(t['v0'] == v for t in traces)] or \
        sorted({t['v0'] for t in traces})[:3]
    fig, axes = plt.subplots(3, 3, figsize=(15, 11))
    for j, v0 in enumerate(panels[:3]):
        ax, hist = axes[0, j], axes[1, j]
        runs = [t for t in traces if t['v0'] == v0]
        for t in runs:
            tr, start = t['trace'], t['emergency_start'] or 0.0
            keep = tr['t'] > start - 1.0
            _stages(ax, tr['x'][keep], tr['z'][keep], tr['mode'][keep])
            ax.plot(tr['x'][keep], 0.2 * tr['y'][keep], color='k', lw=0.5)
        ax.set_title(f'start at {v0:g} m/s: {len(runs)} runs (side view; black: y x 0.2)')
        ax.set_xlabel('x (m)')
        ax.set_ylabel('z (m)')
        if runs:
            tr, start = runs[0]['trace'], runs[0]['emergency_start'] or 0.0
            keep = tr['t'] > start - 1.0
            tt = tr['t'][keep] - start
            speed = np.hypot(tr['vx'][keep], tr['vy'][keep])
            _stages(hist, tt, speed, tr['mode'][keep])
            hist.plot(tt, np.hypot(tr['est_vx'][keep], tr['est_vy'][keep]), 'k--', lw=0.8,
                      label='onboard estimate')
            hist.plot(tt, np.degrees(tr['pitch'][keep]) / 30.0, color='tab:purple', lw=0.6,
                      label='pitch / 30 deg')
            hist.axvline(2.0, color='0.6', ls=':')
            hist.set_xlabel('time since emergency start (s)')
            hist.set_ylabel('lateral speed (m/s)')
            hist.legend(fontsize=7)
    ax = axes[2, 0]
    v = [r['v0'] for r in table]
    ax.bar(np.arange(len(v)) - 0.2, [r['end_speed_mean'] or 0 for r in table], 0.4,
           yerr=[r['end_speed_std'] or 0 for r in table], label=f'fma, profile {profile} (mean, std)')
    ax.bar(np.arange(len(v)) + 0.2, [r['thesis'] or 0 for r in table], 0.4,
           label='thesis P4 (real flights)')
    ax.set_xticks(np.arange(len(v)), [f'{x:g}' for x in v])
    ax.set_xlabel('v0 (m/s)')
    ax.set_ylabel('speed after 2 s of emergency hover (m/s)')
    ax.legend(fontsize=8)
    for k, (name, tr) in enumerate((('command radio down', loss), ('mocap out 1 s', recovery))):
        a = axes[2, 1 + k]
        _stages(a, tr['t'] - tr['t'][0], tr['z'], tr['mode'])
        a.plot(tr['t'] - tr['t'][0], tr['vz'], color='0.5', lw=0.6, label='v_z')
        a.set_title(name)
        a.set_xlabel('t (s)')
        a.set_ylabel('z (m), v_z (m/s)')
        a.legend(fontsize=7)
    fig.suptitle(f'P4 blind hover [profile {profile}]: blue external control, red emergency '
                 'hover, green crash landing, grey motors off')
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
