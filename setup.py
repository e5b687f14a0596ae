# Copyright 2026 The wpfcbf_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Build script: ament_python for colcon, and plain setuptools for ``pip install .``."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'wpfcbf_ros'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'bench']),
    package_data={PACKAGE: ['py.typed']},
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/launch', sorted(glob('launch/*.launch.py'))),
        (f'share/{PACKAGE}/config', sorted(glob('config/*.yaml') + glob('config/*.rviz'))),
        (f'share/{PACKAGE}/config/fleets', sorted(glob('config/fleets/*.yaml'))),
    ],
    python_requires='>=3.10',
    install_requires=['setuptools', 'numpy>=1.22', 'scipy>=1.8', 'osqp>=1.0', 'PyYAML>=5.4',
                      'matplotlib>=3.5', 'tqdm>=4.60'],
    extras_require={'test': ['pytest>=7', 'hypothesis>=6', 'quadprog>=0.1.11', 'cvxopt>=1.3',
                             'daqp>=0.5', 'cyclonedds>=11.0', 'rosbags>=0.11',
                             'robotarium-python-simulator', 'dask[distributed]>=2023.1',
                             # pytest -n: the fast tier on every core
                             'pytest-xdist>=3'],
                    'bench': ['quadprog>=0.1.11', 'cvxopt>=1.3', 'daqp>=0.5'],
                    'dds': ['cyclonedds>=11.0'],
                    # rosbag2 bags (MCAP storage) written and read with rosbags' Jazzy types.
                    'bag': ['rosbags>=0.11'],
                    'robotarium': ['robotarium-python-simulator'],
                    'cluster': ['dask[distributed]>=2023.1'],
                    # the type check of the package (mypy, as CI runs it)
                    'typecheck': ['mypy>=1.8', 'types-PyYAML', 'types-tqdm',
                                  'scipy-stubs; python_version >= "3.11"'],
                    # the documentation site: Sphinx with MyST Markdown, as rosdoc2 builds it
                    'docs': ['sphinx>=7', 'myst-parser>=2'],
                    # ROS 2 Jazzy from PyPI (real rcl and Fast DDS), built for CPython 3.11.
                    'ros': [f'{name}; python_version == "3.11"' for name in (
                        'ros-jazzy-rclpy[fastrtps]', 'ros-jazzy-rcl-interfaces',
                        'ros-jazzy-builtin-interfaces', 'ros-jazzy-std-msgs',
                        'ros-jazzy-geometry-msgs', 'ros-jazzy-nav-msgs',
                        'ros-jazzy-diagnostic-msgs', 'ros-jazzy-rosgraph-msgs',
                        'ros-jazzy-visualization-msgs', 'ros-jazzy-std-srvs',
                        'ros-jazzy-lifecycle-msgs')]},
    zip_safe=True,
    maintainer='wpfcbf_ros maintainers',
    maintainer_email='maintainers@wpfcbf-ros.invalid',
    description='Weighted polar finite-time control barrier functions for unicycle fleets',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'wpfcbf = wpfcbf_ros.cli.main:main',
            'controller = wpfcbf_ros.cli.executables:controller',
            'fleet_controller = wpfcbf_ros.cli.executables:fleet_controller',
            'unicycle_sim = wpfcbf_ros.cli.executables:unicycle_sim',
            'supervisor = wpfcbf_ros.cli.executables:supervisor',
            'goal_planner = wpfcbf_ros.cli.executables:goal_planner',
            'controller_managed = wpfcbf_ros.cli.executables:controller_managed',
            'fleet_controller_managed = wpfcbf_ros.cli.executables:fleet_controller_managed',
            'unicycle_sim_managed = wpfcbf_ros.cli.executables:unicycle_sim_managed',
            'supervisor_managed = wpfcbf_ros.cli.executables:supervisor_managed',
            'goal_planner_managed = wpfcbf_ros.cli.executables:goal_planner_managed',
        ],
    },
)
