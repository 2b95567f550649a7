"""MJCF model of the arena and its vehicles, generated from a :class:`WorldConfig`.

The arena (P4 §1) is a 10 x 10 x 10 m room centred on the origin in x/y with the floor
at z = 0 and net walls on the four sides. Each vehicle is a free body whose inertia is
the P3 body inertia plus the rotor inertias about z (the rotors turn with the body's yaw
rate; their own spin is handled in :mod:`propulsion`). Each propeller has two site
actuators, a thrust force and a reaction torque along the rotor axis, so any
propeller's input can be set or cut on its own. A vehicle with a ``net`` gets it drawn as a
massless cylinder without contacts; each ball of the world is a free sphere, parked out of
play (see :mod:`ball_bodies`).
"""
from __future__ import annotations

import numpy as np

from fma_msgs_py.config import BallConfig, VehicleModel, WorldConfig


def _fmt(values) -> str:
    return ' '.join(f'{float(v):.9g}' for v in np.ravel(values))


def vehicle_body_height(model: VehicleModel) -> float:
    """Height of the centre of mass above the floor when the vehicle stands on it."""
    return float(model.collision_half_size[2])


def _vehicle_xml(name: str, model: VehicleModel, position, yaw: float) -> tuple[str, str, str]:
    inertia = np.array(model.inertia, dtype=float)
    inertia[2, 2] += model.num_propellers * model.rotor_inertia
    full = _fmt([inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2],
                 inertia[1, 2]])
    hx, hy, hz = model.collision_half_size
    z0 = position[2] + vehicle_body_height(model)
    quat = _fmt([np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)])
    rotor_sites, visuals, actuators, sensors = [], [], [], []
    for i, (p, spin) in enumerate(zip(model.propeller_positions, model.spin_directions), 1):
        colour = '0.85 0.2 0.2 0.6' if i == 1 else '0.3 0.3 0.3 0.5'
        rotor_sites.append(f'<site name="{name}_rotor{i}" pos="{_fmt(p)}" size="0.005"/>')
        visuals.append(f'<geom name="{name}_arm{i}" type="capsule" fromto="0 0 0 {_fmt(p)}" '
                       f'size="0.008" contype="0" conaffinity="0" rgba="0.15 0.15 0.15 1" mass="0"/>')
        visuals.append(f'<geom name="{name}_prop{i}" type="cylinder" pos="{_fmt(p + [0, 0, 0.02])}" '
                       f'size="0.1 0.003" contype="0" conaffinity="0" rgba="{colour}" mass="0"/>')
        actuators.append(f'<general name="{name}_thrust{i}" site="{name}_rotor{i}" '
                         f'gear="0 0 1 0 0 0"/>')
        actuators.append(f'<general name="{name}_torque{i}" site="{name}_rotor{i}" '
                         f'gear="0 0 0 0 0 1"/>')
    if model.net is not None:      # visual only: massless, no contacts (catch_detection.py)
        net = model.net
        visuals.append(f'<geom name="{name}_net" type="cylinder" pos="0 0 {net.offset:.6g}" '
                       f'size="{net.radius:.6g} {net.depth / 2:.6g}" contype="0" conaffinity="0" '
                       f'rgba="0.9 0.9 0.9 0.3" mass="0"/>')
        visuals.append(f'<geom name="{name}_net_post" type="capsule" fromto="0 0 {hz:.6g} 0 0 '
                       f'{net.offset - net.depth / 2:.6g}" size="0.004" contype="0" '
                       f'conaffinity="0" rgba="0.15 0.15 0.15 1" mass="0"/>')
    sensors.append(f'<gyro name="{name}_gyro" site="{name}_imu"/>')
    sensors.append(f'<accelerometer name="{name}_accel" site="{name}_imu"/>')
    body = f'''
    <body name="{name}" pos="{_fmt([position[0], position[1], z0])}" quat="{quat}">
      <freejoint name="{name}_root"/>
      <inertial pos="0 0 0" mass="{model.mass:.9g}" fullinertia="{full}"/>
      <geom name="{name}_frame" type="box" size="{hx:.6g} {hy:.6g} {hz:.6g}" rgba="0.2 0.4 0.9 0.25"
            mass="0" friction="0.8 0.01 0.001"/>
      <site name="{name}_imu" pos="0 0 0" size="0.01"/>
      {"".join(rotor_sites)}
      {"".join(visuals)}
    </body>'''
    return body, ''.join(actuators), ''.join(sensors)


