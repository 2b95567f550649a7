"""What a node graph cost: CPU seconds per sim second of every node, and the real-time factor.

CPU time (user + system, from the kernel via psutil) instead of wall time keeps the figure
meaningful on a busy machine: a node that waits for the CPU does not get charged for it.
``fma launch`` samples its children when sim time starts and before shutdown, and prints
:func:`usage_lines`; ``bench/graph_cpu.py`` reads the same numbers.
"""
from __future__ import annotations

from dataclasses import dataclass

import psutil

SLOW_FACTOR = 0.95      # below this real-time factor the launcher names the heaviest node


def cpu_seconds(pids: dict[str, int]) -> dict[str, float]:
    """User + system CPU seconds so far of each named process (and its children); a process
    that is gone is left out."""
    out: dict[str, float] = {}
    for label, pid in pids.items():
        try:
            proc = psutil.Process(pid)
            total = proc.cpu_times()
            seconds = total.user + total.system
            for child in proc.children(recursive=True):
                try:
                    t = child.cpu_times()
                    seconds += t.user + t.system
                except psutil.Error:
                    pass
        except psutil.Error:
            continue
        out[label] = seconds
    return out


@dataclass(frozen=True)
class GraphUsage:
    """CPU used by each node between two samples, over ``sim_s`` sim and ``wall_s`` wall seconds."""

    cpu_s: dict[str, float]
    sim_s: float
    wall_s: float

    @classmethod
    def between(cls, before: dict[str, float], after: dict[str, float], sim_s: float,
                wall_s: float) -> 'GraphUsage':
        return cls({k: max(0.0, after[k] - before.get(k, 0.0)) for k in after}, sim_s, wall_s)

    @property
    def real_time_factor(self) -> float:
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0

    def per_sim_second(self) -> dict[str, float]:
        """CPU seconds per sim second of each node (= cores used at 1x real time)."""
        if self.sim_s <= 0:
            return {}
        return {k: v / self.sim_s for k, v in self.cpu_s.items()}

    @property
    def total_per_sim_second(self) -> float:
        return sum(self.per_sim_second().values())

    def as_dict(self) -> dict:
        return {'sim_s': round(self.sim_s, 3), 'wall_s': round(self.wall_s, 3),
                'real_time_factor': round(self.real_time_factor, 4),
                'cpu_s': {k: round(v, 3) for k, v in sorted(self.cpu_s.items())},
                'cpu_per_sim_s': {k: round(v, 4) for k, v in sorted(self.per_sim_second().items())},
                'total_cpu_per_sim_s': round(self.total_per_sim_second, 4)}

    def heaviest(self) -> tuple[str, float] | None:
        per = self.per_sim_second()
        if not per:
            return None
        name = max(per, key=per.get)
        return name, per[name]


def usage_lines(usage: GraphUsage, top: int = 4) -> list[str]:
    """The launcher's summary: the real-time factor, CPU per sim second, and when the graph
    fell behind real time the node that used most CPU."""
    per = usage.per_sim_second()
    rtf = usage.real_time_factor
    ranked = sorted(per.items(), key=lambda kv: -kv[1])
    parts = ', '.join(f'{k} {v:.3f}' for k, v in ranked[:top])
    more = f', {len(ranked) - top} more' if len(ranked) > top else ''
    lines = [f'sim {usage.sim_s:.2f} s in wall {usage.wall_s:.2f} s: real-time factor {rtf:.3f}',
             f'CPU {usage.total_per_sim_second:.3f} s per sim s ({parts}{more})']
    heaviest = usage.heaviest()
    if rtf < SLOW_FACTOR and heaviest is not None:
        name, value = heaviest
        lines.append(f'WARNING: the graph ran below real time (x{rtf:.2f} < {SLOW_FACTOR}); '
                     f'{name} used most CPU ({value:.3f} s per sim s)')
    return lines
