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
``ros2 run wpfcbf_ros controller``: one robot's FCBF controller, a thin shell over ControllerLogic.

Subscribes to its own ``odom`` and to each neighbour's ``/<name>/odom`` (sensor-data QoS), solves
the QP at ``rate_hz`` and publishes ``cmd_vel`` (Twist, or TwistStamped when ``cmd_vel_stamped``)
and ``fcbf_status`` (diagnostic_msgs/DiagnosticStatus). Stale own odometry gives a zero command.
With ``deadlock.admission: supervisor`` it also takes ``admission`` (DiagnosticStatus) from the
supervisor and holds outside G until admitted.
Under ``use_sim_time`` the control timer runs on ``/clock``; until the clock starts, the node
publishes a zero command and a ``stopped`` status (``waiting for /clock``) once a second, and
leaves odometry unused (its clock cannot judge a stamp yet).
"""

from typing import Any, Dict, List, Sequence

from rcl_interfaces.msg import ParameterEvent  # type: ignore[import-untyped]
from rclpy.exceptions import ParameterException
from rclpy.parameter import Parameter

from wpfcbf_ros.nodes.controller import ControllerLogic
from wpfcbf_ros.nodes.topics import (cmd_vel_nominal_topic, cmd_vel_topic, parameter_topic,
                                     route)
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.ros.shell import EndpointTypeCheck, LogicNode, run, steady_timer

__all__ = ['ControllerNode', 'main']


class ControllerNode(LogicNode):
    """
    The controller node.

    ``ros_args`` is the command line, whose parameter files are checked for unknown keys;
    ``kwargs`` go to ``rclpy.node.Node`` (e.g. ``parameter_overrides``).
    """

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__('controller', CONTROLLER, self._make_logic, ros_args=ros_args, **kwargs)
        self.add_post_set_parameters_callback(self.post_set_parameters_callback)
        robot = self.logic.robot
        params = self.logic.params
        self.wire(inlets={parameter_topic(robot): self.parameter_request_callback})
        twist = 'geometry_msgs/msg/TwistStamped' if self.stamped else 'geometry_msgs/msg/Twist'
        self.type_checks = [EndpointTypeCheck(
            self, self.endpoints[cmd_vel_topic(robot)].topic_name, twist, 'subscriptions',
            'set cmd_vel_stamped the same on the controller and the robot or simulator')]
        if self.logic.view.mode == 'filter':   # its subscription may come later (managed)
            nominal = self.resolve_topic_name(self.ros_name(route(cmd_vel_nominal_topic(robot))))
            self.type_checks.append(EndpointTypeCheck(
                self, nominal, twist, 'publishers',
                'the nominal command takes the type of cmd_vel: set cmd_vel_stamped to match '
                'the planner or teleop'))
        self.check_timer = steady_timer(self, 1.0, self.check_types)
        self.get_logger().info(
            f'FCBF controller for {robot}: {len(params["neighbours"])} neighbours, '
            f'{params["rate_hz"]:g} Hz, stage {params["stage"]}'
            f'{", poses from /fleet/poses" if params["pose_source"] == "fleet_poses" else ""}'
            f'{", on /clock" if params["use_sim_time"] else ""}')

    def _make_logic(self, values: Dict[str, Any]) -> ControllerLogic:
        if not values['robot_name']:     # read-only and empty: the namespace names the robot
            values['robot_name'] = self.get_namespace().strip('/').split('/')[-1]
        return ControllerLogic(values, strict=True)

    def post_set_parameters_callback(self, parameters: List[Parameter]) -> None:
        """Restart the timer when ``rate_hz`` changed; log stage switches."""
        names = {p.name for p in parameters}
        if 'rate_hz' in names:
            self.restart_timers()
        if 'stage' in names:
            p = self.logic.params
            self.get_logger().info(f'stage {p["stage"]}: mu1 = {p["barrier.mu1"]:g}, '
                                   f'mu2 = {p["barrier.mu2"]:g}')

    def parameter_request_callback(self, msg: ParameterEvent) -> None:
        """
        Set parameters sent on ``~/parameter_requests`` (what a supervisor over raw DDS sends).

        The logic screens it: a request whose ``node`` is not this node, or that carries
        anything but Algorithm 1's parameters, is refused. The parameters then go through
        ``set_parameters_atomically``: the validation and the parameter events are those of a
        service call, and either every parameter is set or none. Refusals are counted.
        """
        wanted = (*msg.new_parameters, *msg.changed_parameters)
        screened = self.logic.screen_request(msg.node, [p.name for p in wanted],
                                             self.get_fully_qualified_name())
        if not screened.successful:
            self.logic.refuse_request(f'refused a parameter request: {screened.reason}')
            return
        try:
            result = self.set_parameters_atomically([Parameter.from_parameter_msg(p)
                                                     for p in wanted])
        except (ParameterException, ValueError, TypeError) as exc:
            self.logic.refuse_request(f'rejected parameter request: {exc}')
            return
        if not result.successful:
            self.logic.refuse_request(f'rejected parameter request: {result.reason}')


def main(args=None) -> None:
    """Run the controller node until SIGINT, SIGTERM or shutdown."""
    run(ControllerNode, args, name='controller')


if __name__ == '__main__':
    main()
