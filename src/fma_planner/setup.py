from setuptools import find_packages, setup

package_name = 'fma_planner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    extras_require={'test': ['pytest']},   # colcon test runs pytest (see setup.cfg)
    zip_safe=True,
    maintainer='fma maintainers',
    maintainer_email='fma@example.org',
    description=('Planning and control of fma: tracking controller, mission runner, '
                 'motion primitives (P1), interception MPC (P2).'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'controller=fma_planner.nodes.controller:main',
            'mission=fma_planner.nodes.mission:main',
            'catcher=fma_planner.nodes.catcher:main',
            'mpc=fma_planner.nodes.mpc:main',
        ],
        # `fma experiment <name>`: modules with register(subparsers) (fma_sim.cli.experiment)
        # the controller node's in-process twin (fma_sim.closed_loop.parts.node_part)
        'fma_sim.closed_loop_parts': [
            'controller=fma_planner.experiments.closed_loop_parts:FlightManagerController',
        ],
        'fma.experiments': [
            'catch=fma_planner.experiments.catch',
            'mpc-completeness=fma_planner.experiments.mpc_completeness',
        ],
    },
)
