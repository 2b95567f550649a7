"""The tags and attributes of ROS 2 Jazzy's YAML launch format, as ``launch`` and ``launch_ros``
expose them to their frontends (each action's ``parse``), and the subset ``fma launch`` runs.

A YAML launch file is ``launch: [ {<tag>: {<attribute>: value, ...}}, ... ]``; ``group`` and
``timer`` hold their actions under ``children:``. Every action also takes ``if`` / ``unless``.
Read from the jazzy branches of ros2/launch (``launch/actions``) and ros2/launch_ros
(``launch_ros/actions``); there is no published schema file for the YAML frontend.
"""
from __future__ import annotations

CONDITIONS = frozenset({'if', 'unless'})

_PROCESS = frozenset({'cmd', 'cwd', 'name', 'launch-prefix', 'output', 'respawn',
                      'respawn_max_retries', 'respawn_delay', 'sigkill_timeout',
                      'sigterm_timeout', 'shell', 'emulate_tty', 'env', 'on_exit'})

#: tag -> attributes, for every action the Jazzy frontends expose (conditions excluded)
DOCUMENTED_TAGS: dict[str, frozenset[str]] = {
    # ros2/launch
    'arg': frozenset({'name', 'default', 'description', 'choice'}),
    'let': frozenset({'name', 'value'}),
    'group': frozenset({'scoped', 'forwarding', 'keep', 'children'}),
    'include': frozenset({'file', 'arg'}),
    'executable': _PROCESS,
    'log': frozenset({'message'}),
    'set_env': frozenset({'name', 'value'}),
    'unset_env': frozenset({'name'}),
    'append_env': frozenset({'name', 'value', 'prepend', 'separator'}),
    'reset_env': frozenset(),
    'reset': frozenset({'keep'}),
    'shutdown': frozenset({'reason'}),
    'timer': frozenset({'period', 'cancel_on_shutdown', 'children'}),
    # ros2/launch_ros
    'node': (_PROCESS - {'cmd'}) | {'pkg', 'exec', 'exec_name', 'namespace', 'param', 'remap',
                                    'args', 'ros_args'},
    'push-ros-namespace': frozenset({'namespace'}),
    'push_ros_namespace': frozenset({'namespace'}),
    'set_parameter': frozenset({'name', 'value'}),
    'set_parameters_from_file': frozenset({'filename'}),
    'set_remap': frozenset({'from', 'to'}),
    'set_use_sim_time': frozenset({'value'}),
    'set_ros_log_dir': frozenset({'new_log_dir'}),
    'ros_timer': frozenset({'period', 'children'}),
    'node_container': frozenset(),      # composable nodes: C++ only, never used here
    'load_composable_node': frozenset(),
}

#: attributes of the nested entities (``param:``, ``remap:``, ``arg:`` of include, ...)
DOCUMENTED_SUBENTITIES: dict[tuple[str, str], frozenset[str]] = {
    ('node', 'param'): frozenset({'name', 'value', 'type', 'from', 'allow_substs', 'param'}),
    ('node', 'remap'): frozenset({'from', 'to'}),
    ('node', 'env'): frozenset({'name', 'value'}),
    ('include', 'arg'): frozenset({'name', 'value'}),
    ('arg', 'choice'): frozenset({'value'}),
}

#: substitutions ``$(name ...)`` of the Jazzy frontends
DOCUMENTED_SUBSTITUTIONS = frozenset({
    'all', 'and', 'anon', 'any', 'command', 'dirname', 'env', 'equals', 'eval', 'file-content',
    'filename', 'find-exec', 'if', 'launch_log_dir', 'log_dir', 'not', 'not-equals', 'or', 'var',
    'exec-in-pkg', 'find-pkg-prefix', 'find-pkg-share', 'param'})

#: what ``fma launch`` understands (a subset of the above)
SUPPORTED_TAGS: dict[str, frozenset[str]] = {
    'arg': frozenset({'name', 'default', 'description', 'choice'}),
    'let': frozenset({'name', 'value'}),
    'group': frozenset({'scoped', 'children'}),
    'include': frozenset({'file', 'arg'}),
    'log': frozenset({'message'}),
    'node': frozenset({'pkg', 'exec', 'name', 'namespace', 'param', 'remap', 'args', 'ros_args',
                       'output'}),
    'push-ros-namespace': frozenset({'namespace'}),
    'push_ros_namespace': frozenset({'namespace'}),
    'set_parameter': frozenset({'name', 'value'}),
    'set_parameters_from_file': frozenset({'filename'}),
    'set_remap': frozenset({'from', 'to'}),
}
SUPPORTED_SUBENTITIES: dict[tuple[str, str], frozenset[str]] = {
    ('node', 'param'): frozenset({'name', 'value', 'from'}),
    ('node', 'remap'): frozenset({'from', 'to'}),
    ('include', 'arg'): frozenset({'name', 'value'}),
    ('arg', 'choice'): frozenset({'value'}),
}
SUPPORTED_SUBSTITUTIONS = frozenset({'var', 'find-pkg-share', 'env', 'dirname'})
