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

"""
One robot's controller, for hardware.

    ros2 launch wpfcbf_ros robot.launch.py robot:=robot_1 neighbours:=robot_2,robot_3
        [params_file:=FILE] [fleet:=FILE] [cmd_vel_stamped:=true]

Starts ``/<robot>/controller`` with the parameter file (default: the package's robotarium.yaml
then case_study.yaml values), reading ``/<robot>/odom`` and publishing ``/<robot>/cmd_vel``.
Use ``cmd_vel_stamped:=true`` for Jazzy's diff_drive_controller, which takes TwistStamped.

With ``fleet:=FILE``, a fleet description that names the robot: its neighbours are the
description's other robots (unless ``neighbours`` is given), its overrides and
``cmd_vel_stamped`` come after the parameter file, and every robot's topics are remapped as the
description says, as ``case_study.launch.py fleet:=FILE`` starts it.
"""

import tempfile

from launch import LaunchContext, LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.fleet_description import load_fleet_description, write_parameter_file


def launch_robot(context: LaunchContext):
    """Create the controller node of one robot."""
    robot = LaunchConfiguration('robot').perform(context)
    neighbours = [n for n in LaunchConfiguration('neighbours').perform(context).split(',') if n]
    stamped = LaunchConfiguration('cmd_vel_stamped').perform(context).lower()
    files = [LaunchConfiguration('params_file').perform(context)]
    remappings = []
    fleet = LaunchConfiguration('fleet').perform(context)
    if fleet:
        description = load_fleet_description(fleet)
        if robot not in description.names:
            raise ParameterError('robot', f'{robot} is not a robot of {fleet} (expected one of '
                                          f'{", ".join(description.names)})')
        neighbours = neighbours or [n for n in description.names if n != robot]
        blocks = {key: values for key, values in description.parameter_blocks().items()
                  if key == f'/{robot}/controller'}
        folder = tempfile.mkdtemp(prefix='wpfcbf_fleet_')
        files.append(str(write_parameter_file(blocks, f'{folder}/{robot}.params.yaml',
                                              [f'{robot} of the fleet description {fleet}'])))
        remappings = description.remappings()
    values = {'robot_name': robot}
    if stamped:
        values['cmd_vel_stamped'] = stamped == 'true'
    if neighbours:      # launch_ros refuses an empty list; rcl would read it as no value
        values['neighbours'] = neighbours
    return [Node(package='wpfcbf_ros', executable='controller', name='controller',
                 namespace=robot, output='screen', parameters=[*files, values],
                 remappings=remappings)]


def generate_launch_description() -> LaunchDescription:
    """Return the single-robot launch description."""
    default_params = PathJoinSubstitution([FindPackageShare('wpfcbf_ros'), 'config',
                                           'robotarium.yaml'])
    return LaunchDescription([
        DeclareLaunchArgument('robot', description='robot name, also the namespace'),
        DeclareLaunchArgument('neighbours', default_value='',
                              description='comma-separated names of the other robots'),
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameter file'),
        DeclareLaunchArgument('fleet', default_value='',
                              description='fleet description that names the robot'),
        DeclareLaunchArgument('cmd_vel_stamped', default_value='',
                              description='publish geometry_msgs/TwistStamped (empty: as the '
                                          'files say, else false)'),
        OpaqueFunction(function=launch_robot),
    ])
