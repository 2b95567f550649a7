"""`fma scenario run FILE`: a launch file + timed events + a recording + a metrics summary.

The graph of the scenario's launch file is started with `fma launch` and recorded; the
events run at their sim times (setpoints, faults through the same code as `fma inject`,
service calls, parameter changes, ball throws as `fma throw`); at `duration` the graph is stopped and the metrics are
computed from the bag into `<bag>-summary.json` (also printed). See
`fma_sim.cli.scenario_file` for the format and `config/scenarios/` for examples.
"""
from __future__ import annotations

import argparse
import heapq
import importlib
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from datetime import datetime
from pathlib import Path
from typing import Any

import yaml

from fma_sim.cli import faults as fl
from fma_sim.cli import scenario_metrics
from fma_sim.cli.errors import CliError
from fma_sim.cli.scenario_file import Scenario, ScenarioEvent, load_scenario

EXIT_FAILED = 1
PLAN_LEAD = 0.5      # sim seconds between reading a fault's parameters and starting it


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser('scenario', help='run a scenario: launch + timed events + '
                              'recording + metrics JSON',
                              description=__doc__.split('\n\n')[1].replace('\n', ' '))
    sub = p.add_subparsers(title='actions', metavar='<action>')
    r = sub.add_parser('run', help='run a scenario file')
    r.add_argument('file', type=Path, help='scenario file, e.g. config/scenarios/'
                   'hover_mocap_dropout.yaml')
    r.add_argument('-o', '--output', type=Path, metavar='DIR',
                   help='bag directory (default out/scenarios/<name>-<timestamp>)')
    r.add_argument('--quiet', action='store_true', help="don't echo the nodes' output")
    r.add_argument('--live', action='store_true',
                   help='wall-clock paced sim time (default: lockstep, every event at its exact '
                   'sim time and the run deterministic; docs/lockstep.md)')
    r.set_defaults(func=run)
    c = sub.add_parser('check', help='validate a scenario file without running it')
    c.add_argument('file', type=Path)
    c.set_defaults(func=check)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])


def load_checked(path: Path):
    """A scenario file whose metrics all resolve (CliError naming the file otherwise)."""
    s = load_scenario(path)
    for m in s.metrics:
        try:
            scenario_metrics.resolve(m['metric'])
        except ValueError as exc:
            raise CliError(f'{s.path}: {exc}') from None
    return s


def check(args: argparse.Namespace) -> int:
    s = load_checked(args.file)
    print(f'{s.path}: ok: {len(s.events)} events over {s.duration:g} s, '
          f'{len(s.metrics)} metrics, launch {s.launch}')
    return 0


def _absolute(paths: Any, base: Path) -> Any:
    if isinstance(paths, list):
        return [str((base / p).resolve()) for p in paths]
    return paths


def launch_file_for(s: Scenario, output: Path, tmp: Path, lockstep: bool = False) -> Path:
    """The scenario's launch file with absolute params paths and the recording set; in
    lockstep the arena holds sim time at its first quantum until the timeline gates it on."""
    data = yaml.safe_load(s.launch.read_text()) or {}
    if lockstep:
        data['lockstep'] = True
        for node in data.get('nodes') or []:
            if isinstance(node, dict) and (node.get('package'), node.get('executable')) == \
                    ('fma_sim', 'arena'):
                node['parameters'] = {**(node.get('parameters') or {}), 'run_until': 1e-9}
    base = s.launch.parent
    data['params'] = _absolute(data.get('params', []), base)
    for node in (data.get('nodes') or []) + (data.get('per_vehicle') or []):
        if isinstance(node, dict) and 'params' in node:
            node['params'] = _absolute(node['params'], base)
    if isinstance(data.get('world'), str):
        data['world'] = str((base / data['world']).resolve())
    if s.world is not None:
        data['world'] = str(s.world)
    if s.vehicles:
        data['vehicles'] = list(s.vehicles)
    data['record'] = {'output': str(output.resolve()),
                      'topics': list(s.record_topics) or 'all', 'exclude': s.record_exclude}
    data['timeout'] = s.timeout
    path = tmp / f'{s.name}.launch.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


class _LaunchProcess:
    """`fma launch` as a child; its output is echoed and watched for the ready line."""

    def __init__(self, launch_file: Path, quiet: bool) -> None:
        fma = Path(sys.executable).parent / 'fma'
        self.proc = subprocess.Popen([str(fma), 'launch', str(launch_file)] +
                                     (['--quiet'] if quiet else []),
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                     env=dict(os.environ), start_new_session=True)
        self.ready = threading.Event()
        self.lines: list[str] = []
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)
            sys.stdout.write(line)
            if line.startswith('[fma launch] all ') and ' ready in ' in line:
                self.ready.set()

    def wait_ready(self, timeout: float) -> None:
        end = time.monotonic() + timeout
        while not self.ready.wait(0.1):
            if self.proc.poll() is not None or time.monotonic() > end:
                self.stop()
                raise CliError('the scenario graph did not come up:\n' +
                               ''.join(self.lines[-20:]), EXIT_FAILED)

    def stop(self, timeout: float = 40.0) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=5)
        return self.proc.returncode


