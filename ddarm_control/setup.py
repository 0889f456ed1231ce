from glob import glob

from setuptools import find_packages, setup

package_name = 'ddarm_control'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ddarm developers',
    maintainer_email='ddarm@example.com',
    description='Per-joint servo nodes and the trajectory commander of the MIT direct-drive arm.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'servo_node = ddarm_control.servo_node:main',
            'commander_node = ddarm_control.commander_node:main',
        ],
    },
)
