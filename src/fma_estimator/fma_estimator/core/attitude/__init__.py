"""Kalman filtering with an attitude (P5): EKF-A, UKF-A, the attitude reset and the MEKF.

Conventions (see :mod:`.rotations`): ``R`` maps body to world coordinates (scipy's
``as_matrix``), the filter attitude is ``R = R_ref rot(delta)`` with the Rodrigues error
``delta`` in the body frame, and the state is ``x = (xi, delta)`` with ``delta`` LAST.

Modules: :mod:`.rotations` (operators of §2), :mod:`.sigma_points` ((5.58)-(5.61)),
:mod:`.reset` (Theorem 1, Procedures 1 and 2, modes ``none`` / ``first_order`` /
``unscented``), :mod:`.interfaces` (the model contract), :mod:`.ekf_attitude` (§6.2),
:mod:`.ukf_attitude` (§6.3), :mod:`.mekf` (Appendix A), :mod:`.mm_template` (the skeleton of
a new measurement model), :mod:`.inertial_model` (9-state IMU model). The validation
experiments (spinning body, reset ensembles, NEES/NIS) are in :mod:`fma_estimator.experiments`.
"""
from .ekf_attitude import EKFA
from .mekf import MEKF
from .interfaces import (MeasurementModel, ProcessModel, ScalarLinearization, ScalarMeasurementModel,
                         numerical_jacobian)
from .reset import ResetMode, UnscentedResetSettings
from .ukf_attitude import UKFA

__all__ = ['EKFA', 'UKFA', 'MEKF', 'ProcessModel', 'MeasurementModel', 'ScalarMeasurementModel',
           'ScalarLinearization', 'numerical_jacobian', 'ResetMode', 'UnscentedResetSettings']
