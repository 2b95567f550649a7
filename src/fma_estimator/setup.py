from setuptools import find_packages, setup

package_name = 'fma_estimator'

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
    description='State estimation of fma: mocap estimator, attitude Kalman filters (P5), UWB estimator (P6).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'mocap_estimator=fma_estimator.nodes.mocap_estimator:main',
            'uwb_ekf=fma_estimator.nodes.uwb_ekf:main',
        ],
        # `fma experiment <name>`: modules with register(subparsers) (fma_sim.cli.experiment)
        # the mocap_estimator node's in-process twin (fma_sim.closed_loop.parts.node_part)
        'fma_sim.closed_loop_parts': [
            'mocap_estimator=fma_estimator.experiments.closed_loop_parts:MocapFilterEstimator',
        ],
        'fma.experiments': [
            'attitude-nees=fma_estimator.experiments.consistency',   # + reset-ensemble
            'uwb=fma_estimator.experiments.uwb',
        ],
    },
)
