"""Render README screenshots headless with MuJoCo's offscreen renderer (MUJOCO_GL=egl).

Runs the single-process experiment machinery of ``fma_failsafe.experiments`` and records the
MuJoCo state every 10 ms through a recording subclass of the arena core; then renders a strip
of frames around the event with a camera following the vehicle, lost propellers painted yellow,
each frame titled with its sim time and the failsafe state. Writes ``docs/images/*.png``:

* ``propeller_failure.png``: P3, propeller 4 cut in hover, the relaxed hover takes over;
* ``blind_hover.png``: P4, mocap lost at 2 m/s, emergency hover, descent, motors off;
* ``catch.png``: P1 §9, a ball caught in the net, posed from a recorded catch flight
  (``--catch-bag DIR``: the live graph of ``config/launch/catch.yaml`` recorded with a throw).

Usage: MUJOCO_GL=egl python tools/render_screenshots.py [--out docs/images] [--only NAME ...]
       [--catch-bag DIR]
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault('MUJOCO_GL', 'egl')

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
VEHICLE = 'cf1'
LOST = np.array([1.0, 0.9, 0.0, 1.0])      # lost propellers: yellow (the model's props are red/blue)


def recording_class(base):
    """``base`` (ArenaSimulation) that keeps (time, qpos, lost propellers) every 10 ms."""
    class Recording(base):
        instances: list = []

        def __init__(self, *args, **kwargs) -> None:
            super().__init__(*args, **kwargs)
            self.snapshots: list[tuple[float, np.ndarray, list[int]]] = []
            self._every = max(1, int(round(0.01 / self.dt)))
            self._k = 0
            Recording.instances.append(self)

        def step(self, n: int = 1) -> None:
            super().step(n)
            self._k += n
            if self._k % self._every == 0:
                self.snapshots.append((self.time, self.data.qpos.copy(),
                                       list(self.failed_propellers(VEHICLE))))
    return Recording


def render_strip(sim, picks: list[tuple[float, str]], path: Path, title: str,
                 distance: float = 1.6, size: tuple[int, int] = (480, 400),
                 follow: tuple[str, ...] = (VEHICLE,)) -> None:
    """One frame per (sim time, caption) from the recorded snapshots, side by side; the
    camera looks at the mean position of the ``follow`` bodies."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    model, data = sim.model, mujoco.MjData(sim.model)
    renderer = mujoco.Renderer(model, height=size[1], width=size[0])
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, VEHICLE)
    followed = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, b) for b in follow]
    props = {i: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f'{VEHICLE}_prop{i}')
             for i in range(1, 5)}
    original = model.geom_rgba.copy()
    times = np.array([s[0] for s in sim.snapshots])
    fig, axes = plt.subplots(1, len(picks), figsize=(4.2 * len(picks), 4.0))
    for ax, (t, caption) in zip(np.atleast_1d(axes), picks):
        k = int(np.clip(np.searchsorted(times, t), 0, len(times) - 1))
        stamp, qpos, lost = sim.snapshots[k]
        data.qpos[:] = qpos
        mujoco.mj_forward(model, data)
        model.geom_rgba[:] = original
        for i in lost:
            model.geom_rgba[props[i]] = LOST
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = np.mean([data.xpos[b] for b in followed], axis=0)
        cam.distance, cam.azimuth, cam.elevation = distance, 135.0, -22.0
        renderer.update_scene(data, camera=cam)
        ax.imshow(renderer.render())
        z = data.xpos[body][2]
        ax.set_title(f't = {stamp:.2f} s, z = {z:.2f} m\n{caption}', fontsize=9)
        ax.axis('off')
    model.geom_rgba[:] = original
    fig.suptitle(title, fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    fig.savefig(path, dpi=90)
    plt.close(fig)
    renderer.close()
    print(f'wrote {path}', file=sys.stderr)


def propeller_failure(out: Path) -> None:
    from fma_failsafe.experiments import flight
    from fma_msgs_py.config import load_world

    flight.ArenaSimulation = recording_class(flight.ArenaSimulation)
    print('flying P3: hover, cut propeller 4 at 3 s, relaxed hover ...', file=sys.stderr)
    result = flight.fly_propeller_cut(load_world(ROOT / 'config/worlds/single.yaml'), (4,),
                                      cut_time=3.0, after=8.0)
    sim = flight.ArenaSimulation.instances[-1]
    det = result.detected_time
    picks = [(2.9, 'hover, all four propellers'),
             (det + 0.02, f'propeller 4 lost, detected {1e3 * (det - 3.0):.0f} ms after the cut'),
             (det + 1.5, 'relaxed hover: spinning about the thrust axis'),
             (10.5, 'relaxed hover holding 1.5 m on three propellers')]
    render_strip(sim, picks, out / 'propeller_failure.png',
                 'Propeller failure (P3): propeller 4 (yellow) cut in hover at 1.5 m, relaxed hover takes over')


def blind_hover(out: Path) -> None:
    from fma_failsafe.experiments import blind_hover_loop
    from fma_failsafe.experiments.blind_hover import PARAMS_FILE, load_params
    from fma_failsafe.experiments.blind_hover_scenarios import speed_trial

    blind_hover_loop.ArenaSimulation = recording_class(blind_hover_loop.ArenaSimulation)
    print('flying P4: 2 m/s, mocap lost, blind hover ...', file=sys.stderr)
    result = speed_trial(str(ROOT / 'config/worlds/single_p4.yaml'), 2.0, 0,
                         load_params(ROOT / PARAMS_FILE if not Path(PARAMS_FILE).is_absolute()
                                     else PARAMS_FILE, []))
    sim = blind_hover_loop.ArenaSimulation.instances[-1]
    t0 = float(result['emergency_start'])
    modes = {new: t for t, _, new, _ in result['transitions']}
    picks = [(t0 - 0.3, 'flying at 2 m/s on mocap'),
             (t0 + 0.5, 'mocap lost: emergency hover on the onboard estimate'),
             (t0 + 2.0, 'end of the 2 s hover: speed damped')]
    descent = next((t for m, t in modes.items() if 'descent' in m or 'crash' in m), None)
    if descent is not None:
        picks.append((descent + 0.6, 'descending at 1 m/s^2 to the floor'))
    render_strip(sim, picks, out / 'blind_hover.png',
                 'Blind hover (P4): mocap outage at 2 m/s, the vehicle hovers on its own estimate',
                 distance=2.0)


def catch(out: Path, bag: Path | None) -> None:
    """Frames around the first catch of a recorded catch flight, posed from the bag's truth."""
    if bag is None:
        print('catch: skipped (give --catch-bag DIR: a bag of config/launch/catch.yaml with '
              'a catch, e.g. fma launch config/launch/catch_viz.yaml --record DIR + fma throw)',
              file=sys.stderr)
        return
    from types import SimpleNamespace

    from fma_msgs_py.config import load_world
    from fma_msgs_py.conversions import msg_to_events, odometry_to_state
    from fma_sim.bag.reader import read_messages
    from fma_sim.core.simulation import ArenaSimulation

    world = load_world(ROOT / 'config/worlds/catch.yaml')
    ball = world.balls[0].name
    sim = ArenaSimulation(world, seed=0)
    topics = [f'/{VEHICLE}/truth/odom', f'/{ball}/truth/odom', '/fma/events']
    data = read_messages(bag, topics)
    catches = [e for _, m in data['/fma/events'] for e in msg_to_events(m) if e.kind == 'catch']
    if not catches:
        raise SystemExit(f'catch: no catch event in {bag}')
    t_catch = catches[0].stamp
    states = {t: [odometry_to_state(m) for _, m in data[t]] for t in topics[:2]}
    stamps = {t: np.array([s.stamp for s in v]) for t, v in states.items()}
    joint = sim.model.body_jntadr[mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, ball)]
    adr = sim.model.jnt_qposadr[joint]
    snapshots, picks = [], []
    for dt, caption in ((-0.6, 'ball in flight, catcher on its way'), (-0.25, 'closing in'),
                        (-0.02, 'ball entering the net'),
                        (0.4, f'caught at {catches[0].values.get("relative_speed", "?")} m/s relative')):
        t = t_catch + dt
        pick = {k: v[int(np.clip(np.searchsorted(stamps[k], t), 0, len(v) - 1))]
                for k, v in states.items()}
        v, b = pick[topics[0]], pick[topics[1]]
        sim.set_state(VEHICLE, v.position, v.quaternion)
        sim.data.qpos[adr:adr + 3] = b.position
        snapshots.append((t, sim.data.qpos.copy(), []))
        picks.append((t, caption))
    render_strip(SimpleNamespace(model=sim.model, snapshots=snapshots), picks, out / 'catch.png',
                 f'Catch (P1 section 9): {VEHICLE} catches {ball} in its net (recorded flight, '
                 f'every node a process)', distance=3.2, follow=(VEHICLE, ball))


SHOTS = {'propeller_failure': propeller_failure, 'blind_hover': blind_hover, 'catch': catch}
NEEDS_BAG = {'catch'}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', type=Path, default=ROOT / 'docs' / 'images', help='output directory')
    ap.add_argument('--only', nargs='+', choices=sorted(SHOTS), help='render only these')
    ap.add_argument('--catch-bag', type=Path, help='bag of a catch flight for catch.png')
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only or SHOTS:
        if name in NEEDS_BAG:
            SHOTS[name](args.out, args.catch_bag)
        else:
            SHOTS[name](args.out)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
