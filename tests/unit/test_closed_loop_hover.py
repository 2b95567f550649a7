"""Closed loop in one process, no DDS, on :class:`fma_sim.closed_loop.ClosedLoopHarness`: arena
simulation core (MuJoCo, firmware, motors) + mocap model (200 Hz, 0.1 mm / 0.1 deg, 5 ms latency)
+ mocap filter + flight manager (50 Hz commands through a slotted radio with 5 ms latency), at
the rates of ``config/launch/hover.yaml``. Take off from the floor to 1 m, hover, land."""
from __future__ import annotations

import numpy as np
import pytest

from fma_estimator.experiments.closed_loop_parts import MocapFilterEstimator
from fma_msgs_py.config import load_world
from fma_planner.core.flight_manager import FlightManager, Mode
from fma_planner.experiments.closed_loop_parts import ManagerController
from fma_sim.closed_loop import ClosedLoopHarness, loop_rates
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation

TARGET = np.array([0.0, 0.0, 1.0])


class Loop:
    def __init__(self, repo_root):
        self.sim = ArenaSimulation(load_world(repo_root / 'config/worlds/single.yaml'), seed=3)
        rng = np.random.default_rng(4)
        rates = loop_rates(repo_root / 'config/launch/hover.yaml')
        self.fm = FlightManager()
        self.harness = ClosedLoopHarness(
            self.sim, 'cf1', MocapModel(MocapSettings(), rng), RadioChannel('cmd', ChannelSettings(), rng),
            MocapFilterEstimator({}), ManagerController(self.fm),
            mocap_rate_hz=rates.mocap, controller_rate_hz=rates.controller)
        self.cmd = None
        self.truth: list = []
        self.harness.capture_listeners.append(self._log)
        self.harness.command_listeners.append(self._command)

    def _log(self, t: float) -> None:
        s = self.sim.truth('cf1')
        self.truth.append((t, s.position.copy(), s.velocity.copy()))

    def _command(self, t: float, cmd) -> None:
        self.cmd = cmd

    def run(self, seconds: float) -> None:
        for _ in range(int(round(seconds / self.sim.dt))):
            self.harness.step()


@pytest.mark.timeout(300)
def test_takeoff_hover_at_one_metre_and_land(repo_root):
    loop = Loop(repo_root)
    assert (loop.harness.mocap_every, loop.harness.controller_every) == (4, 16)   # 800 / 200 / 50 Hz
    loop.run(0.5)
    assert loop.fm.set_setpoint(loop.sim.time, TARGET, 0.0) is None
    loop.run(6.0)                                          # climb at <= 1 m/s and settle
    t0 = loop.sim.time
    loop.run(10.0)
    hover = np.array([p for t, p, _ in loop.truth if t >= t0])
    rms = float(np.sqrt(np.mean(np.sum((hover - TARGET) ** 2, axis=1))))
    print(f'hover position RMS {rms * 1e3:.2f} mm, max {np.abs(hover - TARGET).max() * 1e3:.2f} mm')
    assert len(hover) >= 1999
    assert rms <= 0.02
    assert loop.fm.land(loop.sim.time)[0]
    loop.run(5.0)
    assert loop.fm.mode is Mode.IDLE and not loop.cmd.armed
    t_end, p_end, v_end = loop.truth[-1]
    assert p_end[2] < 0.1 and np.linalg.norm(p_end[:2]) < 0.05
    assert not loop.sim.motors_on('cf1')
