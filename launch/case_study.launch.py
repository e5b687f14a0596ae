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
The case study under ROS 2: the simulator, N namespaced controllers and the supervisor.

    ros2 launch wpfcbf_ros case_study.launch.py [params_file:=FILE] [num_robots:=N]
        [shutdown_on_converged:=true]

Robot names and initial poses come from the parameter file (the simulator's ``robots`` and
``initial_poses``); the first ``num_robots`` are started. Each controller runs as
``/<robot>/controller`` and is given ``robot_name`` and ``neighbours`` (every other robot started).
With ``shutdown_on_converged:=true`` the launch ends when the supervisor exits.
"""

from launch import LaunchContext, LaunchDescription
from launch.actions import (DeclareLaunchArgument, EmitEvent, OpaqueFunction,
                            RegisterEventHandler)
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from wpfcbf_ros.fleet.config import load_fleet_config


def launch_fleet(context: LaunchContext):
    """Create the nodes for the robots the parameter file lists."""
    params_file = LaunchConfiguration('params_file').perform(context)
    count = int(LaunchConfiguration('num_robots').perform(context))
    shutdown = LaunchConfiguration('shutdown_on_converged').perform(context).lower() == 'true'
    config = load_fleet_config(params_file, robots=count)
    names = list(config.robots)
    simulator = Node(package='wpfcbf_ros', executable='unicycle_sim', name='unicycle_sim',
                     output='screen',
                     parameters=[params_file, {'robots': names, 'initial_poses': list(
                         config.simulator['initial_poses'])}])
    controllers = [
        Node(package='wpfcbf_ros', executable='controller', name='controller', namespace=name,
             output='screen',
             parameters=[params_file, {'robot_name': name,
                                       'neighbours': [n for n in names if n != name]}])
        for name in names]
    supervisor = Node(package='wpfcbf_ros', executable='supervisor', name='supervisor',
                      output='screen',
                      parameters=[params_file, {'robots': names,
                                                'shutdown_on_converged': shutdown}])
    actions = [simulator, *controllers, supervisor]
    if shutdown:
        actions.append(RegisterEventHandler(OnProcessExit(
            target_action=supervisor, on_exit=[EmitEvent(event=Shutdown(
                reason='every robot converged'))])))
    return actions


def generate_launch_description() -> LaunchDescription:
    """Return the case study launch description."""
    default_params = PathJoinSubstitution([FindPackageShare('wpfcbf_ros'), 'config',
                                           'case_study.yaml'])
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameter file of the fleet'),
        DeclareLaunchArgument('num_robots', default_value='6',
                              description='how many of the file\'s robots to start'),
        DeclareLaunchArgument('shutdown_on_converged', default_value='false',
                              description='end the launch once every robot converged'),
        OpaqueFunction(function=launch_fleet),
    ])