def ball_park_position(world: WorldConfig, index: int) -> tuple[float, float, float]:
    """Where ball ``index`` waits out of play: in a row 1 m outside the +x wall."""
    sx, sy, _ = world.size
    return (sx / 2 + 1.0, -sy / 2 + 0.5 + 0.25 * index, 1.0)


def _ball_xml(ball: BallConfig, position) -> str:
    """A free sphere; it bounces off floor, walls and vehicle frames (condim 6: rolling
    friction, so a ball on the floor comes to rest)."""
    return f'''
    <body name="{ball.name}" pos="{_fmt(position)}">
      <freejoint name="{ball.name}_root"/>
      <geom name="{ball.name}_geom" type="sphere" size="{ball.radius:.6g}" mass="{ball.mass:.9g}"
            rgba="1.0 0.55 0.0 1" condim="6" friction="0.8 0.005 0.002"/>
    </body>'''


def build_world_xml(world: WorldConfig) -> str:
    """MJCF text of the arena with every vehicle of ``world``."""
    sx, sy, sz = world.size
    dt = 1.0 / world.physics_rate_hz
    bodies, actuators, sensors = [], [], []
    for v in world.vehicles:
        b, a, s = _vehicle_xml(v.name, v.model, v.position, v.yaw)
        bodies.append(b)
        actuators.append(a)
        sensors.append(s)
    for i, ball in enumerate(world.balls):
        bodies.append(_ball_xml(ball, ball_park_position(world, i)))
    wall = 'rgba="0.6 0.6 0.6 0.15" contype="1" conaffinity="1"'
    return f'''<mujoco model="fma_arena">
  <option timestep="{dt:.9g}" gravity="0 0 {-world.gravity:.9g}" integrator="Euler"/>
  <visual><global offwidth="1280" offheight="720"/></visual>
  <worldbody>
    <light pos="0 0 {sz:.3g}" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="{sx / 2:.6g} {sy / 2:.6g} 0.1" rgba="0.35 0.35 0.4 1"
          friction="0.8 0.01 0.001"/>
    <geom name="net_px" type="box" pos="{sx / 2 + 0.01:.6g} 0 {sz / 2:.6g}"
          size="0.01 {sy / 2:.6g} {sz / 2:.6g}" {wall}/>
    <geom name="net_nx" type="box" pos="{-sx / 2 - 0.01:.6g} 0 {sz / 2:.6g}"
          size="0.01 {sy / 2:.6g} {sz / 2:.6g}" {wall}/>
    <geom name="net_py" type="box" pos="0 {sy / 2 + 0.01:.6g} {sz / 2:.6g}"
          size="{sx / 2:.6g} 0.01 {sz / 2:.6g}" {wall}/>
    <geom name="net_ny" type="box" pos="0 {-sy / 2 - 0.01:.6g} {sz / 2:.6g}"
          size="{sx / 2:.6g} 0.01 {sz / 2:.6g}" {wall}/>
    <geom name="net_top" type="box" pos="0 0 {sz + 0.01:.6g}" size="{sx / 2:.6g} {sy / 2:.6g} 0.01" {wall}/>
    {"".join(bodies)}
  </worldbody>
  <actuator>{"".join(actuators)}</actuator>
  <sensor>{"".join(sensors)}</sensor>
</mujoco>
'''
