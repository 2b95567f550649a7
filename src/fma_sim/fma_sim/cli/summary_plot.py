"""PNG of a flight: x/y/z vs time per vehicle, truth vs reference vs setpoint, phases shaded."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

PHASE_COLOURS = {'takeoff': '#cfe8ff', 'hover': '#d8f5d0', 'waypoint': '#fff2c2',
                 'land': '#f5d5e6', 'done': '#e6e6e6'}


def plot_flight(path: Path, series: dict[str, Any], phases: dict[str, list], title: str) -> None:
    vehicles = sorted(series)
    fig, axes = plt.subplots(3, len(vehicles), figsize=(6 * len(vehicles), 7.5), sharex='col',
                             squeeze=False, layout='constrained')
    for col, v in enumerate(vehicles):
        s = series[v]
        t_end = max([s.truth_t.max() if len(s.truth_t) else 0.0] + [0.0])
        for row, axis in enumerate('xyz'):
            ax = axes[row][col]
            for p in phases.get(v, []):
                end = min(p.end, t_end) if p.end != float('inf') else t_end
                if end > p.start:
                    ax.axvspan(p.start, end, color=PHASE_COLOURS.get(p.kind, '#eeeeee'),
                               label=p.kind if row == 0 else None)
            if len(s.truth_t):
                ax.plot(s.truth_t, s.truth_p[:, row], 'k-', lw=1.0, label='truth')
            if len(s.reference_t):
                ax.plot(s.reference_t, s.reference_p[:, row], 'b--', lw=1.0, label='reference')
            if len(s.setpoint_t):      # held until the next setpoint / the end of the flight
                order = np.argsort(s.setpoint_t)
                st = np.append(s.setpoint_t[order], max(t_end, s.setpoint_t.max()))
                sp = np.append(s.setpoint_p[order, row], s.setpoint_p[order[-1], row])
                ax.step(st, sp, 'r:', where='post', lw=1.5, label='setpoint')
            ax.set_ylabel(f'{axis} [m]', labelpad=2)
            ax.ticklabel_format(axis='y', useOffset=False)
            ax.grid(True, alpha=0.3)
        axes[0][col].set_title(f'{v}')
        handles, labels = axes[0][col].get_legend_handles_labels()
        unique = dict(zip(labels, handles))
        axes[0][col].legend(unique.values(), unique.keys(), loc='upper right', fontsize=7, ncol=2)
        axes[-1][col].set_xlabel('sim time [s]')
    fig.suptitle(title, fontsize=9)
    fig.align_ylabels()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
