"""CPU per sim second of every node of the live node graphs, and the real-time factor reached.

Each graph is started with the real ``fma launch`` (every node its own process, or composed
with ``--compose``), on its own ROS domain, for ``--duration`` sim seconds; ``fma launch
--usage-json`` reports the user + system CPU seconds of every node process between the first
``/clock`` after start-up and the end, divided by the sim seconds in between, i.e. the cores
the node needs at 1x real time. CPU time, not wall time: the figure stays meaningful on a busy
machine (a process waiting for the CPU is not charged), while the real-time factor does not.

Graphs (``--graphs``, default all):

* ``hover``: arena, mocap, radio, mocap_estimator, controller; a setpoint 1 m up, hovering;
* ``idle``: the same graph with nothing to do (no setpoint: the controller stays disarmed);
  ``idle_controller_percent_of_core`` = its CPU from 5 s after start-up on, in percent of
  one core at 1x;
* ``mission_idle``: the hover graph with a mission that takes off, hovers 1 s and stays (no
  waypoints left, no landing); the mission's CPU is measured after its ``mission/done``;
* ``demo``: the demo graph (hover graph + mission: take-off, waypoints, landing) + recorder;
* ``catch``: the catch graph + recorder, the vehicle hovering, a throw every 4 s (wall);
* ``uwb``: the UWB hover graph (arena, radio, uwb, uwb_ekf, controller) + recorder, hovering;
* ``fleet1/2/4/8/16``: ``config/launch/fleet.yaml`` on ``config/worlds/fleetN.yaml`` (one
  vehicle: ``single.yaml``): arena, mocap, radio + mocap_estimator, controller and mission per
  vehicle (each flies its own square).

Prints one JSON object (per graph: nodes, total, real-time factor; for the fleet the slope of
CPU per added vehicle) and a progress line per graph on stderr. Run it on a machine that is
otherwise idle when the real-time factor matters. ``--repeat N`` runs every graph N times (in
rounds over the graphs, so a slow spell of the machine hits them all) and adds per graph the
minimum, median and maximum (``summary``): on a shared VM host the CPU time of the same work
varies by tens of per cent from minute to minute, and the host's contention only ever adds to
it. Every run also records ``reference_loop_cpu_s``, the CPU time of a fixed pure-Python loop
just before it: the machine's speed at that moment, to compare runs and sessions by. Usage::

    python bench/graph_cpu.py [--graphs hover demo fleet4 ...] [--duration 20] [--compose]
                              [--repeat 5]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path

import psutil

from fma_sim.campaign.worker_domains import own_domain
from fma_sim.cli.graph_usage import cpu_seconds
from fma_sim.graph import spinning_node

ROOT = Path(__file__).resolve().parent.parent
FMA = [sys.executable, '-m', 'fma_sim.cli.main']
FLEET_SIZES = (1, 2, 4, 8, 16)


@dataclass
class Graph:
    launch: str
    setpoint: bool = False            # send cf1 (every vehicle) a hover setpoint 1 m up
    record: bool = False
    throws: bool = False              # a throw every 4 s once hovering
    world: str | None = None
    args: list[str] = field(default_factory=list)
    idle_after_event: str | None = None   # also measure CPU after this event (idle window)
    idle_after_s: float | None = None     # ... or this many wall seconds after start-up


GRAPHS: dict[str, Graph] = {
    'hover': Graph('config/launch/hover.yaml', setpoint=True),
    'idle': Graph('config/launch/hover.yaml', idle_after_s=5.0),
    'mission_idle': Graph('bench/launch/mission_idle.yaml', idle_after_event='mission/done'),
    'demo': Graph('config/launch/demo.yaml', record=True),
    'catch': Graph('config/launch/catch.yaml', setpoint=True, record=True, throws=True),
    'uwb': Graph('config/launch/uwb_hover.yaml', setpoint=True, record=True),
    **{f'fleet{n}': Graph('config/launch/fleet.yaml', world=f'config/worlds/fleet{n}.yaml'
                          if n > 1 else 'config/worlds/single.yaml') for n in FLEET_SIZES},
}


def _say(text: str) -> None:
    print(f'[graph_cpu] {text}', file=sys.stderr, flush=True)


class Driver:
    """The bench's own rclpy node (on :func:`fma_sim.graph.spinning_node`): hover setpoints,
    and the events it waits for."""

    def __init__(self, node, vehicles: list[str]) -> None:
        from diagnostic_msgs.msg import DiagnosticArray

        from fma_msgs_py import topics

        self.setpoints = {v: topics.create_publisher(node, topics.SETPOINT, vehicle=v)
                          for v in vehicles}
        self.events: list[tuple[str, float]] = []
        node.create_subscription(DiagnosticArray, topics.EVENTS.name(), self._on_events,
                                 topics.qos_profile(topics.EVENTS.qos))

    def _on_events(self, msg) -> None:
        for s in msg.status:
            self.events.append((s.name, time.monotonic()))

    def send_setpoints(self, timeout: float = 60.0) -> bool:
        """A setpoint 1 m above the origin of each vehicle once its controller listens."""
        from fma_msgs_py.conversions import setpoint_msg

        deadline = time.monotonic() + timeout
        pending = dict(self.setpoints)
        while pending and time.monotonic() < deadline:
            for v, pub in list(pending.items()):
                if pub.get_subscription_count() > 0:
                    pub.publish(setpoint_msg(0.0, [0.0, 0.0, 1.0]))
                    del pending[v]
            time.sleep(0.1)
        return not pending

    def seen(self, name: str) -> float | None:
        for n, t in self.events:
            if n == name:
                return t
        return None


def _stopping(lines: list[str]) -> bool:
    """The launcher has begun to stop the graph: a node's teardown (100-300 ms of CPU) is not
    idle cost, so an idle window ends at the snapshot before it."""
    return any(ln.startswith('[fma launch]') and ('shutting down' in ln or 'stopping' in ln
                                                  or 'giving up' in ln) for ln in lines[-5:])


def _node_pids(pid: int) -> dict[str, int]:
    """Every node process below the launcher by label: ``<ns>/<node>`` of a node process, the
    ``--name`` of a composed container (``root_nodes``, ``cf2_nodes``, ...)."""
    out: dict[str, int] = {}
    try:
        kids = psutil.Process(pid).children(recursive=True)
    except psutil.Error:
        return out
    for c in kids:
        try:
            cmd = c.cmdline()
            fallback = c.name()
        except psutil.Error:         # gone between the listing and the reading
            continue
        label = next((a.split(':=', 1)[1] for a in cmd if a.startswith('__node:=')), None)
        ns = next((a.split(':=', 1)[1] for a in cmd if a.startswith('__ns:=')), '')
        if 'fma_msgs_py.container' in cmd and '--name' in cmd[:-1]:
            label, ns = cmd[cmd.index('--name') + 1], ''
        if label is None:
            label = Path(cmd[1]).name if len(cmd) > 1 else fallback
        label = f'{ns.strip("/")}/{label}' if ns else label
        unique, k = label, 2
        while unique in out:
            unique, k = f'{label}#{k}', k + 1
        out[unique] = c.pid
    return out


def _children_cpu(pid: int) -> dict[str, float]:
    """CPU seconds of every node process below the launcher, by label (:func:`_node_pids`)."""
    return cpu_seconds(_node_pids(pid))


def run_graph(name: str, graph: Graph, duration: float, domain: int, compose: bool,
              workdir: Path, lockstep: bool = False) -> dict:
    launch = ROOT / graph.launch
    if not launch.is_file():
        return {'graph': name, 'skipped': f'{graph.launch} not found'}
    if graph.world and not (ROOT / graph.world).is_file():
        return {'graph': name, 'skipped': f'{graph.world} not found'}
    usage = workdir / f'{name}.json'
    cmd = FMA + ['launch', str(launch), '--duration', f'{duration:g}', '--quiet',
                 '--usage-json', str(usage)] + graph.args
    if graph.world:
        cmd += ['--world', str(ROOT / graph.world)]
    if compose:
        cmd += ['--compose']
    if lockstep:
        cmd += ['--lockstep']
    if graph.record:
        cmd += ['--record', str(workdir / f'{name}-bag')]
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               PYTHONUNBUFFERED='1')
    env.pop('ROS_LOCALHOST_ONLY', None)
    vehicles = ['cf1']
    if graph.world:
        import yaml
        world = yaml.safe_load((ROOT / graph.world).read_text())
        vehicles = [v['name'] for v in world.get('vehicles', [])]
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    with spinning_node('graph_cpu_driver') as node:
        return _measure(name, graph, cmd, env, Driver(node, vehicles), usage, compose, vehicles)


def _measure(name: str, graph: Graph, cmd: list[str], env: dict, driver: Driver, usage: Path,
             compose: bool, vehicles: list[str]) -> dict:
    t0 = time.monotonic()
    proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    stamped: list[tuple[float, str]] = []

    def read() -> None:
        for ln in proc.stdout:
            lines.append(ln)
            stamped.append((time.monotonic(), ln))
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    idle_start: tuple[float, dict[str, float]] | None = None
    last: tuple[float, dict[str, float]] = (time.monotonic(), {})
    sent = False
    next_throw = None
    throw_seed = 0
    while proc.poll() is None:
        time.sleep(0.2)
        now = time.monotonic()
        if (graph.setpoint or graph.throws) and not sent and any('ready in' in ln for ln in lines):
            sent = driver.send_setpoints()
            next_throw = now + 6.0
        if graph.throws and next_throw is not None and now >= next_throw:
            subprocess.run(FMA + ['throw', '--vehicle', 'cf1', '--seed', str(throw_seed)],
                           cwd=ROOT, env=env, capture_output=True, timeout=30)
            throw_seed += 1
            next_throw = now + 4.0
        snap = _children_cpu(proc.pid)
        if idle_start is None:
            if snap:
                last = (now, snap)
            ready_at = next((t for t, ln in stamped if 'ready in' in ln), None)
            if (graph.idle_after_event and driver.seen(graph.idle_after_event)) or (
                    graph.idle_after_s is not None and ready_at is not None
                    and now - ready_at >= graph.idle_after_s):
                idle_start = (now, snap)
        elif set(idle_start[1]) <= set(snap) and not _stopping(lines):
            last = (now, snap)      # every node still running, none shutting down: window on
    reader.join(timeout=5)
    result: dict = {'graph': name, 'launch': graph.launch, 'exit_status': proc.returncode,
                    'wall_total_s': round(time.monotonic() - t0, 1)}
    if graph.world:
        result['world'] = graph.world
        result['vehicles'] = len(vehicles)
    if compose:
        result['composed'] = True
    try:
        result.update(json.loads(usage.read_text()))
    except (OSError, ValueError):
        result['error'] = 'no usage report: ' + ''.join(lines[-15:])
        return result
    if idle_start is not None:
        (ta, a), (tb, b) = idle_start, last
        rtf = result.get('real_time_factor') or 1.0
        sim = (tb - ta) * rtf
        if sim > 2.0:
            result['idle_window'] = {
                'after': graph.idle_after_event or f'{graph.idle_after_s:g} s after start-up',
                'sim_s': round(sim, 2),
                'cpu_per_sim_s': {k: round((b[k] - a.get(k, 0.0)) / sim, 4) for k in b}}
    slow = [ln.strip() for ln in lines if 'WARNING: the graph ran below real time' in ln]
    if slow:
        result['warning'] = slow[-1]
    return result


def reference_loop_cpu_s(n: int = 3_000_000) -> float:
    """CPU seconds of a fixed pure-Python loop: how fast the machine is right now."""
    t0 = time.process_time()
    acc = 0
    for i in range(n):
        acc += i * i
    return round(time.process_time() - t0, 4)


def summarise(results: list[dict]) -> dict:
    """Per graph over its repeated runs: min / median / max of the total cores at 1x, of the
    real-time factor and of the reference loop."""
    out: dict = {}
    for name in dict.fromkeys(r['graph'] for r in results):
        runs = [r for r in results if r['graph'] == name and 'total_cpu_per_sim_s' in r]
        if not runs:
            continue
        entry: dict = {'runs': len(runs)}
        for key in ('total_cpu_per_sim_s', 'real_time_factor', 'reference_loop_cpu_s'):
            values = sorted(float(r[key]) for r in runs if key in r)
            if values:
                entry[key] = {'min': round(values[0], 4),
                              'median': round(statistics.median(values), 4),
                              'max': round(values[-1], 4)}
        out[name] = entry
    return out


def _fleet_slope(results: list[dict]) -> dict | None:
    pts = [(r['vehicles'], r['total_cpu_per_sim_s']) for r in results
           if r.get('vehicles') and 'total_cpu_per_sim_s' in r]
    if len({p[0] for p in pts}) < 2:
        return None  # a slope needs two fleet sizes (repeats of one size give none)
    n = len(pts)
    mx = sum(p[0] for p in pts) / n
    my = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    slope = sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx
    return {'cpu_per_sim_s_per_vehicle': round(slope, 4),
            'intercept': round(my - slope * mx, 4), 'points': pts}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog='Graphs: ' + ', '.join(GRAPHS))
    ap.add_argument('--graphs', nargs='+', choices=list(GRAPHS), default=list(GRAPHS),
                    metavar='GRAPH', help='graphs to run (default: all)')
    ap.add_argument('--duration', type=float, default=20.0,
                    help='sim seconds per graph (default 20; the demo stops at mission/done)')
    ap.add_argument('--compose', action='store_true',
                    help='run each vehicle\'s nodes in one process (fma launch --compose)')
    ap.add_argument('--lockstep', action='store_true',
                    help='lockstep sim time (fma launch --lockstep): as fast as the graph goes; '
                    'the real-time factor is then its speed-up')
    ap.add_argument('--repeat', type=int, default=1, metavar='N',
                    help='run every graph N times (in rounds) and add min/median/max per graph')
    ap.add_argument('--domain', type=int, default=None,
                    help='ROS domain of the graphs (default: ROS_DOMAIN_ID, else a free, locked '
                    'id above the test suite\'s 10..100)')
    args = ap.parse_args()
    if not args.duration > 0:
        ap.error('--duration must be > 0')
    if args.repeat < 1:
        ap.error('--repeat must be >= 1')
    if args.domain is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain)
    domain = own_domain()
    results = []
    with tempfile.TemporaryDirectory(prefix='fma_graph_cpu_') as tmp:
        plan = [(k, name) for k in range(args.repeat) for name in args.graphs]
        for i, (k, name) in enumerate(plan):
            _say(f'{name} ({i + 1}/{len(plan)}) ...')
            workdir = Path(tmp) / f'run{k}'
            workdir.mkdir(exist_ok=True)
            loop = reference_loop_cpu_s()
            r = run_graph(name, GRAPHS[name], args.duration, domain,
                          args.compose, workdir, args.lockstep)
            r['reference_loop_cpu_s'] = loop
            if args.repeat > 1:
                r['run'] = k + 1
            results.append(r)
            _say(f'{name}: ' + (r.get('skipped') or r.get('error', '')[:200] or
                                f"x{r['real_time_factor']:.3f} real time, "
                                f"{r['total_cpu_per_sim_s']:.3f} cores at 1x") +
                 f' (reference loop {loop:.3f} s)')
    out = {'bench': 'graph_cpu', 'duration_sim_s': args.duration, 'composed': args.compose,
           'lockstep': args.lockstep,
           'cores': psutil.cpu_count(), 'load_average_1min_at_end': round(os.getloadavg()[0], 2),
           'graphs': results}
    if args.repeat > 1:
        out['summary'] = summarise(results)
    idle = next((r for r in results if r['graph'] == 'idle' and r.get('idle_window')), None)
    if idle:
        out['idle_controller_percent_of_core'] = round(
            100 * idle['idle_window']['cpu_per_sim_s'].get('controller', float('nan')), 2)
    mission = next((r for r in results if r['graph'] == 'mission_idle' and r.get('idle_window')),
                   None)
    if mission:
        out['idle_mission_percent_of_core'] = round(
            100 * mission['idle_window']['cpu_per_sim_s'].get('mission', float('nan')), 2)
    slope = _fleet_slope([r for r in results if r['graph'].startswith('fleet')])
    if slope:
        out['fleet_scaling'] = slope
    print(json.dumps(out, indent=2))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
