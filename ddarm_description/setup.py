from glob import glob

from setuptools import find_packages, setup

package_name = 'ddarm_description'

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
    description=('Arm model of the MIT 3-dof direct-drive arm: parameter sets, motor catalogue, kinematics, '
                 'inertia tensor, URDF generator.'),
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ddarm_description = ddarm_description.report:main'
        ],
    },
)
