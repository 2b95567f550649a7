"""Process entry point and parameter helpers shared by every fma node.

:func:`run_node` follows the pattern known to exit cleanly with the PyPI rclpy:
own SIGINT/SIGTERM handling, ``spin_once`` loop, a "ready" line for harnesses,
a watchdog against rare hangs in ``destroy_node``. A node whose constructor
rejects its parameters or config exits with status 2 and a one-line reason
instead of a traceback. :func:`run_nodes` runs several nodes in one process on one
executor (composition, :mod:`fma_msgs_py.container`).
"""
from __future__ import annotations

import os
import signal
import sys
import threading
from typing import Any, Callable, Sequence

EXIT_BAD_CONFIG = 2
LOCKSTEP_SLICE_S = 0.004     # lockstep: wall time between two spins of the executor (services, wall timers)


class ParameterError(ValueError):
    """A node parameter with an unusable value; the message names it."""


def run_node(factory: Callable[[], Any], args: Sequence[str] | None = None, *,
             shutdown_grace_s: float = 3.0) -> int:
    """Run one node in this process until SIGINT/SIGTERM; the exit status."""
    return run_nodes([factory], args, shutdown_grace_s=shutdown_grace_s)


def make_executor() -> Any:
    """The executor of every fma process: rclpy's EventsExecutor (a C++ event queue: no
    wait set rebuilt in Python per wake-up, which cost a SingleThreadedExecutor node most of
    its CPU); ``FMA_EXECUTOR=single`` selects the SingleThreadedExecutor instead."""
    choice = os.environ.get('FMA_EXECUTOR', 'events')
    if choice == 'single':
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()
    if choice != 'events':
        raise ValueError(f"FMA_EXECUTOR must be 'events' or 'single', got {choice!r}")
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def run_nodes(factories: Sequence[Callable[[], Any]], args: Sequence[str] | None = None, *,
              ready_name: str | None = None, shutdown_grace_s: float = 3.0) -> int:
    """Run several nodes in one process, on one executor (``fma launch`` composition): each
    prints its "<name> ready" line, then ``ready_name`` (when given) prints one for all.

    A node whose constructor rejects its parameters or config stops the whole process with
    exit status 2 and a one-line reason.
    """
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from fma_msgs_py.config import ConfigError

    argv = list(sys.argv if args is None else args)
    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # rcl rejects malformed --ros-args / params files here
        print(f'error: cannot start ROS node: {exc}'.splitlines()[0], file=sys.stderr)
        print(f'  (arguments: {" ".join(argv[1:])})', file=sys.stderr)
        return EXIT_BAD_CONFIG
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    from fma_msgs_py import lockstep_member, lockstep_protocol
    if lockstep_protocol.requested():
        lockstep_member.install()
    nodes: list[Any] = []
    try:
        for factory in factories:
            nodes.append(factory())
    except (ConfigError, ParameterError) as exc:
        print(f'error: {exc}', file=sys.stderr)
        _close(nodes)
        _destroy(nodes)
        rclpy.try_shutdown()
        return EXIT_BAD_CONFIG
    except Exception as exc:
        from rclpy.exceptions import ParameterException
        if isinstance(exc, ParameterException) or type(exc).__name__.startswith('Parameter'):
            print(f'error: bad parameter: {exc}', file=sys.stderr)
            _close(nodes)
            _destroy(nodes)
            rclpy.try_shutdown()
            return EXIT_BAD_CONFIG
        raise
    member = lockstep_member.current()    # installed above, or by the arena (lockstep:=true)
    if member is not None:
        member.adopt(nodes)               # it sets the node clocks itself: no /clock follower
    elif os.environ.get('FMA_LEAN_CLOCK', '1') != '0':
        from fma_msgs_py.sim_clock import use_lean_clock
        for node in nodes:
            use_lean_clock(node)
    executor = make_executor()
    for node in member.extra_nodes() if member else []:
        executor.add_node(node)
    for node in nodes:
        executor.add_node(node)
        print(f'{node.get_name()} ready', flush=True)
    if ready_name:
        print(f'{ready_name} ready', flush=True)
    try:
        while not stop.is_set():
            if member is None:
                executor.spin_once(timeout_sec=0.1)
            else:                         # the barrier's datagrams, then the executor's events
                member.serve(LOCKSTEP_SLICE_S)
                executor.spin_once(timeout_sec=0)
    except KeyboardInterrupt:
        pass
    finally:
        try:
            _close(nodes)
        finally:
            watchdog = threading.Timer(shutdown_grace_s, lambda: os._exit(0))
            watchdog.daemon = True
            watchdog.start()
            executor.shutdown()
            _destroy(nodes)
            rclpy.try_shutdown()
            watchdog.cancel()
    return 0


def _close(nodes: list[Any]) -> None:
    """Call ``close()`` of the nodes that have one (a recorder finishes its bag), the first
    built last, so a recorder built first outlives what it records."""
    for node in reversed(nodes):
        node.get_logger().info('shutting down')
        closer = getattr(node, 'close', None)
        if callable(closer):
            closer()


def _destroy(nodes: list[Any]) -> None:
    for node in nodes:
        try:
            node.destroy_node()
        except Exception:   # noqa: BLE001 - shutting down anyway
            pass


