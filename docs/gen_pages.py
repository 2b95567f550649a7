"""mkdocs-gen-files script: the reference pages, generated from the code at every build
(tools/docs_reference.py) and the API pages (mkdocstrings, one per core subpackage)."""
from __future__ import annotations

import sys
from pathlib import Path

import mkdocs_gen_files

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / 'tools'))
import docs_reference  # noqa: E402

for name, page in docs_reference.PAGES.items():
    with mkdocs_gen_files.open(f'reference/{name}.md', 'w') as f:
        f.write(page())

API = {  # page -> (title, modules): the pure-Python cores and the message helpers
    'msgs': ('fma_msgs_py: topics, records, conversions, config',
             ['fma_msgs_py.topics', 'fma_msgs_py.records', 'fma_msgs_py.conversions',
              'fma_msgs_py.frames', 'fma_msgs_py.quaternion', 'fma_msgs_py.config']),
    'primitives': ('fma_planner.core.primitives (P1)', ['fma_planner.core.primitives']),
    'catcher': ('fma_planner.core.catcher (P1 §9)', ['fma_planner.core.catcher']),
    'mpc': ('fma_planner.core.interception_mpc (P2)', ['fma_planner.core.interception_mpc']),
    'control': ('fma_planner.core: controller, mission, shaping',
                ['fma_planner.core.tracking_controller', 'fma_planner.core.mission',
                 'fma_planner.core.reference_shaper', 'fma_planner.core.flight_manager']),
    'relaxed-hover': ('fma_failsafe.core: relaxed hover (P3)',
                      ['fma_failsafe.core.hover_solution', 'fma_failsafe.core.attitude_lqr',
                       'fma_failsafe.core.failure_detector', 'fma_failsafe.core.position_loop',
                       'fma_failsafe.core.multicopter']),
    'blind-hover': ('fma_failsafe.core.blind_hover (P4)', ['fma_failsafe.core.blind_hover']),
    'attitude': ('fma_estimator.core.attitude (P5)', ['fma_estimator.core.attitude']),
    'uwb': ('fma_estimator.core.uwb (P6)', ['fma_estimator.core.uwb']),
    'sim': ('fma_sim.core: physics, firmware, sensors',
            ['fma_sim.core.simulation', 'fma_sim.core.firmware', 'fma_sim.core.propulsion',
             'fma_sim.core.imu_model', 'fma_sim.core.mocap_model', 'fma_sim.core.radio_link',
             'fma_sim.core.uwb_ranging', 'fma_sim.core.balls', 'fma_sim.core.throws']),
    'launch': ('fma_sim.cli: launch files', ['fma_sim.cli.launch_file',
                                             'fma_sim.cli.ros_launch_file',
                                             'fma_sim.cli.ros_launch_tags']),
}
with mkdocs_gen_files.open('api/index.md', 'w') as f:
    f.write('# API reference\n\nFrom the docstrings (mkdocstrings). The cores are plain Python + '
            'numpy and never import rclpy; the nodes are thin adapters around them.\n\n')
    for page, (title, modules) in API.items():
        f.write(f'- [{title}]({page}.md)\n')
for page, (title, modules) in API.items():
    with mkdocs_gen_files.open(f'api/{page}.md', 'w') as f:
        f.write(f'# {title}\n\n' + ''.join(f'::: {m}\n\n' for m in modules))
