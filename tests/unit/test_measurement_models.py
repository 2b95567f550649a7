"""Every estimator model of fma, found by walking the package (RotorPy's glob-and-check): each
``ProcessModel`` / ``MeasurementModel`` subclass needs an example below, and its Jacobian must
match central differences, ``linearize`` its parts, the sigma-point form the pointwise one, and a
scalar model's ``linearize_scalar`` its array interface."""
from __future__ import annotations

import importlib
import pkgutil

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import fma_estimator
from fma_estimator.core.attitude import (MeasurementModel, ProcessModel, ScalarMeasurementModel,
                                         numerical_jacobian)

R_REF = Rotation.from_rotvec([0.3, -0.2, 0.9]).as_matrix()
X9 = np.r_[0.3, -0.2, 1.0, 1.5, -0.7, 0.4, 0.0, 0.0, 0.0]
X6 = np.r_[1.0, -2.0, 4.0, 0.0, 0.0, 0.0]
SKELETONS = {'MeasurementTemplate'}          # mm_template.py: a file to copy, not a model


def _examples():
    """``{class name: (factory, state, input or None, Jacobian tolerance)}``; a new model
    without an entry here fails :func:`test_every_model_has_an_example`."""
    from fma_estimator.core.attitude.inertial_model import InertialProcess
    from fma_estimator.core.attitude.mekf import GyroBiasProcess
    from fma_estimator.core.uwb import UwbProcess, VehicleParams
    from fma_estimator.core.uwb.mm_accelerometer import AccelerometerAxis
    from fma_estimator.core.uwb.mm_range import RangeModel
    from fma_estimator.experiments.spinning_body import DirectionMeasurement, SpinningBodyProcess
    return {
        'InertialProcess': (lambda: InertialProcess(0.01, 9.0, 0.01), X9,
                            (np.array([0.5, -1.0, 2.0]), np.array([0.3, 0.2, 9.6]), 0.01), 1e-7),
        'GyroBiasProcess': (lambda: GyroBiasProcess(1e-4), np.r_[0.01, -0.02, 0.03, 0, 0, 0],
                            (np.array([0.8, -1.5, 2.5]), 1e-4), 1e-6),     # first order in dt
        'UwbProcess': (lambda: UwbProcess(VehicleParams(mass=0.5), (0.01, 0.01, 0.25), 9.0), X9,
                       (np.array([0.4, -0.6, 1.2]), 9.9, 1850.0, 0.01), 1e-6),
        'SpinningBodyProcess': (lambda: SpinningBodyProcess(1e-4), X6, 0.02, 1e-8),
        'RangeModel': (lambda: RangeModel(9, (-4.0, 3.0, 1.7), 0.01), X9, None, 1e-8),
        'AccelerometerAxis': (lambda: AccelerometerAxis(1).set(-0.4, 9.0), X9, None, 1e-8),
        'DirectionMeasurement': (lambda: DirectionMeasurement([0.0, 0.6, 0.8], 0.05), X6, None,
                                 1e-8),
    }


def discovered_models() -> list[type]:
    """Every model class defined in fma_estimator (all its modules imported)."""
    for info in pkgutil.walk_packages(fma_estimator.__path__, 'fma_estimator.'):
        if '.nodes' not in info.name:
            importlib.import_module(info.name)
    found, todo = [], [ProcessModel, MeasurementModel]
    while todo:
        for sub in todo.pop().__subclasses__():
            todo.append(sub)
            if sub.__module__.startswith('fma_estimator.') and sub is not ScalarMeasurementModel:
                found.append(sub)
    return sorted(set(found), key=lambda c: c.__name__)


MODELS = [c for c in discovered_models() if c.__name__ not in SKELETONS]


def test_every_model_has_an_example():
    names = {c.__name__ for c in MODELS}
    assert {'InertialProcess', 'RangeModel', 'UwbProcess', 'DirectionMeasurement'} <= names
    assert names == set(_examples()), 'give a new model an example in _examples()'


@pytest.mark.parametrize('cls', MODELS, ids=lambda c: c.__name__)
def test_model_jacobian_and_vectorised_forms(cls):
    factory, x, u, tol = _examples()[cls.__name__]
    model = factory()
    X = x + 0.05 * np.random.default_rng(1).standard_normal((4, x.size))
    if issubclass(cls, ProcessModel):
        f, F, Q = model.linearize(x, R_REF, u)
        assert np.allclose(f, model.step(x, R_REF, u), atol=1e-12)
        assert np.allclose(F, numerical_jacobian(lambda xx: model.step(xx, R_REF, u), x), atol=tol)
        assert Q.shape == (x.size, x.size) and np.allclose(Q, Q.T)
        assert np.allclose(model.step_points(X, R_REF, u), [model.step(xi, R_REF, u) for xi in X])
        return
    h, H, M = model.linearize(x, R_REF)
    m = np.atleast_1d(model.predict(x, R_REF)).size
    assert h.shape == (m,) and H.shape == (m, x.size) and M.shape == (m, m)    # the one contract
    assert np.allclose(h, model.predict(x, R_REF))
    assert np.allclose(H, numerical_jacobian(lambda xx: model.predict(xx, R_REF), x), atol=tol)
    assert np.allclose(H, model.jacobian(x, R_REF)) and np.allclose(M, model.noise(x, R_REF))
    assert np.allclose(model.predict_points(X, R_REF), [model.predict(xi, R_REF) for xi in X])
    if issubclass(cls, ScalarMeasurementModel):
        value, row, variance = model.linearize_scalar(x, R_REF)
        assert isinstance(value, float) and isinstance(variance, float) and row.shape == (x.size,)
        assert value == h[0] and np.array_equal(row, H[0]) and variance == M[0, 0]


def test_the_template_is_a_skeleton_that_says_so():
    from fma_estimator.core.attitude.mm_template import MeasurementTemplate
    with pytest.raises(NotImplementedError, match='skeleton'):
        MeasurementTemplate(9, 0.01).linearize_scalar(X9, R_REF)
