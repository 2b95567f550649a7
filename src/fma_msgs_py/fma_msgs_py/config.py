"""Vehicle and world configuration files: schema, loading and validation.

Every problem is reported as a :class:`ConfigError` whose message names the file,
the key path and the offending value, e.g.
``config/vehicles/x.yaml: mass: must be > 0, got -0.5``.
"""
from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

NAME_RE = re.compile(r'^[a-z][a-z0-9_]*$')
_REQUIRED = object()


class ConfigError(ValueError):
    """A configuration file or parameter that cannot be used; the message says why."""


def load_yaml(path: str | Path) -> Any:
    """Parse a YAML file, turning syntax errors into a :class:`ConfigError` with line/column."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ConfigError(f'{path}: cannot read: {exc.strerror}') from None
    try:
        return yaml.safe_load(text)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        where = f'{path}:{mark.line + 1}:{mark.column + 1}' if mark else str(path)
        raise ConfigError(f'{where}: YAML syntax error: {exc.problem}') from None
    except yaml.YAMLError as exc:
        raise ConfigError(f'{path}: YAML error: {exc}') from None


class Section:
    """Typed access to one mapping of a config file, tracking unknown keys."""

    def __init__(self, data: Any, origin: str, path: str = '') -> None:
        if not isinstance(data, dict):
            raise ConfigError(f'{origin}: {path or "top level"}: expected a mapping, '
                              f'got {type(data).__name__}')
        self.data, self.origin, self.path = data, origin, path
        self._used: set[str] = set()

    def _where(self, key: str) -> str:
        return f'{self.origin}: {self.path + "." if self.path else ""}{key}'

    def error(self, key: str, problem: str) -> ConfigError:
        return ConfigError(f'{self._where(key)}: {problem}')

    def _get(self, key: str, default: Any) -> Any:
        self._used.add(key)
        if key in self.data:
            return self.data[key]
        if default is _REQUIRED:
            raise self.error(key, 'missing (required)')
        return default

    def number(self, key: str, default: Any = _REQUIRED, *, minimum: float | None = None,
               maximum: float | None = None, strict_minimum: bool = False) -> float:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(key, f'must be a number, got {value!r}')
        value = float(value)
        if not math.isfinite(value):
            raise self.error(key, f'must be finite, got {value}')
        if minimum is not None and (value <= minimum if strict_minimum else value < minimum):
            raise self.error(key, f'must be {">" if strict_minimum else ">="} {minimum:g}, '
                                  f'got {value:g}')
        if maximum is not None and value > maximum:
            raise self.error(key, f'must be <= {maximum:g}, got {value:g}')
        return value

    def positive(self, key: str, default: Any = _REQUIRED) -> float:
        return self.number(key, default, minimum=0.0, strict_minimum=True)

    def integer(self, key: str, default: Any = _REQUIRED, *, minimum: int | None = None) -> int:
        value = self._get(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f'must be an integer, got {value!r}')
        if minimum is not None and value < minimum:
            raise self.error(key, f'must be >= {minimum}, got {value}')
        return value

    def vector(self, key: str, length: int, default: Any = _REQUIRED, *,
               nonnegative: bool = False) -> np.ndarray:
        value = self._get(key, default)
        if (not isinstance(value, (list, tuple)) or len(value) != length
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
            raise self.error(key, f'must be a list of {length} numbers, got {value!r}')
        arr = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise self.error(key, f'must be finite, got {value!r}')
        if nonnegative and np.any(arr < 0):
            raise self.error(key, f'entries must be >= 0, got {value!r}')
        return arr

    def string(self, key: str, default: Any = _REQUIRED, *, pattern: re.Pattern | None = None,
               choices: tuple[str, ...] | None = None) -> str:
        value = self._get(key, default)
        if not isinstance(value, str):
            raise self.error(key, f'must be a string, got {value!r}')
        if pattern is not None and not pattern.match(value):
            raise self.error(key, f'{value!r} is not a valid name (lower-case letters, digits, _)')
        if choices is not None and value not in choices:
            raise self.error(key, f'{value!r} is not one of {", ".join(choices)}')
        return value

    def boolean(self, key: str, default: Any = _REQUIRED) -> bool:
        value = self._get(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f'must be true or false, got {value!r}')
        return value

    def section(self, key: str, default: Any = _REQUIRED) -> Section:
        value = self._get(key, default)
        return Section({} if value is None else value, self.origin,
                       f'{self.path + "." if self.path else ""}{key}')

    def sections(self, key: str) -> list[Section]:
        value = self._get(key, _REQUIRED)
        if not isinstance(value, list) or not value:
            raise self.error(key, f'must be a non-empty list, got {value!r}')
        base = f'{self.path + "." if self.path else ""}{key}'
        return [Section(v, self.origin, f'{base}[{i}]') for i, v in enumerate(value)]

    def done(self) -> None:
        """Reject keys the schema does not know (typos are the commonest config bug)."""
        for key in self.data:
            if key not in self._used:
                close = difflib.get_close_matches(str(key), sorted(self._used), n=1)
                hint = f' (did you mean {close[0]!r}?)' if close else ''
                raise self.error(str(key), f'unknown key{hint}')


# --- vehicle model ------------------------------------------------------------------------
@dataclass(frozen=True)
class ImuConfig:
    """IMU noise model: white noise given as densities, constant biases (body frame)."""

    rate_hz: float = 800.0
    gyro_noise_density: float = 1.0e-4      # rad/s/sqrt(Hz)
    accel_noise_density: float = 2.0e-3     # m/s^2/sqrt(Hz)
    gyro_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)
    accel_bias: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def gyro_std(self) -> float:
        return self.gyro_noise_density * math.sqrt(self.rate_hz)

    @property
    def accel_std(self) -> float:
        return self.accel_noise_density * math.sqrt(self.rate_hz)


@dataclass(frozen=True)
class FirmwareConfig:
    """Onboard firmware (P4 §2.3): 800 Hz body-rate loop on the gyro, mixer, safety timeout."""

    rate_hz: float = 800.0
    rate_gains: tuple[float, float, float] = (60.0, 60.0, 25.0)   # 1/s, first-order rate loop
    command_timeout: float = 0.5      # s without a command -> motors off
    max_rate: float = 20.0            # rad/s, commanded body rates are clipped to this


@dataclass(frozen=True)
class NetConfig:
    """Catching net (P1 §9, Fig. 1.6): a body-fixed cylinder whose centre sits ``offset``
    above the centre of mass along body z. A ball whose centre enters it with a relative
    speed up to ``catch_speed_limit`` is caught. Visual only in MuJoCo (massless, no contacts:
    the vehicle's ``mass`` and ``inertia`` include the net)."""

    offset: float = 0.18              # m, P1 §9
    radius: float = 0.2               # m, net opening (not given in P1)
    depth: float = 0.1                # m, height of the catch cylinder
    catch_speed_limit: float = 10.0   # m/s, largest ball speed relative to the net it holds


@dataclass(frozen=True)
class VehicleModel:
    """Physical quadrocopter model (P3 §2.1, §5.1), SI units, FLU body frame.

    Propellers in plus configuration: 1 front (+x), 2 left (+y), 3 rear, 4 right;
    propellers 1 and 3 spin in the negative z direction (thrust coefficient sign
    (-1)^i, eq. (3.53)) so their drag torque points along +z.
    """

    name: str
    mass: float
    inertia: np.ndarray                       # 3x3, body, without propellers
    arm_length: float
    thrust_coefficient: float                 # |kappa_f|, N s^2/rad^2
    torque_coefficient: float                 # kappa_tau, N m s^2/rad^2
    rotor_inertia: float                      # I_P,zz, kg m^2
    drag_coefficients: np.ndarray             # diag K_d, N m s^2/rad^2, eq. (3.8)
    motor_time_constant: float                # s
    thrust_min: float                         # N per propeller while armed
    thrust_max: float                         # N per propeller
    collision_half_size: tuple[float, float, float] = (0.2, 0.2, 0.04)
    firmware: FirmwareConfig = field(default_factory=FirmwareConfig)
    imu: ImuConfig = field(default_factory=ImuConfig)
    net: NetConfig | None = None              # catching net (P1 §9); None = no net

    @property
    def num_propellers(self) -> int:
        return 4

    @property
    def propeller_positions(self) -> np.ndarray:
        """(4, 3) propeller centres relative to the centre of mass."""
        arm = self.arm_length
        return np.array([[arm, 0, 0], [0, arm, 0], [-arm, 0, 0], [0, -arm, 0]], dtype=float)

    @property
    def spin_directions(self) -> np.ndarray:
        """Sign of each propeller's speed about +z_B in normal flight: (-1, +1, -1, +1)."""
        return np.array([-1.0, 1.0, -1.0, 1.0])

    @property
    def torque_to_thrust(self) -> float:
        """kappa = kappa_tau / kappa_f (m): reaction torque per newton of thrust."""
        return self.torque_coefficient / self.thrust_coefficient


def parse_vehicle_model(data: Any, origin: str) -> VehicleModel:
    s = Section(data, origin)
    inertia_raw = s._get('inertia', _REQUIRED)
    if isinstance(inertia_raw, list) and len(inertia_raw) == 9:
        inertia = s.vector('inertia', 9).reshape(3, 3)
    else:
        inertia = np.diag(s.vector('inertia', 3, nonnegative=True))
    if not np.allclose(inertia, inertia.T) or np.any(np.linalg.eigvalsh(inertia) <= 0):
        raise s.error('inertia', 'must be symmetric positive definite')
    fw = s.section('firmware', {})
    firmware = FirmwareConfig(
        rate_hz=fw.positive('rate_hz', 800.0),
        rate_gains=tuple(fw.vector('rate_gains', 3, [60.0, 60.0, 25.0], nonnegative=True)),
        command_timeout=fw.positive('command_timeout', 0.5),
        max_rate=fw.positive('max_rate', 20.0))
    fw.done()
    im = s.section('imu', {})
    imu = ImuConfig(
        rate_hz=im.positive('rate_hz', 800.0),
        gyro_noise_density=im.number('gyro_noise_density', 1.0e-4, minimum=0.0),
        accel_noise_density=im.number('accel_noise_density', 2.0e-3, minimum=0.0),
        gyro_bias=tuple(im.vector('gyro_bias', 3, [0.0, 0.0, 0.0])),
        accel_bias=tuple(im.vector('accel_bias', 3, [0.0, 0.0, 0.0])))
    im.done()
    net = None
    if s.data.get('net') is not None:
        ns = s.section('net')
        net = NetConfig(offset=ns.positive('offset', 0.18), radius=ns.positive('radius', 0.2),
                        depth=ns.positive('depth', 0.1),
                        catch_speed_limit=ns.positive('catch_speed_limit', 10.0))
        ns.done()
    else:
        s._used.add('net')
    model = VehicleModel(
        name=s.string('name', pattern=NAME_RE),
        mass=s.positive('mass'),
        inertia=inertia,
        arm_length=s.positive('arm_length'),
        thrust_coefficient=s.positive('thrust_coefficient'),
        torque_coefficient=s.positive('torque_coefficient'),
        rotor_inertia=s.number('rotor_inertia', minimum=0.0),
        drag_coefficients=s.vector('drag_coefficients', 3, nonnegative=True),
        motor_time_constant=s.positive('motor_time_constant'),
        thrust_min=s.number('thrust_min', minimum=0.0),
        thrust_max=s.positive('thrust_max'),
        collision_half_size=tuple(s.vector('collision_half_size', 3, [0.2, 0.2, 0.04])),
        firmware=firmware, imu=imu, net=net)
    s.done()
    if model.thrust_min >= model.thrust_max:
        raise s.error('thrust_min', f'must be below thrust_max ({model.thrust_max:g} N), '
                                    f'got {model.thrust_min:g}')
    if 4 * model.thrust_max <= model.mass * 9.81:
        raise s.error('thrust_max', f'{model.thrust_max:g} N per propeller cannot lift '
                                    f'{model.mass:g} kg')
    return model


def load_vehicle_model(path: str | Path) -> VehicleModel:
    return parse_vehicle_model(load_yaml(path), str(path))


# --- world ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class VehicleSpawn:
    """One vehicle in the world: its name (topic namespace), model and start pose."""

    name: str
    model: VehicleModel
    position: tuple[float, float, float]
    yaw: float = 0.0


@dataclass(frozen=True)
class BallConfig:
    """A ball (P1 §9): a sphere with quadratic air drag ``F = -drag_coefficient |v| v``.

    The default drag coefficient is 1/2 rho C_d A for a sphere of the default radius
    (rho 1.2 kg/m^3, C_d 0.47): 1.1e-3 kg/m. P1 gives neither the ball nor its drag."""

    name: str
    mass: float = 0.03                # kg
    radius: float = 0.035             # m
    drag_coefficient: float = 1.1e-3  # kg/m

    @property
    def drag_per_mass(self) -> float:
        """Drag coefficient divided by the mass (1/m): acceleration = -k |v| v."""
        return self.drag_coefficient / self.mass


@dataclass(frozen=True)
class WorldConfig:
    """The arena (P4 §1: a 10 x 10 x 10 m room, nets on the sides, padded floor)."""

    size: tuple[float, float, float]
    vehicles: tuple[VehicleSpawn, ...]
    physics_rate_hz: float = 800.0
    gravity: float = 9.81
    balls: tuple[BallConfig, ...] = ()
    profile: str = 'ideal'            # realism profile (config/profiles/, fma_sim.core.profile)

    def ball(self, name: str) -> BallConfig:
        for b in self.balls:
            if b.name == name:
                return b
        known = ', '.join(b.name for b in self.balls) or 'none'
        raise ConfigError(f'unknown ball {name!r} (this world has: {known})')

    @property
    def ball_names(self) -> list[str]:
        return [b.name for b in self.balls]

    def vehicle(self, name: str) -> VehicleSpawn:
        for v in self.vehicles:
            if v.name == name:
                return v
        known = ', '.join(v.name for v in self.vehicles)
        raise ConfigError(f'unknown vehicle {name!r} (this world has: {known})')

    @property
    def vehicle_names(self) -> list[str]:
        return [v.name for v in self.vehicles]


def _resolve_model(ref: str, world_path: Path, s: Section, key: str) -> VehicleModel:
    candidates = [world_path.parent / ref] if ref.endswith(('.yaml', '.yml')) else [
        world_path.parent / 'vehicles' / f'{ref}.yaml',
        world_path.parent.parent / 'vehicles' / f'{ref}.yaml']
    for c in candidates:
        if c.is_file():
            return load_vehicle_model(c)
    known = sorted({p.stem for c in candidates for p in c.parent.glob('*.yaml')})
    raise s.error(key, f'unknown vehicle model {ref!r} (known: {", ".join(known) or "none"}; '
                       f'looked in {", ".join(str(c.parent) for c in candidates)})')


def load_world(path: str | Path) -> WorldConfig:
    """Load a world file; vehicle models are looked up in ``vehicles/`` beside or above it."""
    path = Path(path)
    s = Section(load_yaml(path), str(path))
    arena = s.section('arena', {})
    size = arena.vector('size', 3, [10.0, 10.0, 10.0])
    if np.any(size <= 0.5):
        raise arena.error('size', f'every side must be > 0.5 m, got {size.tolist()}')
    rate = arena.positive('physics_rate_hz', 800.0)
    gravity = arena.positive('gravity', 9.81)
    arena.done()
    vehicles = []
    for v in s.sections('vehicles'):
        name = v.string('name', pattern=NAME_RE)
        model = _resolve_model(v.string('model'), path, v, 'model')
        position = v.vector('position', 3, [0.0, 0.0, 0.0])
        half = np.asarray(size) / 2
        if abs(position[0]) > half[0] or abs(position[1]) > half[1] or not 0 <= position[2] <= size[2]:
            raise v.error('position', f'{position.tolist()} is outside the arena')
        vehicles.append(VehicleSpawn(name=name, model=model, position=tuple(position),
                                     yaw=v.number('yaw', 0.0)))
        v.done()
    balls = []
    for b in (s.sections('balls') if s.data.get('balls') not in (None, []) else []):
        balls.append(BallConfig(name=b.string('name', pattern=NAME_RE),
                                mass=b.positive('mass', 0.03), radius=b.positive('radius', 0.035),
                                drag_coefficient=b.number('drag_coefficient', 1.1e-3,
                                                          minimum=0.0)))
        b.done()
    s._used.add('balls')
    profile = s.string('profile', 'ideal')
    s.done()
    names = [v.name for v in vehicles]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise s.error('vehicles', f'duplicate vehicle names: {", ".join(dup)}')
    ball_names = [b.name for b in balls]
    dup = sorted({n for n in ball_names if ball_names.count(n) > 1 or n in names})
    if dup:
        raise s.error('balls', f'duplicate body names: {", ".join(dup)} (balls and vehicles '
                               f'share one namespace)')
    return WorldConfig(size=tuple(size), vehicles=tuple(vehicles), physics_rate_hz=rate,
                       gravity=gravity, balls=tuple(balls), profile=profile)
