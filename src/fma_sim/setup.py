import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'fma_sim'
CONFIG = os.path.join('..', '..', 'config')   # the repository's config/, installed beside launch/


def config_files() -> list[tuple[str, list[str]]]:
    """share/fma_sim/config/...: parameter, world, vehicle, UWB, scenario files."""
    out = []
    for folder, _dirs, files in sorted(os.walk(CONFIG)):
        rel = os.path.relpath(folder, CONFIG)
        paths = sorted(os.path.join(folder, f) for f in files)
        if paths:
            out.append((os.path.normpath(os.path.join('share', package_name, 'config', rel)),
                        paths))
    return out


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', sorted(glob('launch/*.launch.yaml'))),
    ] + config_files(),
    install_requires=['setuptools'],
    extras_require={'ray': ['ray==2.60.0'],     # campaigns on a Ray cluster (--ray)
                    'test': ['pytest']},        # colcon test runs pytest (see setup.cfg)
    zip_safe=True,
    maintainer='fma maintainers',
    maintainer_email='fma@example.org',
    description=('MuJoCo arena of fma: vehicles, onboard firmware, IMU, motion capture, command radio, '
                 'clock; and the fma command-line tool.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'uwb=fma_sim.nodes.uwb:main',
            'arena=fma_sim.nodes.arena:main',
            'mocap=fma_sim.nodes.mocap:main',
            'radio=fma_sim.nodes.radio:main',
            'recorder=fma_sim.nodes.recorder:main',
            'replay=fma_sim.nodes.replay:main',
            'viz=fma_sim.nodes.viz:main',
            'fma=fma_sim.cli.main:main',
        ],
        'fma.scenario_metrics': [
            'hover_error=fma_sim.cli.scenario_metrics:hover_error',
            'mocap_gaps=fma_sim.cli.scenario_metrics:mocap_gaps',
            'events=fma_sim.cli.scenario_metrics:events',
            'estimate_error=fma_sim.cli.scenario_metrics:max_position_error',
            'min_separation=fma_sim.cli.fleet_metrics:min_separation',
            'fleet=fma_sim.cli.fleet_metrics:fleet',
            'tracking_error=fma_sim.cli.fleet_metrics:tracking_error',
            'failsafe_outcome=fma_sim.cli.fleet_metrics:failsafe_outcome',
        ],
    },
)
