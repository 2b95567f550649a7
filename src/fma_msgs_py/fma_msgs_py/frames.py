"""Frame ids (REP 103 / REP 105): ENU world ``map``, FLU body ``<v>/base_link``."""
from __future__ import annotations

WORLD = 'map'
GRAVITY = (0.0, 0.0, -9.81)


def base_link(vehicle: str) -> str:
    """Body frame of a vehicle or ball."""
    return f'{vehicle}/base_link'


def imu_link(vehicle: str) -> str:
    """IMU frame (coincides with base_link in the simulated vehicles)."""
    return f'{vehicle}/imu_link'


def rotor_joint(vehicle: str, index: int) -> str:
    """Joint name of propeller ``index`` (1-based, P3 numbering: 1 front, 2 left, 3 rear, 4 right)."""
    return f'{vehicle}/rotor{index}'
