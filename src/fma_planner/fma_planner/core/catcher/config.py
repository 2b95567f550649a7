"""Parameters of the primitive-sampling ball catcher (P1 §9), with the paper's values where
it gives them and the project's documented choices where it does not."""
from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY = (0.0, 0.0, -9.81)


@dataclass(frozen=True)
class CatcherConfig:
    """Everything the candidate search needs (SI units)."""

    # input limits of the catching and stopping primitives (P1 §9) and the test's section
    f_min: float = 5.0                   # m/s^2
    f_max: float = 25.0                  # m/s^2
    w_max: float = 20.0                  # rad/s
    min_section: float = 0.02            # s, Delta tau of the recursive input test
    gravity: tuple[float, float, float] = GRAVITY
    # catch geometry
    net_offset: float = 0.18             # m from the centre of mass to the net, along body z
    # candidate counts (P1 §9: at most 20 times, 49 normals, 10 thrusts)
    max_catch_times: int = 20
    min_time_step: float = 0.02          # s, >= the controller period
    min_catch_time: float = 0.06         # s, earliest catch after the planning instant
    min_catch_height: float = 0.4        # m, lowest ball height a catch may happen at
    normal_grid: int = 7                 # normals = normal_grid^2, centred on -v_ball
    normal_spread_deg: float = 30.0      # deg, half-width of the normal grid (per direction)
    max_end_tilt_deg: float = 60.0       # deg from vertical; steeper end normals are dropped
    thrust_count: int = 10               # end thrusts in [f_min, f_max], both included
    # stopping primitives (P1 §9: 6 durations from 2 s down to 0.25 s, first feasible wins)
    stop_durations: tuple[float, ...] = (2.0, 1.5, 1.0, 0.75, 0.5, 0.25)
    stop_search: str = 'lazy'            # 'lazy': in cost order until one stops; 'all'
    stop_max_distance: float = 0.0       # m from the catch point a stop may travel; 0 = any
    stop_chunk: int = 16                 # catch candidates per lazy stopping batch
    # safe flight space of the centre of mass (box test, P1 §4.2)
    box_lower: tuple[float, float, float] = (-4.5, -4.5, 0.3)
    box_upper: tuple[float, float, float] = (4.5, 4.5, 6.0)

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
