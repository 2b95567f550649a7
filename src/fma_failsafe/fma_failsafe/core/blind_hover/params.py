"""Parameters of the blind-hover failsafe (P4 §4-§5); defaults are the thesis's values."""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

GRAVITY = 9.81


def _check_positive(obj: object, names: tuple[str, ...]) -> None:
    for name in names:
        value = getattr(obj, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise ValueError(f'blind hover parameter {name} must be > 0, got {value!r}')


@dataclass(frozen=True)
class EstimatorParams:
    """Onboard lateral estimator, eqs. (4.17)-(4.22)."""

    dt: float = 1.25e-3                  # s, onboard cycle (P4 §2.3: 800 Hz)
    delay_cycles: int = 21               # N: age of an offboard update in cycles (P4 §5.1)
    model_weight: float = 0.5            # lambda of (4.18) (not reported in P4: ours)
    replay: str = 'stored'               # (4.22) with the stored angles, or 'rebased' angles
    delay_source: str = 'fixed'          # 'fixed': age N (P4); 'stamp': age from the update's
                                         # capture stamp on the shared sim clock (ours)
    max_delay_cycles: int = 400          # history kept for 'stamp' ages (older: clipped)
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        _check_positive(self, ('dt', 'gravity'))
        if not (isinstance(self.delay_cycles, int) and 0 <= self.delay_cycles <= 10000):
            raise ValueError(f'blind hover parameter delay_cycles must be an integer in '
                             f'[0, 10000], got {self.delay_cycles!r}')
        if not 0.0 <= self.model_weight < 1.0:
            raise ValueError(f'blind hover parameter model_weight (lambda) must be in [0, 1), '
                             f'got {self.model_weight!r}')
        if not (isinstance(self.max_delay_cycles, int) and 1 <= self.max_delay_cycles <= 100000):
            raise ValueError(f'blind hover parameter max_delay_cycles must be an integer in '
                             f'[1, 100000], got {self.max_delay_cycles!r}')
        if self.delay_source not in ('fixed', 'stamp'):
            raise ValueError(f"blind hover parameter delay_source must be 'fixed' or 'stamp', "
                             f'got {self.delay_source!r}')
        if self.replay not in ('stored', 'rebased'):
            raise ValueError(f"blind hover parameter replay must be 'stored' or 'rebased', "
                             f'got {self.replay!r}')


@dataclass(frozen=True)
class ControllerParams:
    """Emergency controller, eqs. (4.24) and (4.30)."""

    damping_ratio: float = 0.7           # zeta (P4 §5.1)
    natural_frequency: float = 2.0       # omega_n, rad/s (P4 §5.1)
    max_angle_deg: float = 60.0          # |theta|, |phi| limit (P4 §4.2)
    max_rate: float = 10.0               # rad/s, clip of the commanded body rates (ours)
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        _check_positive(self, ('damping_ratio', 'natural_frequency', 'max_rate', 'gravity'))
        if not 0.0 < self.max_angle_deg < 89.0:
            raise ValueError(f'blind hover parameter max_angle_deg must be in (0, 89), '
                             f'got {self.max_angle_deg!r}')

    @property
    def max_angle(self) -> float:
        return math.radians(self.max_angle_deg)


@dataclass(frozen=True)
class SwitchingParams:
    """Switching logic of P4 §4.3 (Fig. 4.4)."""

    command_timeout: float = 0.1         # s without a radio command = command channel lost (ours)
    hover_duration: float = 2.0          # s of emergency hover
    descent_accel: float = 1.0           # m/s^2: crash landing at c = g - this
    floor_height: float = 0.0            # m, height of the floor the descent time is counted to
    max_update_age: float = 2.0          # s, entry check: last offboard update younger than this
    max_entry_angle_deg: float = 60.0    # entry check: |roll|, |pitch| below this
    max_entry_speed: float = 10.0        # m/s, entry check: estimated speed below this

    def __post_init__(self) -> None:
        _check_positive(self, ('command_timeout', 'hover_duration', 'descent_accel',
                               'max_update_age', 'max_entry_angle_deg', 'max_entry_speed'))
        if not math.isfinite(self.floor_height):
            raise ValueError('blind hover parameter floor_height must be finite')


@dataclass(frozen=True)
class CalibrationParams:
    """Static calibration of P4 §5.2."""

    initial_window: float = 2.0          # s of gyro averaging after power-on
    hover_window: float = 2.0            # s of stationary hover per in-flight calibration
    hover_max_speed: float = 0.05        # m/s: "stationary" (offboard estimate)
    hover_max_rate: float = 0.05         # rad/s: "stationary" (offboard estimate)
    enabled: bool = True

    def __post_init__(self) -> None:
        _check_positive(self, ('initial_window', 'hover_window', 'hover_max_speed',
                               'hover_max_rate'))


@dataclass(frozen=True)
class BlindHoverParams:
    estimator: EstimatorParams = EstimatorParams()
    controller: ControllerParams = ControllerParams()
    switching: SwitchingParams = SwitchingParams()
    calibration: CalibrationParams = CalibrationParams()

    @staticmethod
    def from_flat(values: dict[str, object]) -> 'BlindHoverParams':
        """Build from ``{'<group>.<name>': value}`` (the node's parameter names); unknown keys
        raise a ValueError naming them."""
        groups = {'estimator': EstimatorParams, 'controller': ControllerParams,
                  'switching': SwitchingParams, 'calibration': CalibrationParams}
        kwargs: dict[str, dict[str, object]] = {g: {} for g in groups}
        for key, value in values.items():
            group, _, name = key.partition('.')
            known = {f.name for f in fields(groups[group])} if group in groups else set()
            if name not in known:
                raise ValueError(f'unknown blind hover parameter {key!r}')
            kwargs[group][name] = value
        return BlindHoverParams(**{g: cls(**kwargs[g]) for g, cls in groups.items()})

    def flat(self) -> dict[str, object]:
        """``{'<group>.<name>': value}`` of every parameter (the node declares these)."""
        out: dict[str, object] = {}
        for group in ('estimator', 'controller', 'switching', 'calibration'):
            part = getattr(self, group)
            for f in fields(part):
                out[f'{group}.{f.name}'] = getattr(part, f.name)
        return out
