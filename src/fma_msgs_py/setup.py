from setuptools import find_packages, setup

package_name = 'fma_msgs_py'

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
    description=('Shared vocabulary of fma: topic names and QoS, frames, '
                 'typed records, message conversions, config schema.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
        ],
    },
)
