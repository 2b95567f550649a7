"""Realism profiles: how far the simulated arena departs from its ideal models.

A profile (``config/profiles/<name>.yaml``) switches on the imperfections the thesis reports for
its real flights: translational aerodynamics (:mod:`aerodynamics`), per-vehicle deviations
(:mod:`vehicle_imperfections`), mocap occlusion bursts and marker swaps (:mod:`mocap_artifacts`),
bursty radio loss (:mod:`burst_loss`) and systematic UWB ranging errors (:mod:`uwb_bias`).
``ideal`` (every value zero) is the default and reproduces the idealised arena exactly.

A world file names its profile with ``profile: <name>``; the arena node's ``profile``
parameter and the experiments' ``--profile`` override it. Sections and keys::

    aerodynamics: {rotor_drag_perpendicular, rotor_drag_parallel, body_drag, thrust_inflow_gain,
                   rotor_drag_rotation_share, lift_asymmetry}
    air: {horizontal_std, vertical_std, time_constant}       (draughts, :mod:`air_motion`)
    vehicle: {seed, thrust_coefficient_spread, torque_coefficient_spread,
              motor_time_constant_spread, com_offset_std, gyro_scale_std, accel_scale_std,
              misalignment_std_deg, gyro_bias_walk, accel_bias_walk, gyro_vibration_std: [3],
              accel_vibration_std: [3], by_model: {model: {...}}, by_vehicle: {name: {...}}}
    mocap: {occlusion_rate_hz, occlusion_mean_s, marker_swap_rate_hz, marker_swap_mean_s,
            swap_yaw_deg, swap_offset}
    radio: {loss_probability, burst: {p_good_to_bad, p_bad_to_good, loss_good, loss_bad}}
    uwb: {anchor_bias: {id: m}, anchor_bias_std, orientation_linear, orientation_quadratic,
          drift_std, drift_time_constant, nlos_rate_hz, nlos_mean_s, nlos_bias_mean}
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

from fma_msgs_py.config import ConfigError, Section, load_yaml
from fma_sim.core.aerodynamics import AeroParams
from fma_sim.core.air_motion import AirMotionSettings
from fma_sim.core.burst_loss import BurstSettings, GilbertElliottSettings
from fma_sim.core.mocap_artifacts import MocapArtifactSettings
from fma_sim.core.uwb_bias import UwbBiasSettings
from fma_sim.core.vehicle_imperfections import ImperfectionSpread, VehicleImperfections

PROFILE_DIR = Path('config/profiles')
DEFAULT_PROFILE = 'ideal'


@dataclass(frozen=True)
class RadioImperfections:
    loss_probability: float = 0.0          # independent drops per slot, beside the channel's own
    burst: GilbertElliottSettings = field(default_factory=GilbertElliottSettings)

    @property
    def active(self) -> bool:
        return self.loss_probability > 0.0 or self.burst.active


@dataclass(frozen=True)
class RealismProfile:
    name: str = DEFAULT_PROFILE
    aerodynamics: AeroParams = field(default_factory=AeroParams)
    air: AirMotionSettings = field(default_factory=AirMotionSettings)
    vehicles: ImperfectionSpread = field(default_factory=ImperfectionSpread)
    mocap: MocapArtifactSettings = field(default_factory=MocapArtifactSettings)
    radio: RadioImperfections = field(default_factory=RadioImperfections)
    uwb: UwbBiasSettings = field(default_factory=UwbBiasSettings)
    source: str = ''

    def vehicle(self, name: str, num_propellers: int = 4,
                model: str | None = None) -> VehicleImperfections:
        try:
            return self.vehicles.for_vehicle(name, num_propellers, model)
        except ValueError as exc:
            raise ConfigError(f'{self.source or self.name}: {exc}') from None


IDEAL = RealismProfile()


def vehicle_draw(profile: RealismProfile, draw: int) -> RealismProfile:
    """The profile with its vehicles drawn afresh: draw ``k`` uses the vehicle seed ``seed + k``
    (draw 0 is the profile itself). One draw is one vehicle of the lab's kind."""
    if draw < 0:
        raise ValueError(f'vehicle draw must be >= 0, got {draw}')
    return replace(profile, vehicles=replace(profile.vehicles, seed=profile.vehicles.seed + draw))


