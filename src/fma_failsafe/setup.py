from setuptools import find_packages, setup

package_name = 'fma_failsafe'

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
    description='Failsafes of fma: relaxed hover after propeller loss (P3), blind-hover watchdog (P4).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'blind_hover_watchdog=fma_failsafe.nodes.blind_hover_watchdog:main',
            'relaxed_hover=fma_failsafe.nodes.relaxed_hover:main',
        ],
        # the onboard relaxed-hover attitude loop, plugged into the fma_sim firmware
        'fma_sim.onboard_controllers': [
            'relaxed_hover=fma_failsafe.core.onboard_relaxed_hover:create',
        ],
        # `fma experiment <name>`: modules with register(subparsers) (fma_sim.cli.experiment)
        'fma.experiments': [
            'blind-hover=fma_failsafe.experiments.blind_hover',
            'relaxed-hover=fma_failsafe.experiments.relaxed_hover',
        ],
    },
)
