from glob import glob

from setuptools import find_packages, setup

package_name = 'ddarm_tools'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/experiments',
         glob('config/experiments/*.yaml') + glob('config/experiments/*.csv')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ddarm developers',
    maintainer_email='ddarm@example.com',
    description='MCAP recorder, bag analysis, design analysis and experiments for the MIT direct-drive arm.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ddarm-design = ddarm_tools.design.cli:main',
            'recorder_node = ddarm_tools.recorder_node:main',
            'ddarm_tools = ddarm_tools.cli:main',
            'ddarm-analyze = ddarm_tools.analysis.cli:main',
            'calibrate = ddarm_tools.calibration.calibrate:main',
            'calibration_run = ddarm_tools.calibration.run:main',
            'sim_acceptance = ddarm_tools.calibration.sim_acceptance:main',
            'composed_graph = ddarm_tools.composed_node:main',
        ],
    },
)
