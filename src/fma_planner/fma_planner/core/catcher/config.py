"""Parameters of the primitive-sampling ball catcher (P1 §9), with the paper's values where
it gives them and the project's documented choices where it does not."""
from __future__ import annotations

import math
from dataclasses import dataclass

from fma_msgs_py.dataclass_params import param

GRAVITY = (0.0, 0.0, -9.81)


@dataclass(frozen=True)
class CatcherConfig:
    """Everything the candidate search needs (SI units)."""

    # input limits of the catching and stopping primitives (P1 §9) and the test's section
    f_min: float = param(5.0, 'min mass-normalised thrust (m/s^2)')
    f_max: float = param(25.0, 'max mass-normalised thrust (m/s^2)')
    w_max: float = param(20.0, 'max body rate (rad/s)')
    min_section: float = param(0.02, 'smallest section of the input test (s)')
    gravity: tuple[float, float, float] = GRAVITY
    # catch geometry
    net_offset: float = param(0.18, 'net centre above the centre of mass (m)')
    # candidate counts (P1 §9: at most 20 times, 49 normals, 10 thrusts)
    max_catch_times: int = param(20, 'catch times per cycle (at most)')
    min_time_step: float = param(0.02, 'smallest spacing of catch times (s)')
    min_catch_time: float = param(0.06, 'earliest catch after now (s); closer = commit')
    min_catch_height: float = param(0.4, 'lowest ball height of a catch (m)')
    normal_grid: int = param(7, 'end normals per direction (grid^2 normals)')
    normal_spread_deg: float = param(30.0,
        'half-width of the normal grid (deg)')
    max_end_tilt_deg: float = param(60.0, 'steepest end normal from vertical (deg)')
    thrust_count: int = param(10, 'end thrusts in [f_min, f_max]')
    # stopping primitives (P1 §9: 6 durations from 2 s down to 0.25 s, first feasible wins)
    stop_durations: tuple[float, ...] = param((2.0, 1.5, 1.0, 0.75, 0.5, 0.25),
        'stopping primitive durations, tried in order (s)')
    stop_search: str = param('lazy', "'lazy' (cost order) or 'all' survivors")
    stop_max_distance: float = param(0.0,
        'farthest a stop may travel from the catch (m); 0 = no limit')
    stop_chunk: int = param(16, 'survivors per lazy stopping batch')
    # safe flight space of the centre of mass (box test, P1 §4.2)
    box_lower: tuple[float, float, float] = param((-4.5, -4.5, 0.3),
        'safe box lower corner (m)', length=3)
    box_upper: tuple[float, float, float] = param((4.5, 4.5, 6.0),
        'safe box upper corner (m)', length=3)

    def __post_init__(self) -> None:
        positive = ('f_max', 'w_max', 'min_section', 'min_time_step', 'min_catch_time',
                    'normal_spread_deg', 'max_end_tilt_deg')
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'catcher {name}: must be finite and > 0, got {value}')
        if not (0.0 <= self.f_min < self.f_max):
            raise ValueError(f'catcher f_min: must be in [0, f_max={self.f_max}), got {self.f_min}')
        if not (math.isfinite(self.stop_max_distance) and self.stop_max_distance >= 0.0):
            raise ValueError(f'catcher stop_max_distance: must be >= 0, got '
                             f'{self.stop_max_distance}')
        if not (math.isfinite(self.net_offset) and self.net_offset >= 0.0):
            raise ValueError(f'catcher net_offset: must be >= 0, got {self.net_offset}')
        for name in ('max_catch_times', 'normal_grid', 'thrust_count', 'stop_chunk'):
            value = getattr(self, name)
            if not (isinstance(value, int) and value >= 1):
                raise ValueError(f'catcher {name}: must be an integer >= 1, got {value!r}')
        if self.normal_spread_deg >= 89.0 or self.max_end_tilt_deg > 180.0:
            raise ValueError('catcher normal_spread_deg must be < 89 and max_end_tilt_deg <= 180')
        if not self.stop_durations or not all(math.isfinite(d) and d > 0.0
                                              for d in self.stop_durations):
            raise ValueError(f'catcher stop_durations: need positive values, got '
                             f'{list(self.stop_durations)}')
        if self.stop_search not in ('lazy', 'all'):
            raise ValueError(f"catcher stop_search: expected 'lazy' or 'all', got "
                             f'{self.stop_search!r}')
        for name in ('gravity', 'box_lower', 'box_upper'):
            values = getattr(self, name)
            if len(values) != 3 or not all(math.isfinite(v) for v in values):
                raise ValueError(f'catcher {name}: expected 3 finite values, got {list(values)}')
        if any(lo >= hi for lo, hi in zip(self.box_lower, self.box_upper)):
            raise ValueError(f'catcher box: lower {list(self.box_lower)} must be below upper '
                             f'{list(self.box_upper)}')

    @property
    def candidates_per_time(self) -> int:
        return self.normal_grid * self.normal_grid * self.thrust_count


@dataclass(frozen=True)
class CatcherNodeSettings:
    """The catcher node's own rates and report policy (the search's are :class:`CatcherConfig`)."""

    rate_hz: float = param(50.0, 'planning rate (Hz, sim time)', minimum=1.0, maximum=500.0)
    trajectory_rate_hz: float = param(
        50.0, 'samples per second of the catching part of the published trajectory',
        minimum=10.0, maximum=1000.0)
    stop_rate_hz: float = param(20.0, 'samples per second of its stopping part', minimum=5.0,
                                maximum=1000.0)
    candidates_rate_hz: float = param(5.0, 'rate of the candidate markers (Hz)', minimum=0.1,
                                      maximum=5.0)
    candidates_max: int = param(60, 'candidate primitives per marker message', minimum=1,
                                maximum=1000)
    infeasible_report_cycles: int = param(
        5, "cycles in a row without any plan before 'no feasible catch' is logged and announced "
        '(once per throw)', minimum=1)
    prediction_rate_hz: float = param(10.0, 'rate of the ball prediction path (Hz)', minimum=0.1,
                                      maximum=50.0)