# --- parameters -------------------------------------------------------------------------
# Parameters declared with declare()/string_list() are read when the node starts. A node that
# applies some of them while running names those with runtime_parameters() (its own on-set
# callback checks their values); a SetParameters request for any other one is refused with
# the reason "read at start-up only", so a running node never reports successful=true for a
# value it does not use. Every float has a range in its descriptor (the given one, else
# +-1e300), which refuses NaN and +-Inf at start-up and at run time; float arrays are checked
# for finiteness by the guard.
_FINITE = 1e300


def _guard(node: Any) -> None:
    """Install the set-parameters guard of :func:`declare` once per node."""
    if getattr(node, '_fma_declared', None) is not None:
        return
    node._fma_declared = set()
    node._fma_runtime = set()

    from rcl_interfaces.msg import SetParametersResult

    def check(params) -> Any:
        for p in params:
            if p.name not in node._fma_declared or not node.has_parameter(p.name):
                continue                  # being declared, or not one of ours (use_sim_time)
            if not _is_runtime(node, p.name):
                return SetParametersResult(
                    successful=False, reason=f'parameter {p.name} is read at start-up only '
                    f'(restart {node.get_name()} with the new value); runtime parameters of '
                    f'{node.get_name()}: {", ".join(sorted(node._fma_runtime)) or "none"}')
            problem = _value_problem(p.name, p.value)
            if problem:
                return SetParametersResult(successful=False, reason=problem)
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(check)


def _is_runtime(node: Any, name: str) -> bool:
    from fnmatch import fnmatchcase
    return any(fnmatchcase(name, pattern) for pattern in node._fma_runtime)


def _value_problem(name: str, value: Any) -> str:
    import math
    values = value if isinstance(value, (list, tuple)) else [value]
    for v in values:
        if isinstance(v, float) and not math.isfinite(v):
            return f'parameter {name}: {value!r} is not finite'
    return ''


def runtime_parameters(node: Any, names: Any) -> None:
    """Mark ``names`` (exact names or shell patterns such as ``'command_*'``) as parameters the
    node applies while running (see above)."""
    _guard(node)
    node._fma_runtime.update(names)


def declare(node: Any, name: str, default: Any, description: str, *,
            minimum: float | None = None, maximum: float | None = None,
            read_only: bool = False) -> Any:
    """Declare a parameter with a description (and range), return its value, validated.

    A float without a range gets +-1e300 (finite); a float array must be finite; see
    :func:`runtime_parameters` for changes while the node runs.
    """
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    _guard(node)
    descriptor = ParameterDescriptor(description=description, read_only=read_only)
    if minimum is None and maximum is None and isinstance(default, float):
        minimum, maximum = -_FINITE, _FINITE
    if minimum is not None or maximum is not None:
        lo = -1e300 if minimum is None else minimum
        hi = 1e300 if maximum is None else maximum
        if isinstance(default, bool):
            pass
        elif isinstance(default, int):
            descriptor.integer_range = [IntegerRange(from_value=int(max(lo, -2**62)),
                                                     to_value=int(min(hi, 2**62)), step=0)]
        elif isinstance(default, float):
            descriptor.floating_point_range = [FloatingPointRange(from_value=float(lo),
                                                                  to_value=float(hi), step=0.0)]
    try:
        value = node.declare_parameter(name, default, descriptor).value
    except Exception as exc:  # wrong type or out of range in a params file
        raise ParameterError(f'parameter {node.get_name()}.{name}: {exc}') from None
    problem = _value_problem(name, value)
    if problem:
        raise ParameterError(f'{node.get_name()}: {problem}')
    node._fma_declared.add(name)
    return value


def string_list(node: Any, name: str, default: list[str], description: str) -> list[str]:
    """A string-array parameter; ``''`` entries are dropped, so ``['']`` means "none".

    ROS cannot type an empty list, so an empty default is declared as ``['']``: the parameter
    then always has a value (GetParameters answers nothing at all for a parameter declared
    without one) and a YAML file or ``ros2 param set`` can say ``['']`` for "none".
    """
    from rcl_interfaces.msg import ParameterDescriptor

    _guard(node)
    try:
        value = node.declare_parameter(name, list(default) or [''],
                                       ParameterDescriptor(description=description)).value
    except Exception as exc:
        raise ParameterError(f'parameter {node.get_name()}.{name}: {exc}') from None
    node._fma_declared.add(name)
    return [v for v in value if v]


class WarningThrottle:
    """Log a warning at most once per ``period`` per key, on the node's (sim) clock.

    Bad input arrives at sensor rates; one line per kind of problem every couple of seconds
    names it without flooding the log. A clock that jumps back (replay, sim restart) re-arms
    the key. :meth:`warn` returns True when the line was logged.
    """

    def __init__(self, node: Any, period: float = 2.0) -> None:
        self._node = node
        self._period = period
        self._last: dict[str, float] = {}

    def warn(self, key: str, text: str, period: float | None = None) -> bool:
        now = self._node.get_clock().now().nanoseconds * 1e-9
        last = self._last.get(key)
        if last is not None and 0.0 <= now - last < (self._period if period is None else period):
            return False
        self._last[key] = now
        self._node.get_logger().warning(text)
        return True
