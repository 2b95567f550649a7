"""General multicopter model of P3 §2 with the propeller forces as inputs.

Every propeller i has a position r_i (from the centre of mass), a handedness
``spin_i`` = sign of kappa_f_i (eq. (3.53): -1 for the quadrocopter's propellers 1 and 3)
and thrust along z_B. With the forces f_i as inputs the rest of the propeller model follows
from (3.4)-(3.6):

* air-relative speed  s_i = spin_i sqrt(f_i / |kappa_f|)           (inverse of (3.4)),
* body-relative speed Omega_i = s_i - r (r = body yaw rate, (3.6)),
* reaction torque     tau_i = -kappa_tau s_i |s_i| = -spin_i (kappa_tau/|kappa_f|) f_i  (3.5),
* mechanical power    P_i = -tau_i Omega_i                          (3.7).

Lost propellers are removed from the model: no thrust, no torque, no angular momentum.
The body dynamics are (3.3) without the propeller spin-up term (P3 §4.2):

    I_B omega_dot = sum_i (r_i x z f_i + z tau_i) - ||omega|| K_d omega
                    - omega x (I_B omega + I_P sum_i s_i z)              (3.3), (3.8).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Z_B = np.array([0.0, 0.0, 1.0])


def skew(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """[[v]] with [[v]] b = v x b."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class Multicopter:
    """Physical parameters (SI) of a multicopter with parallel propeller axes (P3 §2)."""

    mass: float
    inertia: NDArray[np.float64]                 # I_B^B, 3x3, without the propellers
    positions: NDArray[np.float64]               # (N, 3) propeller centres r_Pi^B
    spins: NDArray[np.float64]                   # (N,) sign of kappa_f_i
    thrust_coefficient: float                    # |kappa_f|
    torque_coefficient: float                    # kappa_tau
    rotor_inertia: float                         # I_P,zz
    drag: NDArray[np.float64]                    # K_d^B, 3x3, eq. (3.8)
    gravity: float = 9.81
    thrust_min: float = 0.0                      # N per working propeller (actuator range)
    thrust_max: float = np.inf
    inertia_inv: NDArray[np.float64] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, 'inertia_inv', np.linalg.inv(self.inertia))

    @property
    def num_propellers(self) -> int:
        return len(self.spins)

    @classmethod
    def from_vehicle_model(cls, model, gravity: float = 9.81) -> 'Multicopter':
        """From an fma ``VehicleModel`` (config/vehicles/*.yaml)."""
        return cls(mass=model.mass, inertia=np.array(model.inertia, dtype=float),
                   positions=np.array(model.propeller_positions, dtype=float),
                   spins=np.array(model.spin_directions, dtype=float),
                   thrust_coefficient=model.thrust_coefficient,
                   torque_coefficient=model.torque_coefficient,
                   rotor_inertia=model.rotor_inertia,
                   drag=np.diag(np.asarray(model.drag_coefficients, dtype=float)),
                   gravity=gravity, thrust_min=model.thrust_min, thrust_max=model.thrust_max)

    def working(self, failed: tuple[int, ...]) -> NDArray[np.intp]:
        """0-based indices of the propellers that still work (``failed`` is 1-based)."""
        bad = set(failed)
        for i in bad:
            if not 1 <= i <= self.num_propellers:
                raise ValueError(f'propeller {i} does not exist (1..{self.num_propellers})')
        idx = np.array([i for i in range(self.num_propellers) if i + 1 not in bad], dtype=np.intp)
        if len(idx) == 0:
            raise ValueError('at least one propeller must work')
        return idx

    # --- propeller relations (3.4)-(3.7) -------------------------------------------------
    def air_speeds(self, forces: NDArray[np.float64], idx: NDArray[np.intp]) -> NDArray[np.float64]:
        """s_i of the working propellers ``idx`` giving ``forces`` (inverse of (3.4))."""
        return self.spins[idx] * np.sqrt(np.maximum(forces, 0.0) / self.thrust_coefficient)

    def reaction_torques(self, forces, idx) -> NDArray[np.float64]:
        """tau_i of (3.5) as a function of the force."""
        return -self.spins[idx] * self.torque_coefficient / self.thrust_coefficient * forces

    def power(self, forces, idx, yaw_rate: float) -> float:
        """Total mechanical power P_Sigma of (3.7) with Omega_i = s_i - r."""
        omega_rel = self.air_speeds(forces, idx) - yaw_rate
        return float(np.sum(-self.reaction_torques(forces, idx) * omega_rel))

    # --- rigid body (3.3) ------------------------------------------------------------------
    def angular_acceleration(self, forces: NDArray[np.float64], idx: NDArray[np.intp],
                             omega: NDArray[np.float64]) -> NDArray[np.float64]:
        """omega_dot^B of (3.3) (spin-up term neglected) for the working propellers ``idx``."""
        r = self.positions[idx]
        moment = np.cross(r, Z_B) * forces[:, None]
        torque = moment.sum(axis=0) + Z_B * self.reaction_torques(forces, idx).sum()
        torque -= np.linalg.norm(omega) * (self.drag @ omega)
        h = self.inertia @ omega + Z_B * self.rotor_inertia * self.air_speeds(forces, idx).sum()
        return self.inertia_inv @ (torque - np.cross(omega, h))
