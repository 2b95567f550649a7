"""``fma launch FILE.yaml``: start the nodes of a launch file, each as its own process.

Like ``ros2 launch``: every node gets the launch-wide and its own params files, output lines
are prefixed with ``[name]``, the launcher waits for each "<name> ready" line, forwards
SIGINT/SIGTERM, and shuts everything down (SIGINT, then SIGTERM, then SIGKILL) when a node
dies, the stop event arrives, the duration is over, or the timeout expires.

Exit status: 0 clean stop (duration, stop event); 1 a node died, did not get ready, the
timeout expired or shutdown needed escalation; 2 invalid launch/params file or unknown
executable (nothing started), or a node rejected its configuration (exit 2) at start-up;
128+N after signal N (Ctrl-C: 130) once everything stopped.
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import tempfile
import threading
import time
from dataclasses import replace
from datetime import datetime
from pathlib import Path

import yaml

from fma_msgs_py.config import ConfigError
from fma_sim.cli.ament import find_executable
from fma_sim.cli.errors import CliError
from fma_sim.cli.graph_usage import GraphUsage, cpu_seconds, usage_lines
from fma_sim.cli.launch_compose import compose, recorder_joins
from fma_sim.cli.launch_file import RECORDER_NAME, LaunchConfig, RecordSpec, load_launch_file
from fma_sim.cli.launch_lockstep import STALLED_EVENT, lockstep_config, member_env
from fma_sim.cli.ros_launch_file import resolve_launch_command
from fma_sim.cli.supervisor import Child, Supervisor, describe_status

EVENT_GRACE_S = 0.5   # wall seconds between a stop event and the shutdown

EXIT_OK, EXIT_FAILED, EXIT_CONFIG = 0, 1, 2


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        'launch', help='start the nodes of a launch file (like ros2 launch)',
        description='Start the nodes of a launch file, each as its own process, prefix '
        'their output with [name], wait for their ready lines, stop them all cleanly. Duration: SIM seconds when /clock is '
        'published (counted from the first /clock after all nodes are ready), else wall '
        'seconds.', formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=__doc__.split('\n\n', 2)[2])
    p.add_argument('file', type=Path, help='launch file (YAML), e.g. config/launch/demo.yaml '
                   'or .venv/share/fma_sim/launch/hover.launch.yaml; or a package name')
    p.add_argument('launch_args', nargs='*', metavar='[FILE] NAME:=VALUE',
                   help='as ros2 launch: the file name when FILE is a package '
                   '(fma launch fma_sim hover.launch.yaml viz:=true), then launch arguments')
    p.add_argument('--duration', type=float, metavar='S',
                   help='stop cleanly after S seconds (sim time if /clock runs, else wall time)')
    p.add_argument('--record', type=Path, metavar='DIR',
                   help='record a bag into DIR (overrides record.output of the file)')
    p.add_argument('--timeout', type=float, metavar='S',
                   help='give up after S wall seconds (overrides timeout: of the file)')
    p.add_argument('--quiet', action='store_true',
                   help="don't echo the nodes' output (the last stderr lines are still reported)")
    p.add_argument('--usage-json', type=Path, metavar='FILE',
                   help='write the real-time factor and the CPU seconds per sim second of every '
                   'node to FILE (JSON) at the end (bench/graph_cpu.py reads it)')
    p.add_argument('--compose', action='store_true',
                   help='run the nodes of each namespace in one process (the arena, the other '
                   'root nodes and the recorder in one; each vehicle\'s in another; catcher, '
                   'mpc, viz and own_process: true nodes alone): same nodes and topics, less '
                   'CPU (see fma_sim/cli/launch_compose.py)')
    p.add_argument('--lockstep', action='store_true',
                   help='lockstep sim time: the graph runs as fast as its slowest node allows, '
                   'deterministically; --duration ends it at that exact sim time '
                   '(docs/lockstep.md)')
    p.add_argument('--live', action='store_true',
                   help='wall-clock paced sim time even if the launch file says lockstep: true')
    p.add_argument('--rate', type=float, metavar='X',
                   help='lockstep: never faster than X times real time (default: as fast as '
                   'it goes)')
    p.add_argument('--lockstep-drop-stalled', action='store_true',
                   help='lockstep: when a node dies or hangs, drop it from the barrier after '
                   'the arena\'s lockstep_timeout and go on (default: stop with exit 1)')
    p.add_argument('--world', type=Path, metavar='FILE',
                   help='world file (replaces world: of the launch file): its vehicles get the '
                   'per_vehicle nodes, $(world) in node args names it')
    p.add_argument('--vehicles', nargs='+', metavar='V',
                   help='start the per_vehicle nodes for these vehicles only, e.g. --vehicles '
                   'cf1 cf2 or cf1,cf2 (default: every vehicle of the world)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.duration is not None and not 0 < args.duration < float('inf'):
        raise CliError(f'--duration must be > 0 seconds (finite), got {args.duration}')
    if args.timeout is not None and not args.timeout > 0:
        raise CliError(f'--timeout must be > 0, got {args.timeout}')
    try:
        path, arguments = resolve_launch_command(args.file, args.launch_args)
        config = load_launch_file(path, world=getattr(args, 'world', None),
                                  vehicles=[v for text in getattr(args, 'vehicles', None) or []
                                            for v in text.split(',') if v] or None,
                                  arguments=arguments)
    except ConfigError as exc:
        raise CliError(str(exc)) from None
    if args.record is not None:
        config = replace(config, record=replace(config.record or RecordSpec(),
                                                output=str(args.record)))
    if args.timeout is not None:
        config = replace(config, timeout=args.timeout)
    if getattr(args, 'compose', False):
        config = replace(config, compose=True)
    if getattr(args, 'lockstep', False):
        config = replace(config, lockstep=True)
    if getattr(args, 'live', False):
        config = replace(config, lockstep=False)
    rate = getattr(args, 'rate', None)
    if rate is not None and not 0 < rate < float('inf'):
        raise CliError(f'--rate must be > 0 (finite), got {rate}')
    launcher = Launcher(config, duration=args.duration, quiet=args.quiet,
                        drop_stalled=getattr(args, 'lockstep_drop_stalled', False), rate=rate)
    status = launcher.run()
    if args.usage_json is not None:
        args.usage_json.write_text(json.dumps(
            launcher.usage.as_dict() if launcher.usage else {}, indent=2) + '\n')
    return status


class Launcher:
    """Runs one launch configuration to its end; :meth:`run` returns the exit status."""

    def __init__(self, config: LaunchConfig, duration: float | None = None,
                 quiet: bool = False, drop_stalled: bool = False,
                 rate: float | None = None) -> None:
        self.config, self.duration = config, duration
        self.drop_stalled, self.rate = drop_stalled, rate
        self.sup = Supervisor(quiet=quiet)
        self.signals: list[int] = []
        self.monitor = None
        self._stop_wait = threading.Event()
        self._cpu_start: dict[str, float] | None = None
        self.usage: GraphUsage | None = None     # what the graph cost, once it has run
        self._recording: Child | None = None     # the recorder's process (its own or shared)
        self._tmp: tempfile.TemporaryDirectory | None = None

    # --- setup ----------------------------------------------------------------------------
    def _children(self) -> tuple[Child | None, list[Child]]:
        """Resolve every executable first: nothing starts if one is missing."""
        def child(spec) -> Child:
            exe = find_executable(spec.package, spec.executable)
            return Child(spec.label, f'{spec.package}/{spec.executable}',
                         spec.command(exe.path, self._parameters_file(spec)), spec.name)

        recorder = record_spec = None
        if self.config.record is not None:
            if not self.config.record.output:      # the recorder's default, named here
                stamp = datetime.now().strftime('%Y%m%d-%H%M%S')
                self.config = replace(self.config, record=replace(
                    self.config.record, output=f'out/bag-{stamp}'))
            if Path(self.config.record.output).exists():
                raise CliError(f'record output {self.config.record.output} exists already '
                               f'(bags are never overwritten)')
            record_spec = self.config.record.node(self.config.params)
            if not (self.config.compose and recorder_joins(self.config.record,
                                                           self.config.lockstep)):
                recorder = self._recording = child(record_spec)
                record_spec = None
        if self.config.lockstep:
            processes = len(compose(self.config.nodes)) if self.config.compose \
                else len(self.config.nodes)
            self.config = lockstep_config(self.config, processes, self.duration,
                                          self.drop_stalled, self.rate)
        if not self.config.compose:
            return recorder, [child(n) for n in self.config.nodes]
        # a joining recorder comes first: built (subscribed to what exists) before the nodes
        # of its process, closed after them, and its process started before the others
        specs = self.config.nodes if record_spec is None else (record_spec, *self.config.nodes)
        for spec in specs:                           # every executable resolves first
            find_executable(spec.package, spec.executable)
        try:
            containers = compose(specs)
        except ConfigError as exc:
            raise CliError(str(exc)) from None
        files = {n.label: self._parameters_file(n) for n in specs}
        children = [Child(c.label, c.what, c.command(files), c.name) for c in containers]
        if record_spec is not None:
            self._recording = children[0]
        return recorder, children

    def _parameters_file(self, spec) -> Path | None:
        """A node's ``parameters:`` as a params file of its own (None when it has none)."""
        if not spec.parameters:
            return None
        if self._tmp is None:
            self._tmp = tempfile.TemporaryDirectory(prefix='fma_launch_')
        path = Path(self._tmp.name) / f'{spec.label.replace("/", "__")}.yaml'
        path.write_text(yaml.safe_dump(spec.parameters_yaml()))
        return path

    def _on_signal(self, signum: int, _frame) -> None:
        self.signals.append(signum)
        self._stop_wait.set()
        if self.monitor is not None:
            self.monitor.wake()

    def _tick(self, timeout_s: float) -> None:
        if self.monitor is not None:
            self.monitor.spin_once(timeout_s)
        else:
            self._stop_wait.wait(timeout_s)

    # --- run ------------------------------------------------------------------------------
    def run(self) -> int:
        recorder, nodes = self._children()
        old = {s: signal.signal(s, self._on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
        started = time.monotonic()
        status = EXIT_FAILED
        try:
            from fma_sim.cli.launch_monitor import LaunchMonitor
            self.monitor = LaunchMonitor(self.config.stop_on_event,
                                         STALLED_EVENT if self.config.lockstep else None)
            status = self._run(recorder, nodes, started)
            self._report_usage()
        finally:
            groups = [[c for c in self.sup.children if c is not recorder]]
            if recorder is not None:
                groups.append([recorder])
            clean = self.sup.shutdown(groups, force=lambda: len(self.signals) > 1)
            if self.monitor is not None:
                self.monitor.close()
            for s, handler in old.items():
                signal.signal(s, handler)
            if self._tmp is not None:
                self._tmp.cleanup()
            n = len(self.sup.children)
            noun = ('process', 'processes') if self.config.compose else ('node', 'nodes')
            self.sup.say(f'{n} {noun[n != 1]} down after '
                         f'{time.monotonic() - started:.1f} s; shutdown '
                         f'{"clean" if clean else "NOT clean (see above)"}')
            if self._recording is not None and self._recording.proc is not None:
                self.sup.say(f'bag: {self.config.record.output}')
            if status == EXIT_OK and not clean:
                status = EXIT_FAILED
        if self.signals and status == EXIT_OK:
            status = 128 + self.signals[0]
        return status

    def _pids(self) -> dict[str, int]:
        return {c.label: c.pid for c in self.sup.children if c.running() and c.pid}

    def _start_usage(self) -> None:
        """Called once sim time runs (first /clock after every node is ready)."""
        if self._cpu_start is None and self.monitor is not None \
                and self.monitor.first_clock_ns is not None:
            self._cpu_start = cpu_seconds(self._pids())

    def _report_usage(self) -> None:
        """Real-time factor and CPU per sim second since sim time started (before shutdown)."""
        m = self.monitor
        if m is None or self._cpu_start is None:
            return
        m.spin_once(0.0)
        sim, wall = m.sim_elapsed_s, m.wall_elapsed_s
        if not sim or not wall or wall < 0.5:
            return
        self.usage = GraphUsage.between(self._cpu_start, cpu_seconds(self._pids()), sim, wall)
        for line in usage_lines(self.usage):
            self.sup.say(line)

    def _startup(self, children: list[Child]) -> int | None:
        """Start and wait for ready; None = all ready, else the exit status."""
        for c in children:
            lockstep = self.config.lockstep and c.label != RECORDER_NAME
            self.sup.start(c, member_env(dict(os.environ)) if lockstep else None)
        why = self.sup.wait_ready(children, self.config.ready_timeout,
                                  lambda: bool(self.signals), self._tick)
        if why is None:
            return None
        if why == 'signal':
            self.sup.say('interrupted during start-up')
            return EXIT_OK
        if why == 'died':
            dead = [c for c in children if not c.running()]
            for c in dead:
                self.sup.report_death(c)
            return EXIT_CONFIG if all(c.returncode() == EXIT_CONFIG for c in dead) \
                else EXIT_FAILED
        late = [c.label for c in children if not c.ready.is_set()]
        self.sup.say(f'no "ready" line from {", ".join(late)} within '
                     f'{self.config.ready_timeout:g} s (ready_timeout)')
        return EXIT_FAILED

    def _run(self, recorder: Child | None, nodes: list[Child], started: float) -> int:
        what = f'{len(nodes)} node{"s" if len(nodes) != 1 else ""}'
        if self.config.lockstep:
            what += ' in lockstep'
        if self.config.compose:
            what = (f'{len(self.config.nodes)} nodes in {len(nodes)} '
                    f'process{"es" if len(nodes) != 1 else ""} (composed)')
        if self._recording is not None:
            what += (' and the recorder' if recorder is not None
                     else ", the recorder in the root nodes' process")
        self.sup.say(f'{self.config.path}: starting {what}')
        # the recorder's process first, so that it subscribes before the others publish
        first = [self._recording] if self._recording is not None else []
        for group in (first, [n for n in nodes if n is not self._recording]):
            if group:
                failed = self._startup(group)
                if failed is not None:
                    return failed
            if self.signals:
                return EXIT_OK
        ready_at = time.monotonic()
        self.sup.say(f'all {len(self.sup.children)} ready in {ready_at - started:.1f} s')
        if self.monitor is not None:
            self.monitor.reset_clock()
        while True:
            self._start_usage()
            dead = self.sup.died()
            if dead and self.config.lockstep and self.drop_stalled:
                for c in dead:
                    self.sup.report_death(c)
                    self.sup.children.remove(c)
                self.sup.say('lockstep: the arena drops it from the barrier; going on')
                dead = []
            if dead:
                for c in dead:
                    self.sup.report_death(c)
                self.sup.say('shutting down the other nodes')
                return EXIT_FAILED
            if self.signals:
                self.sup.say(f'{signal.Signals(self.signals[0]).name} received: shutting down')
                return EXIT_OK
            if self.monitor is not None and self.monitor.stalled:
                self.sup.say(f'lockstep stalled: {self.monitor.stalled}')
                if not self.drop_stalled:
                    self.sup.say('stopping the graph')
                    return EXIT_FAILED
                self.monitor.stalled = None
            if self.monitor is not None and self.monitor.event_seen:
                self.sup.say(f'event {self.monitor.event_seen} received: shutting down')
                # the event (and what was sent with it) is still in flight to the other
                # subscribers, a recorder among them: give it a moment to land
                grace_end = time.monotonic() + EVENT_GRACE_S
                while time.monotonic() < grace_end:
                    self._tick(0.05)
                return EXIT_OK
            if self.duration is not None:
                sim = self.monitor.sim_elapsed_s if self.monitor else None
                if self.config.lockstep and self.monitor is not None:
                    sim = self.monitor.sim_time_s     # the arena holds at exactly run_until
                wall = time.monotonic() - ready_at
                if sim is not None and sim >= self.duration:
                    self.sup.say(f'{self.duration:g} s of sim time done: shutting down')
                    return EXIT_OK
                if sim is None and wall >= self.duration:
                    self.sup.say(f'{self.duration:g} s done (wall time, no /clock): '
                                 f'shutting down')
                    return EXIT_OK
            if self.config.timeout is not None and time.monotonic() - started > self.config.timeout:
                what = f' waiting for {self.config.stop_on_event}' if self.config.stop_on_event \
                    else ''
                self.sup.say(f'timeout: {self.config.timeout:g} s wall time{what}: giving up')
                return EXIT_FAILED
            self._tick(0.05)


__all__ = ['EVENT_GRACE_S', 'Launcher', 'register', 'run', 'describe_status', 'RECORDER_NAME']