def _numbers(s: Section, spec: dict[str, float]) -> dict[str, float]:
    return {k: s.number(k, d) for k, d in spec.items()}


def parse_profile(data, origin: str, name: str) -> RealismProfile:
    """A :class:`RealismProfile` from a profile mapping; ConfigError names file, key, value."""
    top = Section(data if data is not None else {}, origin)
    top.string('name', name)
    a = top.section('aerodynamics', {})
    aero = AeroParams(**_numbers(a, {k: 0.0 for k in (
        'rotor_drag_perpendicular', 'rotor_drag_parallel', 'body_drag', 'thrust_inflow_gain',
        'lift_asymmetry')}
        | {'rotor_drag_rotation_share': 1.0}))
    a.done()
    w = top.section('air', {})
    air = AirMotionSettings(**_numbers(w, {'horizontal_std': 0.0, 'vertical_std': 0.0,
                                           'time_constant': 10.0}))
    w.done()
    v = top.section('vehicle', {})
    manual = v._get('by_vehicle', {}) or {}
    if not isinstance(manual, dict) or not all(isinstance(x, dict) for x in manual.values()):
        raise v.error('by_vehicle', 'must map vehicle names to mappings of values')
    per_model = v._get('by_model', {}) or {}
    if not isinstance(per_model, dict) or not all(isinstance(x, dict) for x in per_model.values()):
        raise v.error('by_model', 'must map vehicle model names to mappings of values')
    spread = ImperfectionSpread(
        seed=v.integer('seed', 0, minimum=0),
        misalignment_std=math.radians(v.number('misalignment_std_deg', 0.0, minimum=0.0)),
        by_vehicle={str(k): dict(x) for k, x in manual.items()},
        by_model={str(k): dict(x) for k, x in per_model.items()},
        gyro_vibration_std=tuple(v.vector('gyro_vibration_std', 3, [0.0] * 3, nonnegative=True)),
        accel_vibration_std=tuple(v.vector('accel_vibration_std', 3, [0.0] * 3,
                                           nonnegative=True)),
        **{k: v.number(k, 0.0, minimum=0.0) for k in (
            'thrust_coefficient_spread', 'torque_coefficient_spread', 'motor_time_constant_spread',
            'com_offset_std', 'gyro_scale_std', 'accel_scale_std', 'gyro_bias_walk',
            'accel_bias_walk')})
    v.done()
    m = top.section('mocap', {})
    mocap = MocapArtifactSettings(
        occlusion=BurstSettings(m.number('occlusion_rate_hz', 0.0, minimum=0.0),
                                m.number('occlusion_mean_s', 0.0, minimum=0.0)),
        marker_swap=BurstSettings(m.number('marker_swap_rate_hz', 0.0, minimum=0.0),
                                  m.number('marker_swap_mean_s', 0.0, minimum=0.0)),
        swap_yaw=math.radians(m.number('swap_yaw_deg', 90.0)),
        swap_offset=m.number('swap_offset', 0.03))
    m.done()
    r = top.section('radio', {})
    b = r.section('burst', {})
    burst = GilbertElliottSettings(**{k: b.number(k, d, minimum=0.0, maximum=1.0) for k, d in (
        ('p_good_to_bad', 0.0), ('p_bad_to_good', 1.0), ('loss_good', 0.0), ('loss_bad', 1.0))})
    b.done()
    radio = RadioImperfections(r.number('loss_probability', 0.0, minimum=0.0, maximum=1.0), burst)
    r.done()
    u = top.section('uwb', {})
    table = u._get('anchor_bias', {}) or {}
    if not isinstance(table, dict) or not all(isinstance(x, (int, float)) for x in table.values()):
        raise u.error('anchor_bias', 'must map anchor ids to biases in m')
    uwb = UwbBiasSettings(
        anchor_bias={int(k): float(x) for k, x in table.items()},
        nlos=BurstSettings(u.number('nlos_rate_hz', 0.0, minimum=0.0),
                           u.number('nlos_mean_s', 0.0, minimum=0.0)),
        **_numbers(u, {'anchor_bias_std': 0.0, 'orientation_linear': 0.0,
                       'orientation_quadratic': 0.0, 'drift_std': 0.0,
                       'drift_time_constant': 5.0, 'nlos_bias_mean': 0.3}))
    u.done()
    top.done()
    profile = RealismProfile(name, aero, air, spread, mocap, radio, uwb, origin)
    try:
        aero.check()
        air.check()
        if air.active and not aero.active:
            raise ValueError('air moves but no aerodynamics feels it: set aerodynamics too')
        burst.check('radio.burst')
        uwb.check()
        for manual_name in spread.by_vehicle:
            spread.for_vehicle(manual_name)
        for model_name in spread.by_model:
            spread.for_vehicle('', model=model_name)
    except ValueError as exc:
        raise ConfigError(f'{origin}: {exc}') from None
    return profile


