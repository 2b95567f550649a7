"""Render README screenshots headless with MuJoCo's offscreen renderer (MUJOCO_GL=egl).

Runs the single-process experiment machinery of ``fma_failsafe.experiments`` and records the
MuJoCo state every 10 ms through a recording subclass of the arena core; then renders a strip
of frames around the event with a camera following the vehicle, lost propellers painted yellow,
each frame titled with its sim time and the failsafe state. Writes ``docs/images/*.png``:

* ``propeller_failure.png``: P3, propeller 4 cut in hover, the relaxed hover takes over;
* ``blind_hover.png``: P4, mocap lost at 2 m/s, emergency hover, descent, motors off;
* ``catch.png``: a ball caught in the net, if the catch experiment machinery exists
  (``--only catch``; skipped with a message otherwise).

Usage: MUJOCO_GL=egl python tools/render_screenshots.py [--out docs/images] [--only NAME ...]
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
                 distance: float = 1.6, size: tuple[int, int] = (480, 400)) -> None:
    """One frame per (sim time, caption) from the recorded snapshots, side by side."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    model, data = sim.model, mujoco.MjData(sim.model)
    renderer = mujoco.Renderer(model, height=size[1], width=size[0])
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, VEHICLE)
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
        cam.lookat[:] = data.xpos[body]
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


def catch(out: Path) -> None:
    try:
        from fma_planner.experiments import catch as catch_experiment  # noqa: F401
    except ImportError:
        print('catch: no catch experiment machinery yet (fma_planner.experiments.catch); skipped',
              file=sys.stderr)
        return
    print('catch: experiment found but its screenshot hook is not written yet; skipped',
          file=sys.stderr)


SHOTS = {'propeller_failure': propeller_failure, 'blind_hover': blind_hover, 'catch': catch}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', type=Path, default=ROOT / 'docs' / 'images', help='output directory')
    ap.add_argument('--only', nargs='+', choices=sorted(SHOTS), help='render only these')
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    for name in args.only or SHOTS:
        SHOTS[name](args.out)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
