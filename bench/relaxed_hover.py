"""Benchmark of the relaxed hover (P3): solver and design time per failure case, cost of the
onboard controller per firmware cycle, and the arena core's speed in relaxed-hover flight.

    python bench/relaxed_hover.py      # prints JSON
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from scipy.spatial.transform import Rotation

from fma_failsafe.core.attitude_lqr import control_frame, design_lqr, linearise
from fma_failsafe.core.hover_solution import solve_hover
from fma_failsafe.core.multicopter import Multicopter
from fma_failsafe.core.onboard_relaxed_hover import RelaxedHoverOnboard
from fma_failsafe.experiments.propeller_cut_flight import fly_propeller_cut
from fma_msgs_py.config import load_world
from fma_msgs_py.records import RadioCommand, RelaxedHoverCommand

ROOT = Path(__file__).resolve().parents[1]
CASES = {'none': (), 'one': (4,), 'opposing': (2, 4), 'adjacent': (3, 4), 'three': (2, 3, 4)}


def main() -> None:
    world = load_world(ROOT / 'config/worlds/single.yaml')
    model = world.vehicles[0].model
    vehicle = Multicopter.from_vehicle_model(model)
    solve_ms, design_ms = {}, {}
    for name, failed in CASES.items():
        t0 = time.perf_counter()
        sol = solve_hover(vehicle, failed)
        t1 = time.perf_counter()
        design_lqr(linearise(vehicle, sol))
        solve_ms[name] = round((t1 - t0) * 1e3, 1)
        design_ms[name] = round((time.perf_counter() - t1) * 1e3, 2)
    onboard = RelaxedHoverOnboard(model)
    sol = onboard.planner.solution((4,))
    q = Rotation.from_matrix(control_frame(sol.thrust_direction)).as_quat()
    n = 4000
    cmds = [RadioCommand(stamp=0.02 * (k // 16), thrust=10.0, rates=(0, 0, 0),
                         relaxed_hover=RelaxedHoverCommand(failed=(4,), direction=(0, 0, 1),
                                                           attitude=tuple(q)))
            for k in range(n)]
    t0 = time.perf_counter()
    for k in range(n):
        onboard.update(cmds[k], sol.omega, k / 800.0)
    per_cycle_us = (time.perf_counter() - t0) / n * 1e6
    t0 = time.perf_counter()
    r = fly_propeller_cut(world, (4,), cut_time=3.0, after=5.0, hover=(0.0, 0.0, 2.0))
    wall = time.perf_counter() - t0
    print(json.dumps({
        'hover_solve_ms': solve_ms,
        'lqr_design_ms': design_ms,
        'onboard_update_us_per_cycle': round(per_cycle_us, 1),
        'onboard_budget_fraction_at_800hz': round(per_cycle_us / 1250.0, 3),
        'single_process_cut_flight': {'sim_s': 8.0, 'wall_s': round(wall, 2),
                                      'real_time_factor': round(8.0 / wall, 2),
                                      'altitude_lost_m': r.metrics(window=5.0)['altitude_lost_m']},
    }, indent=2))


if __name__ == '__main__':
    main()
