"""Emergency level-hover controller of P4 §4.2 on the onboard estimate.

x channel, eq. (4.24): q_c = -2 zeta omega_n theta - (omega_n^2 / g) v_x, which with
theta' = q_c and v_x'' ~ g theta' (4.23) gives v_x'' + 2 zeta omega_n v_x' + omega_n^2 v_x = 0
(4.25). The y channel mirrors it with the sign of (4.16): p_c = -2 zeta omega_n phi +
(omega_n^2 / g) v_y. Yaw rate is commanded to zero (P4 assumes constant yaw).

Angle limit (P4: "|theta| < 60 deg"): (4.24) is written as a first-order angle loop,
q_c = -2 zeta omega_n (theta - theta_d) with theta_d = -omega_n v_x / (2 zeta g), and theta_d is
clipped to the limit, so the law is exactly (4.24) inside it and the angle never leaves it
(our reading of the limit).

Collective, eq. (4.30): c = g / (cos theta cos phi) (zero vertical acceleration), or
(g - a_descent) / (cos theta cos phi) during the crash landing; the cosines are floored at the
angle limit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from fma_failsafe.core.blind_hover.params import ControllerParams


@dataclass(frozen=True)
class EmergencyCommand:
    thrust: float                         # c, m/s^2
    rates: tuple[float, float, float]     # p_c, q_c, r_c (rad/s)


def emergency_command(roll: float, pitch: float, vx: float, vy: float,
                      params: ControllerParams, descent_accel: float = 0.0,
                      thrust_scale: float = 1.0) -> EmergencyCommand:
    """Body-rate and collective command of (4.24)/(4.30) from yawed-frame estimates.

    ``descent_accel`` > 0 lowers the vertical target acceleration (crash landing, P4 §4.3);
    ``thrust_scale`` divides the collective by the calibrated thrust factor (P4 §5.2)."""
    g, zeta, wn, lim = params.gravity, params.damping_ratio, params.natural_frequency, \
        params.max_angle
    k_angle = 2.0 * zeta * wn
    k_vel = wn / (2.0 * zeta * g)        # (omega_n^2 / g) / (2 zeta omega_n)
    pitch_target = min(max(-k_vel * vx, -lim), lim)
    roll_target = min(max(k_vel * vy, -lim), lim)
    q_c = -k_angle * (pitch - pitch_target)
    p_c = -k_angle * (roll - roll_target)
    r_max = params.max_rate
    p_c = min(max(p_c, -r_max), r_max)
    q_c = min(max(q_c, -r_max), r_max)
    floor = math.cos(lim)
    tilt = max(math.cos(pitch), floor) * max(math.cos(roll), floor)
    thrust = (g - descent_accel) / (tilt * thrust_scale)
    return EmergencyCommand(thrust=thrust, rates=(p_c, q_c, 0.0))
