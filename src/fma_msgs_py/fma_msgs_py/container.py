"""Several fma nodes in one process: ``python -m fma_msgs_py.container``, used by ``fma launch``'s
composition (``compose:``), like ``ros2 component`` containers.

Every node stays the rclpy node ``ros2 run`` starts on its own (same class, same name,
parameters, topics); only the process and the executor are shared. Messages between nodes of
one process stay inside it (Fast DDS delivers them in-process) and ``/clock`` reaches the
process once instead of once per node process: that is what composition saves.

Usage::

    python -m fma_msgs_py.container --name cf1_stack fma_estimator/mocap_estimator \\
        fma_planner/controller --ros-args --params-file ... -r controller:__ns:=/cf1 ...

Each ``PKG/EXECUTABLE`` names a node entry point (``PKG.nodes.EXECUTABLE``); the module's one
rclpy ``Node`` subclass is built with no arguments, as its ``main()`` does. Arguments after
``--ros-args`` are the process's ROS arguments: node-specific ones must carry the node-name
prefix (``-r controller:/a:=/b``, ``-p controller:x:=1``), which ``fma launch`` writes.
The process prints every node's "<name> ready" line, then "<container name> ready".
"""
from __future__ import annotations

import argparse
import importlib
import inspect
import sys
from typing import Any, Callable

from fma_msgs_py.node_process import EXIT_BAD_CONFIG, run_nodes


def node_factory(entry: str) -> Callable[[], Any]:
    """The node class of ``PKG/EXECUTABLE`` (module ``PKG.nodes.EXECUTABLE``)."""
    from rclpy.node import Node

    package, sep, executable = entry.partition('/')
    if not sep or not package or not executable:
        raise ValueError(f'{entry!r}: expected PACKAGE/EXECUTABLE, e.g. fma_planner/controller')
    module_name = f'{package}.nodes.{executable}'
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ValueError(f'{entry!r}: no node module {module_name} ({exc})') from None
    classes = [obj for obj in vars(module).values()
               if inspect.isclass(obj) and issubclass(obj, Node) and obj is not Node
               and obj.__module__ == module.__name__]
    if len(classes) != 1:
        raise ValueError(f'{entry!r}: {module_name} defines {len(classes)} rclpy node classes '
                         f'(composition needs exactly one)')
    return classes[0]


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args: list[str] = []
    if '--ros-args' in argv:
        i = argv.index('--ros-args')
        argv, ros_args = argv[:i], argv[i:]
    parser = argparse.ArgumentParser(
        prog='python -m fma_msgs_py.container',
        description='Run several fma nodes in one process on one executor.')
    parser.add_argument('--name', default='fma_container',
                        help='name printed in the final "<name> ready" line')
    parser.add_argument('nodes', nargs='+', metavar='PKG/EXECUTABLE',
                        help='node entry points, e.g. fma_planner/controller')
    args = parser.parse_args(argv)
    try:
        factories = [node_factory(entry) for entry in args.nodes]
    except ValueError as exc:
        print(f'error: {exc}', file=sys.stderr)
        return EXIT_BAD_CONFIG
    return run_nodes(factories, [f'fma_container_{args.name}'] + ros_args,
                     ready_name=args.name)


if __name__ == '__main__':
    raise SystemExit(main())
