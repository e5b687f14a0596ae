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

    ros2 launch wpfcbf_ros case_study.launch.py [params_file:=FILE] [fleet:=FILE] [num_robots:=N]
        [sim:=true|false] [shutdown_on_converged:=true] [use_sim_time:=false]
        [controllers:=per_robot|fleet] [managed:=true] [pose_source:=odometry|fleet_poses]

The nodes and their per-node values come from ``wpfcbf_ros.runs.launch_plan.fleet_nodes``, the
one list that the in-process and DDS runs and the rclpy fleet test use too: robot names and
initial poses from the parameter file (the simulator's ``robots`` and ``initial_poses``), the
first ``num_robots`` of them, each controller as ``/<robot>/controller`` with ``robot_name``,
``neighbours`` (every other robot started) and ``use_sim_time`` (the simulator's ``/clock``).
``controllers:=fleet`` runs those controller nodes in one process, ``fleet_controller``, instead
of a process each. With ``shutdown_on_converged:=true`` the launch ends when the supervisor
exits.

``fleet:=FILE`` is a fleet description (``wpfcbf_ros.params.fleet_description``): the robots,
their initial poses and per-robot overrides come from it, written as a parameter file that every
node takes after ``params_file`` (so it wins), and its topic remappings go to every node.
``sim:=false`` starts no simulator: the robots are real, nothing publishes ``/clock`` and
``use_sim_time`` (which follows ``sim``) is false.
``pose_source:=fleet_poses`` has every controller and the supervisor take the poses from
``/fleet/poses`` (``pose_source_settings``: a parameter file after the others, whose blocks
win).
``managed:=true`` starts every node as a lifecycle node (the ``*_managed`` executables) and
brings each up as soon as it can: configure once its services answer, activate once configured.
"""

import tempfile

from launch import LaunchContext, LaunchDescription
from launch.actions import (DeclareLaunchArgument, EmitEvent, OpaqueFunction,
                            RegisterEventHandler)
from launch.event_handlers import OnProcessExit
from launch.events import matches_action, Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from launch_ros.substitutions import FindPackageShare
from lifecycle_msgs.msg import Transition

from wpfcbf_ros.params.fleet_description import load_fleet_description, write_parameter_file
from wpfcbf_ros.runs.launch_plan import CONTROLLERS, described, fleet_nodes, pose_source_settings
from wpfcbf_ros.params.yaml_file import load_parameter_file


def _flag(context: LaunchContext, name: str) -> bool:
    return LaunchConfiguration(name).perform(context).lower() == 'true'


def launch_fleet(context: LaunchContext):
    """Create the nodes for the robots the fleet description, or the parameter file, lists."""
    params_file = LaunchConfiguration('params_file').perform(context)
    number = LaunchConfiguration('num_robots').perform(context)
    count = int(number) if number else None
    shutdown = _flag(context, 'shutdown_on_converged')
    fleet = LaunchConfiguration('fleet').perform(context)
    description = load_fleet_description(fleet) if fleet else None
    if description is not None and count is not None:
        description = description.first(count)
    plan = fleet_nodes(described(load_parameter_file(params_file), description), params_file,
                       count, shutdown, _flag(context, 'use_sim_time'),
                       LaunchConfiguration('controllers').perform(context),
                       _flag(context, 'sim'), _flag(context, 'managed'))
    settings = pose_source_settings(plan, LaunchConfiguration('pose_source').perform(context))
    files = [params_file]
    remappings = []
    folder = tempfile.mkdtemp(prefix='wpfcbf_fleet_') \
        if description is not None or settings else ''
    if description is not None:
        files.append(str(write_parameter_file(description.parameter_blocks(),
                                              f'{folder}/fleet.params.yaml',
                                              [f'the fleet description {fleet}'])))
        remappings = description.remappings()
    if settings:
        files.append(str(write_parameter_file(settings, f'{folder}/launch.params.yaml',
                                              ['what the launch line sets'])))
    # Every node with its namespace ('/' at the root), so that launch_ros writes its values
    # under the node's own name: with no namespace it would write them under /**, before the
    # file's node-named blocks in rcl's order, and they would lose to those.
    nodes = {spec.fqn: (LifecycleNode if spec.managed else Node)(
                 package='wpfcbf_ros', executable=spec.executable, name=spec.name,
                 namespace=f'/{spec.namespace}', output='screen',
                 parameters=[*files, spec.launch_values()], remappings=remappings)
             for spec in plan}
    actions = list(nodes.values())
    actions += [action for spec in plan if spec.managed for action in bring_up(nodes[spec.fqn])]
    if shutdown:
        actions.append(RegisterEventHandler(OnProcessExit(
            target_action=nodes['/supervisor'], on_exit=[EmitEvent(event=Shutdown(
                reason='every robot converged'))])))
    return actions


def bring_up(node: LifecycleNode) -> list:
    """Return what configures ``node`` (once its services answer), then activates it."""
    def change(transition: int) -> EmitEvent:
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(node),
                                           transition_id=transition))
    return [RegisterEventHandler(OnStateTransition(
                target_lifecycle_node=node, start_state='configuring', goal_state='inactive',
                entities=[change(Transition.TRANSITION_ACTIVATE)])),
            change(Transition.TRANSITION_CONFIGURE)]


def generate_launch_description() -> LaunchDescription:
    """Return the case study launch description."""
    default_params = PathJoinSubstitution([FindPackageShare('wpfcbf_ros'), 'config',
                                           'case_study.yaml'])
    return LaunchDescription([
        DeclareLaunchArgument('params_file', default_value=default_params,
                              description='ROS 2 parameter file of the fleet'),
        DeclareLaunchArgument('fleet', default_value='',
                              description='fleet description file (robots, initial poses, '
                                          'per-robot overrides and topics); empty: the '
                                          'parameter file\'s robots'),
        DeclareLaunchArgument('num_robots', default_value='',
                              description='how many of the fleet\'s robots to start (empty: '
                                          'all)'),
        DeclareLaunchArgument('sim', default_value='true', choices=['true', 'false'],
                              description='start the simulator; false: real robots, no /clock'),
        DeclareLaunchArgument('shutdown_on_converged', default_value='false',
                              description='end the launch once every robot converged'),
        DeclareLaunchArgument('use_sim_time', default_value=LaunchConfiguration('sim'),
                              description='controllers and supervisor follow /clock (default: '
                                          'as sim)'),
        DeclareLaunchArgument('controllers', default_value='per_robot',
                              choices=list(CONTROLLERS),
                              description='a controller process per robot, or one process '
                                          'for the fleet (fleet_controller)'),
        DeclareLaunchArgument('managed', default_value='false',
                              description='run every node as a lifecycle node, brought up '
                                          'through configure and activate'),
        DeclareLaunchArgument('pose_source', default_value='',
                              description='every controller\'s and the supervisor\'s '
                                          'pose_source: odometry, or '
                                          'fleet_poses (every pose in one /fleet/poses message, '
                                          'which the simulator publishes); empty: as the '
                                          'parameter file says'),
        OpaqueFunction(function=launch_fleet),
    ])