def profile_path(ref: str, base: str | Path | None = None) -> Path:
    """The file of profile ``ref`` (a name in ``config/profiles/`` or a path to a YAML file);
    ``base`` (a world file) is also searched: ``<world dir>/../profiles/``."""
    if ref.endswith(('.yaml', '.yml')):
        return Path(ref)
    candidates = [PROFILE_DIR / f'{ref}.yaml']
    if base is not None:
        candidates.insert(0, Path(base).resolve().parent.parent / 'profiles' / f'{ref}.yaml')
    for c in candidates:
        if c.is_file():
            return c
    known = sorted({p.stem for c in candidates for p in c.parent.glob('*.yaml')})
    raise ConfigError(f'unknown realism profile {ref!r} (known: {", ".join(known) or "none"}; '
                      f'looked in {", ".join(str(c.parent) for c in candidates)})')


def load_profile(ref: str | None, base: str | Path | None = None) -> RealismProfile:
    """Profile ``ref`` (name or path); ``None``, '' and 'ideal' without a file give :data:`IDEAL`."""
    if not ref:
        ref = DEFAULT_PROFILE
    try:
        path = profile_path(ref, base)
    except ConfigError:
        if ref == DEFAULT_PROFILE:
            return IDEAL
        raise
    return parse_profile(load_yaml(path), str(path), Path(path).stem)


def equip_mocap(profile: RealismProfile, mocap, rng) -> None:
    """Give a :class:`~fma_sim.core.mocap_model.MocapModel` the profile's artifacts."""
    if profile.mocap.active:
        from fma_sim.core.mocap_artifacts import MocapArtifacts
        mocap.artifacts = MocapArtifacts(profile.mocap, rng)


def equip_radio(profile: RealismProfile, channel, rng) -> None:
    """Give a :class:`~fma_sim.core.radio_link.RadioChannel` the profile's losses: the burst
    channel, and independent drops combined with the channel's own."""
    radio = profile.radio
    if radio.burst.active:
        from fma_sim.core.burst_loss import GilbertElliott
        channel.burst = GilbertElliott(radio.burst, rng)
    if radio.loss_probability > 0.0:
        own = channel.settings.loss_probability if channel.loss_probability is None \
            else channel.loss_probability
        channel.loss_probability = 1.0 - (1.0 - own) * (1.0 - radio.loss_probability)


def equip_ranging(profile: RealismProfile, ranging, rng) -> None:
    """Give a :class:`~fma_sim.core.uwb_ranging.TwoWayRanging` the profile's systematic errors."""
    if profile.uwb.active:
        from fma_sim.core.uwb_bias import UwbBiasModel
        try:
            ranging.bias = UwbBiasModel(profile.uwb, [a.id for a in ranging.anchors], rng)
        except ValueError as exc:
            raise ConfigError(f'{profile.source or profile.name}: {exc}') from None
