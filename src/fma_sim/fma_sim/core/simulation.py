"""The arena simulation: MuJoCo physics, propulsion, onboard firmware and IMU of every vehicle.

Pure Python + MuJoCo (no ROS), so it runs inside the arena node, in benchmarks and in
single-process experiments alike::

    world = load_world('config/worlds/single.yaml')
    sim = ArenaSimulation(world, seed=1)
    sim.send_command('cf1', RadioCommand(stamp=sim.time, thrust=9.81, rates=(0, 0, 0)))
    sim.balls.throw('ball1', Throw(position=(3, 0, 1.2), velocity=(-3, 0, 4)))   # balls
    sim.step(800)                      # one second at the 800 Hz physics/firmware rate
    sim.contacts.pop_events()          # vehicle-vehicle collisions since the last call
    state = sim.truth('cf1')           # BodyState: world position/velocity, body rates
    imu = sim.imu('cf1')               # latest ImuSample (noise and bias applied)

One physics step is one firmware cycle (``world.physics_rate_hz``, 800 Hz by default):
each step reads the IMU, runs the firmware on the gyro, advances the motors and
applies per-propeller thrust and reaction torque through MuJoCo site actuators, and
the drag and rotor-momentum torques through ``xfrc_applied``.

The realism profile (:mod:`profile`; the world's ``profile:`` or the ``profile`` argument) adds
translational aerodynamics (:mod:`aerodynamics`: rotor drag, body drag, thrust at angle of
attack, through ``xfrc_applied`` and the thrust actuators; in air that moves, :mod:`air_motion`)
and each vehicle's imperfections
(:mod:`vehicle_imperfections`: propeller/motor spread, centre-of-mass offset, IMU errors). The
``ideal`` profile leaves every step exactly as without it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import ConfigError, VehicleSpawn, WorldConfig
from fma_msgs_py.quaternion import ros_from_mujoco
from fma_msgs_py.records import BodyState, ImuSample, RadioCommand, RotorState
from fma_sim.core.aerodynamics import Aerodynamics
from fma_sim.core.air_motion import AirMotion
from fma_sim.core.ball_bodies import ArenaBalls
from fma_sim.core.firmware import Firmware
from fma_sim.core.imu_model import ImuModel
from fma_sim.core.profile import RealismProfile, load_profile
from fma_sim.core.propulsion import Propulsion
from fma_sim.core.vehicle_contacts import VehicleContacts
from fma_sim.core.world_model import build_world_xml


@dataclass
class _Vehicle:
    spawn: VehicleSpawn
    body_id: int
    qpos: slice
    qvel: slice
    thrust_ctrl: NDArray[np.intp]
    torque_ctrl: NDArray[np.intp]
    gyro_adr: int
    accel_adr: int
    firmware: Firmware
    propulsion: Propulsion
    imu_model: ImuModel
    gyro: NDArray[np.float64]
    accel: NDArray[np.float64]
    aero: Aerodynamics | None = None
    air: AirMotion | None = None          # draughts at the vehicle (None = still air)
    hover_speed: float = 1.0              # rad/s, rotor speed that carries the weight


class ArenaSimulation:
    """All vehicles of one world, stepped together."""

    def __init__(self, world: WorldConfig, seed: int = 0,
                 profile: RealismProfile | str | None = None) -> None:
        """``profile``: a profile or its name/path; None = the world's ``profile``."""
        self.world = world
        if not isinstance(profile, RealismProfile):
            profile = load_profile(profile or world.profile)
        self.profile = profile
        self.model = mujoco.MjModel.from_xml_string(build_world_xml(world))
        self.data = mujoco.MjData(self.model)
        self.dt = float(self.model.opt.timestep)
        self.rng = np.random.default_rng(seed)
        self.steps = 0
        self._vehicles: dict[str, _Vehicle] = {}
        for spawn in world.vehicles:
            self._vehicles[spawn.name] = self._bind(spawn)
        self.balls = ArenaBalls(self.model, self.data, world, {   # see ball_bodies.py
            n: (v.body_id, v.qpos, v.qvel, v.spawn.model) for n, v in self._vehicles.items()})
        self.contacts = VehicleContacts(self.model, self.data, {   # vehicle-vehicle collisions
            n: v.body_id for n, v in self._vehicles.items()}, {
            n: tuple(v.spawn.model.collision_half_size) for n, v in self._vehicles.items()})
        mujoco.mj_forward(self.model, self.data)
        for v in self._vehicles.values():
            self._read_imu(v)

    def _bind(self, spawn: VehicleSpawn) -> _Vehicle:
        m, name = self.model, spawn.name
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f'{name}_root')
        qadr, vadr = int(m.jnt_qposadr[joint]), int(m.jnt_dofadr[joint])

        def actuator(kind: str, i: int) -> int:
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f'{name}_{kind}{i}')

        n = spawn.model.num_propellers
        imperfect = self.profile.vehicle(name, n, spawn.model.name)
        if imperfect.neutral:
            imperfect = None
        aero = None
        if self.profile.aerodynamics.active:
            centre = np.zeros(3) if imperfect is None else np.asarray(imperfect.com_offset)
            aero = Aerodynamics(self.profile.aerodynamics,
                                spawn.model.propeller_positions - centre)
        if imperfect is not None:
            m.body_ipos[body] = imperfect.com_offset
        walk_rng = np.random.default_rng([self.rng.integers(2 ** 32), body]) \
            if imperfect is not None else None
        air = AirMotion(self.profile.air, self.dt,
                        np.random.default_rng([self.rng.integers(2 ** 32), body, 1])) \
            if aero is not None and self.profile.air.active else None
        return _Vehicle(
            spawn=spawn, body_id=body, qpos=slice(qadr, qadr + 7), qvel=slice(vadr, vadr + 6),
            thrust_ctrl=np.array([actuator('thrust', i) for i in range(1, n + 1)]),
            torque_ctrl=np.array([actuator('torque', i) for i in range(1, n + 1)]),
            gyro_adr=int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR,
                                                        f'{name}_gyro')]),
            accel_adr=int(m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR,
                                                         f'{name}_accel')]),
            firmware=Firmware(spawn.model), propulsion=Propulsion(spawn.model, imperfect),
            imu_model=ImuModel(spawn.model.imu, self.rng, imperfect, walk_rng),
            gyro=np.zeros(3), accel=np.zeros(3), aero=aero, air=air,
            hover_speed=math.sqrt(spawn.model.mass * self.world.gravity
                                  / (n * spawn.model.thrust_coefficient)))

    # --- queries --------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def vehicle_names(self) -> list[str]:
        return list(self._vehicles)

    def _vehicle(self, name: str) -> _Vehicle:
        try:
            return self._vehicles[name]
        except KeyError:
            raise ConfigError(f'unknown vehicle {name!r} (the arena has: '
                              f'{", ".join(self._vehicles)})') from None

    def truth(self, name: str) -> BodyState:
        """Ground truth: world position/velocity, attitude (xyzw), body angular velocity."""
        v = self._vehicle(name)
        qpos, qvel = self.data.qpos[v.qpos], self.data.qvel[v.qvel]
        return BodyState(stamp=self.time, position=qpos[:3].copy(),
                         quaternion=ros_from_mujoco(qpos[3:7]), velocity=qvel[:3].copy(),
                         angular_velocity=qvel[3:6].copy())

    def imu(self, name: str) -> ImuSample:
        """The IMU sample the firmware used in the last step."""
        v = self._vehicle(name)
        cfg = v.imu_model
        return ImuSample(stamp=self.time, accel=tuple(v.accel), gyro=tuple(v.gyro),
                         accel_variance=cfg.accel_std ** 2, gyro_variance=cfg.gyro_std ** 2)

    def rotors(self, name: str) -> RotorState:
        p = self._vehicle(name).propulsion
        return RotorState(stamp=self.time, speeds=tuple(p.speeds),
                          thrusts=tuple(p.nominal_thrusts))

    def motors_on(self, name: str) -> bool:
        return self._vehicle(name).firmware.motors_on

    def firmware(self, name: str) -> Firmware:
        """The onboard firmware of a vehicle (mode, onboard controllers, last thrust command)."""
        return self._vehicle(name).firmware

    def install_onboard_controller(self, name: str, mode: str, controller) -> None:
        """Give vehicle ``name`` an onboard controller for ``mode`` (see ``firmware.py``);
        without one, the firmware loads the controller registered for the mode by entry point."""
        self._vehicle(name).firmware.install_onboard_controller(mode, controller)

    # --- inputs ---------------------------------------------------------------------------
    def send_command(self, name: str, command: RadioCommand) -> None:
        """A radio command reaches the vehicle's firmware now."""
        self._vehicle(name).firmware.receive(command, self.time)

    def cut_propeller(self, name: str, index: int) -> None:
        self._vehicle(name).propulsion.cut(index)

    def set_failed_propellers(self, name: str, failed: set[int]) -> None:
        """Exactly the propellers in ``failed`` (1-based) are lost; the others work."""
        p = self._vehicle(name).propulsion
        p.restore()
        for index in sorted(failed):
            p.cut(index)

    def failed_propellers(self, name: str) -> list[int]:
        p = self._vehicle(name).propulsion
        return [i + 1 for i, ok in enumerate(p.working) if not ok]

    def propeller_counts(self) -> dict[str, int]:
        return {n: v.spawn.model.num_propellers for n, v in self._vehicles.items()}

    def set_pose(self, name: str, position, yaw: float = 0.0) -> None:
        """Teleport a vehicle (at rest) – for tests and scenario resets."""
        v = self._vehicle(name)
        self.data.qpos[v.qpos] = [*position, np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)]
        self.data.qvel[v.qvel] = 0.0
        mujoco.mj_forward(self.model, self.data)

    def set_state(self, name: str, position, quaternion_xyzw, velocity=(0.0, 0.0, 0.0),
                  angular_velocity=(0.0, 0.0, 0.0), rotor_speeds=None) -> None:
        """Put a vehicle in a given motion (world velocity, body rates, body-relative rotor
        speeds) - for experiments that start in flight, e.g. at a relaxed hover."""
        v = self._vehicle(name)
        x, y, z, w = (float(a) for a in quaternion_xyzw)
        self.data.qpos[v.qpos] = [*position, w, x, y, z]
        self.data.qvel[v.qvel] = [*velocity, *angular_velocity]
        if rotor_speeds is not None:
            v.propulsion.speeds = np.asarray(rotor_speeds, dtype=float) * v.propulsion.working
        mujoco.mj_forward(self.model, self.data)
        self._read_imu(v)

    # --- stepping -------------------------------------------------------------------------
    def _read_imu(self, v: _Vehicle) -> None:
        s = self.data.sensordata
        if not v.imu_model.exact:       # propeller vibration grows with the rotor speed
            v.imu_model.vibration_scale = float(np.abs(v.propulsion.speeds).mean()) / v.hover_speed
        v.gyro, v.accel = v.imu_model.measure(s[v.gyro_adr:v.gyro_adr + 3],
                                              s[v.accel_adr:v.accel_adr + 3])

    def _apply_aerodynamics(self, v: _Vehicle, omega: NDArray[np.float64]) -> None:
        """Propulsion plus :mod:`aerodynamics` loads on vehicle ``v`` for the coming step."""
        data, p = self.data, v.propulsion
        rot = data.xmat[v.body_id].reshape(3, 3)
        velocity = data.qvel[v.qvel.start:v.qvel.start + 3]
        if v.air is not None:                 # air-relative velocity (air_motion.py)
            velocity = velocity - v.air.step()
        loads = v.aero.loads(rot, velocity, omega, p.air_speeds(float(omega[2])), p.thrusts)
        data.ctrl[v.thrust_ctrl] = p.thrusts * loads.thrust_factor
        data.ctrl[v.torque_ctrl] = p.torques * loads.thrust_factor
        data.xfrc_applied[v.body_id, :3] = rot @ loads.force_body + loads.force_world
        data.xfrc_applied[v.body_id, 3:] = rot @ (p.body_torque(omega) + loads.torque_body)

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics/firmware steps."""
        data, dt, balls, contacts = self.data, self.dt, self.balls, self.contacts
        for _ in range(n):
            now = float(data.time)
            for v in self._vehicles.values():
                thrust_cmd = v.firmware.update(v.gyro, now)
                omega = data.qvel[v.qvel.start + 3:v.qvel.stop]
                p = v.propulsion
                p.step(p.speed_for_thrust(thrust_cmd, float(v.gyro[2])), omega, dt)
                if v.aero is not None:
                    self._apply_aerodynamics(v, omega)
                    continue
                data.ctrl[v.thrust_ctrl] = p.thrusts
                data.ctrl[v.torque_ctrl] = p.torques
                rot = data.xmat[v.body_id].reshape(3, 3)
                data.xfrc_applied[v.body_id, 3:] = rot @ p.body_torque(omega)
            if balls.active:
                balls.before_step()
            mujoco.mj_step(self.model, data)
            if balls.active:
                balls.after_step()
            if contacts.active:
                contacts.after_step()
            for v in self._vehicles.values():
                self._read_imu(v)
        self.steps += n