class Timeline:
    """Runs the scenario events on the graph client at their sim times."""

    def __init__(self, client, s: Scenario, lockstep: bool = False) -> None:
        from fma_msgs_py import topics

        self.client, self.s, self.lockstep = client, s, lockstep
        self.log: list[dict] = []
        self.setpoint_pubs = {}
        for e in s.events:
            if e.kind == 'setpoint' and e.spec['vehicle'] not in self.setpoint_pubs:
                self.setpoint_pubs[e.spec['vehicle']] = client.node.create_publisher(
                    topics.message_class(topics.SETPOINT.msg_type),
                    topics.SETPOINT.name(vehicle=e.spec['vehicle']),
                    topics.qos_profile(topics.SETPOINT.qos))

    def _recorder_subscribed(self, topic: str) -> bool:
        return any('recorder' in i.node_name
                   for i in self.client.node.get_subscriptions_info_by_topic(topic))

    def _say(self, text: str) -> None:
        print(f'[scenario] t = {self.client.now():7.3f} s  {text}', flush=True)

    def _setpoint(self, spec: dict) -> None:
        from fma_msgs_py.conversions import pose_stamped
        yaw = float(spec['yaw'])
        pub = self.setpoint_pubs[spec['vehicle']]
        end = time.monotonic() + 5.0
        # every subscriber the graph knows (the controller, the recorder) matched to us: the
        # recorder finds a new topic only at its next discovery round
        while time.monotonic() < end and (
                pub.get_subscription_count() == 0
                or pub.get_subscription_count() < self.client.node.count_subscribers(
                    pub.topic_name)
                or not self._recorder_subscribed(pub.topic_name)):
            self.client.spin_for(0.02)
        pub.publish(pose_stamped(self.client.now(), spec['position'],
                                 [0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)]))

    def _service(self, spec: dict) -> str:
        package, kind, name = str(spec['type']).split('/')
        srv = getattr(importlib.import_module(f'{package}.{kind}'), name)
        request = srv.Request()
        for key, value in (spec.get('request') or {}).items():
            setattr(request, key, value)
        cli = self.client.node.create_client(srv, spec['name'])
        if not cli.wait_for_service(timeout_sec=10.0):
            raise CliError(f'service {spec["name"]} not available')
        reply = self.client._call(cli, request, f'service {spec["name"]}')
        return str(getattr(reply, 'message', '') or getattr(reply, 'success', ''))

    def _throw(self, spec: dict) -> dict:
        from fma_sim.cli.throw import request_throw, throw_settings
        return request_throw(self.client, throw_settings(
            spec['vehicle'], spec.get('ball', ''), spec.get('position'), spec.get('velocity'),
            spec.get('seed')))

    def run(self) -> None:
        """Every event at its time; a fault is planned (its owner's parameters read)
        :data:`PLAN_LEAD` s ahead; one with a duration is then handed to its owner as a window
        at once, which the owner starts and ends at exactly ``at`` and ``at + duration``."""
        from fma_sim.cli.inject import schedule_fault, start_fault

        queue: list[tuple[float, int, str, Any, Any]] = []
        for i, e in enumerate(self.s.events):
            step = 'plan' if e.kind == 'fault' else 'start'
            heapq.heappush(queue, (max(e.at - PLAN_LEAD, 0.0) if step == 'plan' else e.at,
                                   i, step, e, None))
        n = len(queue)
        while queue:
            at, _, what, e, fault = heapq.heappop(queue)
            self.gate(at)
            if what == 'plan':
                try:
                    fault = self._plan(e)
                except (CliError, fl.FaultError) as exc:
                    self._record({'at': e.at, 'event': e.label(), 'ok': False,
                                  'error': str(exc)})
                    continue
                if e.spec.get('duration') is not None:
                    self._schedule(e, fault, schedule_fault)
                    continue
                n += 1
                heapq.heappush(queue, (e.at, n, 'start', e, fault))
                continue
            entry = {'at': round(at, 4), 'requested_s': round(self.client.now(), 4)}
            try:
                entry['event'] = e.label()
                if e.kind == 'setpoint':
                    self._setpoint(e.spec)
                elif e.kind == 'param':
                    self.client.set_parameters(e.spec['node'],
                                               {e.spec['name']: e.spec['value']})
                elif e.kind == 'service':
                    entry['reply'] = self._service(e.spec)
                elif e.kind == 'throw':
                    entry['reply'] = self._throw(e.spec)
                else:
                    start_fault(self.client, fault, source='scenario')
                entry['ok'] = True
            except (CliError, fl.FaultError, ValueError, TypeError, AttributeError) as exc:
                entry.update(ok=False, error=str(exc))
            entry['applied_s'] = round(self.client.now(), 4)
            self._record(entry)

    def gate(self, t: float) -> None:
        """Wait until sim time ``t``. In lockstep the arena holds sim time there
        (``run_until``) until the next call, so what happens at ``t`` happens at ``t`` exactly,
        however long it takes."""
        if self.lockstep and t > self.client.now():
            self.client.set_parameters('arena', {'run_until': float(t)})
        self.client.sleep_until(t - 1e-9)

    def _schedule(self, e: ScenarioEvent, fault: fl.Fault, schedule_fault) -> None:
        """Hand a fault window to its owner (exact from ``e.at`` for ``duration`` sim s)."""
        now = self.client.now()
        entry = {'at': e.at, 'requested_s': round(now, 4), 'event': e.label(),
                 'window_s': [e.at, e.at + e.spec['duration']]}
        if now > e.at:
            entry['late_s'] = round(now - e.at, 4)     # the owner starts it at once
        try:
            schedule_fault(self.client, fault, e.at, e.spec['duration'], source='scenario')
            entry['ok'] = True
        except (CliError, fl.FaultError, ValueError, TypeError) as exc:
            entry.update(ok=False, error=str(exc))
        entry['applied_s'] = round(self.client.now(), 4)
        self._record(entry)

    def _record(self, entry: dict) -> None:
        self._say(f'{entry["event"]}' + ('' if entry['ok'] else f'  FAILED: {entry["error"]}'))
        self.log.append(entry)

    def _plan(self, e: ScenarioEvent) -> fl.Fault:
        name = e.spec['fault']
        node = fl.FAULTS[name][0]
        self.client.prepare(node)
        current = self.client.get_parameters(node, fl.READS[node])
        props = e.spec.get('props')
        return fl.plan_fault(name, current, vehicles=e.spec.get('vehicle'),
                             probability=e.spec.get('probability'),
                             channel=e.spec.get('channel', 'command'),
                             props=[int(p) for p in props] if props else None)


