"""Propeller and rotor dynamics of a multicopter (P3 §2.1).

Per propeller i (body-relative speed Omega_i about z_B, air-relative speed
s_i = Omega_i + r, eq. (3.6)):

* motor lag: first-order response of Omega_i to its command (P3 §5.3, 15 ms),
* thrust  f_i   =  kappa_f_i s_i |s_i|, kappa_f_i = spin_i |kappa_f|  (eqs. (3.4), (3.53)),
* torque  tau_i = -kappa_tau s_i |s_i|                                 (eq. (3.5)),
* rotational drag tau_d = -||omega|| K_d omega                          (eq. (3.8)),
* rotor angular momentum: the terms of eq. (3.3) not already in the rigid body
  (whose z inertia includes the rotors turning at the yaw rate):
  -sum_i I_P Omega_dot_i z_B - omega x (sum_i I_P Omega_i z_B).

A lost propeller contributes no thrust, torque or angular momentum.

A real vehicle's propellers and motors differ from the model (:mod:`vehicle_imperfections`):
per-propeller factors on kappa_f, kappa_tau and the motor lag, unknown to the firmware, whose
thrust command still inverts the nominal (3.4). ``thrusts`` are the forces produced;
``nominal_thrusts`` what an ESC-speed based estimate (P6 (6.4)) would compute from the speeds.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from fma_msgs_py.config import VehicleModel
from fma_sim.core.vehicle_imperfections import VehicleImperfections


class Propulsion:
    """Rotor states of one vehicle and the forces they produce."""

    def __init__(self, model: VehicleModel,
                 imperfections: VehicleImperfections | None = None) -> None:
        self.model = model
        self.spin = model.spin_directions.copy()
        self.kappa_f = model.thrust_coefficient
        self.kappa_tau = model.torque_coefficient
        self.rotor_inertia = model.rotor_inertia
        self.drag = np.asarray(model.drag_coefficients, dtype=float)
        self.tau_m = model.motor_time_constant
        self.speeds = np.zeros(model.num_propellers)        # body-relative Omega_i, rad/s
        self.speed_rates = np.zeros(model.num_propellers)   # Omega_dot_i
        self.working = np.ones(model.num_propellers)        # 1.0 working, 0.0 lost
        self.spin_kappa_f = self.spin * self.kappa_f
        self.thrusts = np.zeros(model.num_propellers)
        self.torques = np.zeros(model.num_propellers)
        self.nominal_thrusts = self.thrusts
        self.exact = imperfections is None or imperfections.propulsion_neutral
        if not self.exact:
            self.tau_m = self.tau_m * np.asarray(imperfections.motor_time_constant_scale)
            self.true_kappa_f = self.spin_kappa_f * np.asarray(imperfections.thrust_scale)
            self.true_kappa_tau = self.kappa_tau * np.asarray(imperfections.torque_scale)

    def speed_for_thrust(self, thrust: NDArray[np.float64], yaw_rate: float) -> NDArray[np.float64]:
        """Body-relative speed command giving ``thrust`` (N) at steady state, inverting (3.4)."""
        s = self.spin * np.sqrt(np.maximum(thrust, 0.0) / self.kappa_f)
        return s - yaw_rate

    def step(self, speed_command: NDArray[np.float64], omega: NDArray[np.float64],
             dt: float) -> None:
        """Advance the motor lag by ``dt`` and update thrusts/torques at body rate ``omega``."""
        if self.exact:
            alpha = 1.0 - math.exp(-dt / self.tau_m)
        else:
            alpha = 1.0 - np.exp(-dt / self.tau_m)
        new = (self.speeds + alpha * (speed_command - self.speeds)) * self.working
        self.speed_rates = (new - self.speeds) / dt
        self.speeds = new
        s = new + float(omega[2])
        s_abs = s * np.abs(s) * self.working
        if self.exact:
            self.thrusts = self.nominal_thrusts = self.spin_kappa_f * s_abs
            self.torques = -self.kappa_tau * s_abs
        else:
            self.nominal_thrusts = self.spin_kappa_f * s_abs
            self.thrusts = self.true_kappa_f * s_abs
            self.torques = -self.true_kappa_tau * s_abs

    def air_speeds(self, omega_z: float) -> NDArray[np.float64]:
        """Propeller speeds relative to the air, ``s_i = Omega_i + r`` (3.6)."""
        return (self.speeds + omega_z) * self.working

    def body_torque(self, omega: NDArray[np.float64]) -> NDArray[np.float64]:
        """Drag (3.8) plus rotor momentum torques of (3.3), body frame."""
        wx, wy, wz = float(omega[0]), float(omega[1]), float(omega[2])
        norm = math.sqrt(wx * wx + wy * wy + wz * wz)
        kx, ky, kz = self.drag
        # speeds/speed_rates of lost propellers are held at zero, so plain sums are right
        h_z = self.rotor_inertia * float(self.speeds.sum())
        hdot_z = self.rotor_inertia * float(self.speed_rates.sum())
        # drag (3.8) and -omega x (0, 0, h_z) - (0, 0, hdot_z)
        return np.array([-norm * kx * wx - wy * h_z, -norm * ky * wy + wx * h_z,
                         -norm * kz * wz - hdot_z])

    def cut(self, index: int) -> None:
        """Remove propeller ``index`` (1-based): no thrust, torque or momentum from now on."""
        if not 1 <= index <= len(self.working):
            raise ValueError(f'propeller index must be 1..{len(self.working)}, got {index}')
        self.working[index - 1] = 0.0
        self.speeds[index - 1] = 0.0

    def restore(self) -> None:
        self.working[:] = 1.0
