from setuptools import find_packages, setup

package_name = 'fma_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    extras_require={'ray': ['ray==2.60.0']},      # campaigns on a Ray cluster (--ray)
    zip_safe=True,
    maintainer='fma maintainers',
    maintainer_email='fma@example.org',
    description='MuJoCo arena of fma: vehicles, onboard firmware, IMU, motion capture, command radio, clock; and the fma command-line tool.',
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
