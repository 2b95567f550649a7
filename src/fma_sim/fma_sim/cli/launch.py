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
import signal
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

import yaml

from fma_msgs_py.config import ConfigError
from fma_sim.cli.ament import find_executable
from fma_sim.cli.errors import CliError
from fma_sim.cli.launch_file import RECORDER_NAME, LaunchConfig, RecordSpec, load_launch_file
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
    p.add_argument('--world', type=Path, metavar='FILE',
                   help='world file (replaces world: of the launch file): its vehicles get the '
                   'per_vehicle nodes, $(world) in node args names it')
    p.add_argument('--vehicles', nargs='+', metavar='V',
                   help='start the per_vehicle nodes for these vehicles only, e.g. --vehicles '
                   'cf1 cf2 or cf1,cf2 (default: every vehicle of the world)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.duration is not None and not args.duration > 0:
        raise CliError(f'--duration must be > 0, got {args.duration}')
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
    return Launcher(config, duration=args.duration, quiet=args.quiet).run()


class Launcher:
    """Runs one launch configuration to its end; :meth:`run` returns the exit status."""

    def __init__(self, config: LaunchConfig, duration: float | None = None,
                 quiet: bool = False) -> None:
        self.config, self.duration = config, duration
        self.sup = Supervisor(quiet=quiet)
        self.signals: list[int] = []
        self.monitor = None
        self._stop_wait = threading.Event()
        self._tmp: tempfile.TemporaryDirectory | None = None

    # --- setup ----------------------------------------------------------------------------
    def _children(self) -> tuple[Child | None, list[Child]]:
        """Resolve every executable first: nothing starts if one is missing."""
        def child(spec) -> Child:
            exe = find_executable(spec.package, spec.executable)
            return Child(spec.label, f'{spec.package}/{spec.executable}',
                         spec.command(exe.path, self._parameters_file(spec)), spec.name)

        recorder = None
        if self.config.record is not None:
            if self.config.record.output and Path(self.config.record.output).exists():
                raise CliError(f'record output {self.config.record.output} exists already '
                               f'(bags are never overwritten)')
            recorder = child(self.config.record.node(self.config.params))
        return recorder, [child(n) for n in self.config.nodes]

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
            if self.config.stop_on_event or self.duration is not None:
                from fma_sim.cli.launch_monitor import LaunchMonitor
                self.monitor = LaunchMonitor(self.config.stop_on_event)
            status = self._run(recorder, nodes, started)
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
            self.sup.say(f'{n} node{"s" if n != 1 else ""} down after '
                         f'{time.monotonic() - started:.1f} s; shutdown '
                         f'{"clean" if clean else "NOT clean (see above)"}')
            if recorder is not None and recorder.proc is not None:
                self.sup.say(f'bag: {self._bag_path(recorder)}')
            if status == EXIT_OK and not clean:
                status = EXIT_FAILED
        if self.signals and status == EXIT_OK:
            status = 128 + self.signals[0]
        return status

    def _bag_path(self, recorder: Child) -> str:
        if self.config.record and self.config.record.output:
            return self.config.record.output
        for line in recorder.stderr_tail:
            if 'recording to ' in line:
                return line.split('recording to ', 1)[1].split(' (')[0]
        return '(see the recorder output)'

    def _startup(self, children: list[Child]) -> int | None:
        """Start and wait for ready; None = all ready, else the exit status."""
        for c in children:
            self.sup.start(c)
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
        self.sup.say(f'{self.config.path}: starting {len(nodes)} node'
                     f'{"s" if len(nodes) != 1 else ""}' + (' and the recorder' if recorder else ''))
        for group in ([recorder] if recorder else [], nodes):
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
            dead = self.sup.died()
            if dead:
                for c in dead:
                    self.sup.report_death(c)
                self.sup.say('shutting down the other nodes')
                return EXIT_FAILED
            if self.signals:
                self.sup.say(f'{signal.Signals(self.signals[0]).name} received: shutting down')
                return EXIT_OK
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
