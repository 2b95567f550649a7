"""The UWB + IMU estimator of P6 built on the EKF-A of P5 (Crazyflie-style layout).

:mod:`.process_model` (the 9-state dynamics (6.14)-(6.17)), one ``mm_<sensor>.py`` per
measurement (:mod:`.mm_range` (6.10), :mod:`.mm_accelerometer` (6.18)) and
:mod:`.estimator` (input handling, gating, resets, the published estimate).
"""
from .estimator import Estimate, EstimatorSettings, UwbEstimator
from .process_model import UwbProcess, VehicleParams

__all__ = ['Estimate', 'EstimatorSettings', 'UwbEstimator', 'UwbProcess', 'VehicleParams']
