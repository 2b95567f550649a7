"""Child processes of ``fma launch``: start, prefix output, wait for "ready", stop with escalation.

Each child runs in its own process group (signals go to the whole group) and gets
``PR_SET_PDEATHSIG`` = SIGTERM so it does not outlive a launcher killed with SIGKILL.
"""
from __future__ import annotations

import collections
import ctypes
import os
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Callable, TextIO

STDERR_TAIL = 30
_PR_SET_PDEATHSIG = 1
try:
    _prctl = ctypes.CDLL(None, use_errno=True).prctl
except (OSError, AttributeError):   # not Linux
    _prctl = None


def _die_with_parent() -> None:   # runs in the child between fork and exec
    if _prctl is not None:
        _prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)


def describe_status(returncode: int) -> str:
    """'exit code 3' or 'signal SIGKILL' for a Popen return code."""
    if returncode < 0:
        try:
            return f'signal {signal.Signals(-returncode).name}'
        except ValueError:
            return f'signal {-returncode}'
    return f'exit code {returncode}'


@dataclass
class Child:
    """One node process and what the launcher knows about it."""

    label: str                     # output prefix, e.g. 'controller'
    what: str                      # 'fma_planner/controller'
    command: list[str]
    ready_name: str | None         # expect '<ready_name> ready'; None = any '<x> ready'
    proc: subprocess.Popen | None = None
    ready: threading.Event = field(default_factory=threading.Event)
    stderr_tail: collections.deque = field(
        default_factory=lambda: collections.deque(maxlen=STDERR_TAIL))
    threads: list[threading.Thread] = field(default_factory=list)
    stopping: bool = False
    stop_signal: str = ''          # the signal that finally stopped it during shutdown

    @property
    def pid(self) -> int | None:
        return self.proc.pid if self.proc else None

    def returncode(self) -> int | None:
        return self.proc.poll() if self.proc else None

    def running(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def signal_group(self, sig: int) -> None:
        if not self.running():
            return
        try:
            os.killpg(self.proc.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    def join_output(self, timeout: float = 1.0) -> None:
        deadline = time.monotonic() + timeout
        for t in self.threads:
            t.join(max(0.0, deadline - time.monotonic()))


class Supervisor:
    """Starts children and stops them; all output goes through one lock-protected printer."""

    def __init__(self, quiet: bool = False, out: TextIO | None = None,
                 err: TextIO | None = None) -> None:
        self.quiet = quiet
        self.out, self.err = out or sys.stdout, err or sys.stderr
        self.children: list[Child] = []
        self._lock = threading.Lock()

    def say(self, text: str) -> None:
        """A launcher message (always shown, on stderr)."""
        with self._lock:
            print(f'[fma launch] {text}', file=self.err, flush=True)

    def _emit(self, child: Child, line: str, stream: TextIO) -> None:
        if not self.quiet:
            with self._lock:
                print(f'[{child.label}] {line}', file=stream, flush=True)

    def start(self, child: Child, env: dict[str, str] | None = None) -> Child:
        env = dict(os.environ if env is None else env)
        env.setdefault('PYTHONUNBUFFERED', '1')
        env.setdefault('RCUTILS_COLORIZED_OUTPUT', '0')
        child.proc = subprocess.Popen(
            child.command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, env=env, process_group=0, preexec_fn=_die_with_parent,
            text=True, errors='replace', bufsize=1)
        ready_re = re.compile(rf'^{re.escape(child.ready_name)} ready$' if child.ready_name
                              else r'^\S+ ready$')

        def pump(stream: TextIO, target: TextIO, is_err: bool) -> None:
            for raw in stream:
                line = raw.rstrip('\n')
                if is_err:
                    child.stderr_tail.append(line)
                elif not child.ready.is_set() and ready_re.match(line.strip()):
                    child.ready.set()
                self._emit(child, line, target)
            stream.close()

        child.threads = [
            threading.Thread(target=pump, args=(child.proc.stdout, self.out, False), daemon=True),
            threading.Thread(target=pump, args=(child.proc.stderr, self.err, True), daemon=True)]
        for t in child.threads:
            t.start()
        self.children.append(child)
        return child

    def wait_ready(self, children: list[Child], timeout: float,
                   should_stop: Callable[[], bool], tick: Callable[[float], None]) -> str | None:
        """Wait for every child's ready line; returns None or the reason it stopped waiting."""
        deadline = time.monotonic() + timeout
        while True:
            pending = [c for c in children if not c.ready.is_set()]
            if not pending:
                return None
            for c in pending:
                if not c.running():
                    return 'died'
            if should_stop():
                return 'signal'
            if time.monotonic() > deadline:
                return 'timeout'
            tick(0.05)

    def died(self) -> list[Child]:
        """Children that exited although nobody asked them to."""
        return [c for c in self.children if not c.stopping and c.returncode() is not None]

    def report_death(self, child: Child) -> None:
        child.join_output()
        self.say(f'node {child.label!r} ({child.what}, pid {child.pid}) died: '
                 f'{describe_status(child.returncode())}')
        if child.stderr_tail:
            with self._lock:
                print(f'[fma launch] last stderr lines of {child.label}:', file=self.err)
                for line in child.stderr_tail:
                    print(f'    {line}', file=self.err)
                self.err.flush()

    def shutdown(self, groups: list[list[Child]], *, sigint_timeout: float = 6.0,
                 sigterm_timeout: float = 3.0, kill_timeout: float = 2.0,
                 force: Callable[[], bool] = lambda: False) -> bool:
        """Stop ``groups`` one after another (SIGINT, then SIGTERM, then SIGKILL).

        Returns True when every child stopped on SIGINT with exit code 0 (or had already
        stopped). ``force()`` true (a second Ctrl-C) skips straight to SIGKILL.
        """
        clean = True
        for group in groups:
            gone = {id(c) for c in group if c.proc is not None and c.proc.poll() is not None}
            for c in group:
                c.stopping = True
            steps = ((signal.SIGINT, sigint_timeout), (signal.SIGTERM, sigterm_timeout),
                     (signal.SIGKILL, kill_timeout))
            for sig, timeout in steps:
                alive = [c for c in group if c.running()]
                if not alive:
                    break
                if sig != signal.SIGINT:
                    clean = False
                    self.say(f'{", ".join(c.label for c in alive)} still running: '
                             f'sending {sig.name}')
                for c in alive:
                    c.stop_signal = sig.name
                    c.signal_group(sig)
                deadline = time.monotonic() + timeout
                while any(c.running() for c in alive) and time.monotonic() < deadline:
                    if force() and sig != signal.SIGKILL:
                        break
                    time.sleep(0.02)
            for c in group:
                if c.proc is not None and id(c) not in gone:   # died earlier: reported then
                    try:
                        c.proc.wait(timeout=kill_timeout)
                    except subprocess.TimeoutExpired:
                        clean = False
                        self.say(f'{c.label} (pid {c.pid}) does not die even on SIGKILL')
                        continue
                    c.join_output()
                    # a node that exits 0 on its own is fine; anything else during shutdown isn't
                    if c.proc.returncode not in (0, -signal.SIGINT):
                        clean = False
                        self.say(f'{c.label} stopped with {describe_status(c.proc.returncode)}')
        # last resort: make sure no process group survives
        for c in self.children:
            if c.proc is not None:
                try:
                    os.killpg(c.proc.pid, 0)
                    os.killpg(c.proc.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
        return clean