def run(args: argparse.Namespace) -> int:
    s = load_checked(args.file)
    stamp = datetime.now().strftime('%Y%m%d-%H%M%S')
    output = args.output or Path('out/scenarios') / f'{s.name}-{stamp}'
    if output.exists():
        raise CliError(f'bag output {output} exists already (bags are never overwritten)')
    output.parent.mkdir(parents=True, exist_ok=True)
    from fma_sim.cli.param_client import GraphClient

    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix='fma_scenario_') as tmp:
        lockstep = not getattr(args, 'live', False)
        launch = launch_file_for(s, output, Path(tmp), lockstep)
        ready_timeout = float((yaml.safe_load(launch.read_text()) or {}).get('ready_timeout', 30))
        graph = _LaunchProcess(launch, args.quiet)
        log: list[dict] = []
        try:
            graph.wait_ready(timeout=max(120.0, 1.5 * ready_timeout))
            with GraphClient('fma_scenario') as client:
                if not client.wait_for_clock(timeout=30.0):
                    raise CliError('no /clock from the scenario graph within 30 s', EXIT_FAILED)
                client.wait_for_event_subscribers(timeout=5.0)    # the recorder
                timeline = Timeline(client, s, lockstep)
                print(f'[scenario] {s.name}: {len(s.events)} events over {s.duration:g} s of '
                      f'sim time', flush=True)
                try:
                    timeline.run()
                    timeline.gate(s.duration)
                finally:
                    log = timeline.log
                    client.flush_events(timeout=1.0)
        finally:
            code = graph.stop()
    wall = time.monotonic() - started
    summary = {'scenario': s.name, 'file': str(s.path), 'description': s.description,
               'bag': str(output), 'sim_duration_s': s.duration, 'wall_s': round(wall, 2),
               'launch_exit': code, 'events': log,
               'metrics': scenario_metrics.compute(output, list(s.metrics))
               if (output / 'metadata.yaml').is_file() else []}
    path = output.parent / f'{output.name}-summary.json'
    path.write_text(json.dumps(summary, indent=2))
    print(json.dumps(summary, indent=2))
    print(f'summary: {path}')
    ok = code in (0, 130) and all(e['ok'] for e in log)
    return 0 if ok else EXIT_FAILED
