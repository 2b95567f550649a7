"""Closed loop in one process, no DDS: arena simulation core (MuJoCo, firmware, motors) + mocap
model (200 Hz, 0.1 mm / 0.1 deg, 5 ms latency) + mocap filter + flight manager (50 Hz commands
through a slotted radio with 5 ms latency). Take off from the floor to 1 m, hover, land."""
from __future__ import annotations

import numpy as np
import pytest

from fma_estimator.core.mocap_filter import MocapFilter
from fma_msgs_py.config import load_world
from fma_msgs_py.records import RadioCommand
from fma_planner.core.flight_manager import FlightManager, Mode
from fma_sim.core.mocap_model import MocapModel, MocapSettings
from fma_sim.core.radio_link import ChannelSettings, RadioChannel
from fma_sim.core.simulation import ArenaSimulation

TARGET = np.array([0.0, 0.0, 1.0])


class Loop:
    def __init__(self, repo_root):
        self.sim = ArenaSimulation(load_world(repo_root / 'config/worlds/single.yaml'), seed=3)
        rng = np.random.default_rng(4)
        self.mocap = MocapModel(MocapSettings(), rng)
        self.radio = RadioChannel('cmd', ChannelSettings(), rng)
        self.filter = MocapFilter()
        self.fm = FlightManager()
        self.steps_per_frame = 4                     # 800 Hz physics, 200 Hz mocap
        self.steps_per_cmd = 16                      # 50 Hz commands
        self.k = 0
        self.cmd = None
        self.truth: list = []

    def run(self, seconds: float) -> None:
        for _ in range(int(round(seconds * 800))):
            t = self.sim.time
            if self.k % self.steps_per_frame == 0:
                s = self.sim.truth('cf1')
                self.mocap.capture('cf1', t, s.position, s.quaternion)
                self.truth.append((t, s.position.copy(), s.velocity.copy()))
            for sample in self.mocap.due(t):
                _, est = self.filter.update(sample.stamp, sample.position, sample.quaternion)
                if est is not None:
                    self.fm.set_estimate(t, est.position, est.velocity, est.quaternion,
                                         stamp=est.stamp)
            if self.k % self.steps_per_cmd == 0:
                self.cmd = self.fm.step(t)
                self.radio.offer(RadioCommand(stamp=t, thrust=self.cmd.thrust,
                                              rates=self.cmd.rates, armed=self.cmd.armed,
                                              mocap_lost=self.cmd.mocap_lost))
            for delivered in self.radio.update(t):
                self.sim.send_command('cf1', delivered)
            self.sim.step(1)
            self.k += 1


@pytest.mark.timeout(300)
def test_takeoff_hover_at_one_metre_and_land(repo_root):
    loop = Loop(repo_root)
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
