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

"""The safety filter and ``~/enable`` under real rclpy: a nominal publisher, a SetBool client."""

from ros_support import added, require_rclpy, spin_until

rclpy = require_rclpy()

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from std_srvs.srv import SetBool  # noqa: E402

from wpfcbf_ros.ros.controller_node import ControllerNode  # noqa: E402
from wpfcbf_ros.ros.fleet_controller_node import FleetControllerNode  # noqa: E402
from wpfcbf_ros.ros.goal_planner_node import GoalPlannerNode  # noqa: E402


class _Robot:
    """
    A helper node: robot_1's odometry, its cmd_vel and status heard.

    It publishes ``nominal`` on cmd_vel_nominal too, unless that is None.
    """

    def __init__(self, executor, nominal=(0.1, 0.2)):
        self.node = added(executor, rclpy.create_node('helper'))
        self.odom = self.node.create_publisher(Odometry, '/robot_1/odom', 10)
        self.nominal = None if nominal is None else \
            self.node.create_publisher(Twist, '/robot_1/cmd_vel_nominal', 10)
        self.commands = []
        self.statuses = []
        self.node.create_subscription(Twist, '/robot_1/cmd_vel', self.commands.append, 10)
        self.node.create_subscription(DiagnosticStatus, '/robot_1/fcbf_status',
                                      self.statuses.append, 10)
        self.node.create_timer(0.03, self.publish)
        self.twist = Twist()
        self.twist.linear.x, self.twist.angular.z = nominal or (0.0, 0.0)

    def publish(self):
        msg = Odometry()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        msg.pose.pose.orientation.w = 1.0
        self.odom.publish(msg)
        if self.nominal is not None:
            self.nominal.publish(self.twist)

    def status(self):
        return dict((kv.key, kv.value) for kv in self.statuses[-1].values) \
            if self.statuses else {}


def _call(executor, client, data):
    future = client.call_async(SetBool.Request(data=data))
    assert spin_until(executor, future.done)
    return future.result()


def test_filter_mode_enable_service_and_commands_under_rclpy(executor):
    added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('mode', value='filter')]))
    robot = _Robot(executor)
    assert spin_until(executor, lambda: robot.status().get('qp_status') == 'optimal')
    last = robot.commands[-1]
    assert (last.linear.x, last.angular.z) == (0.1, 0.2)          # nothing near: unchanged
    status = robot.status()
    assert status['mode'] == 'filter' and float(status['correction']) == 0.0
    client = robot.node.create_client(SetBool, '/robot_1/controller/enable')
    assert client.wait_for_service(timeout_sec=5.0)
    response = _call(executor, client, False)
    assert response.success and response.message == 'disabled'
    robot.commands.clear()
    assert spin_until(executor, lambda: len(robot.commands) > 10)
    assert all((m.linear.x, m.angular.z) == (0.0, 0.0) for m in robot.commands)
    assert robot.status()['enabled'] == 'false' and robot.status()['qp_status'] == 'stopped'
    assert _call(executor, client, True).message == 'enabled'
    assert spin_until(executor, lambda: robot.status()['enabled'] == 'true')
    assert spin_until(executor, lambda: robot.commands[-1].linear.x == 0.1)
    assert robot.status()['qp_status'] == 'optimal'


def test_every_robot_node_of_the_fleet_controller_has_its_enable(executor):
    fleet = added(executor, FleetControllerNode(parameter_overrides=[
        Parameter('robots', value=['robot_1', 'robot_2'])]))
    helper = added(executor, rclpy.create_node('helper'))
    clients = {r: helper.create_client(SetBool, f'/{r}/controller/enable')
               for r in ('robot_1', 'robot_2')}
    assert all(c.wait_for_service(timeout_sec=5.0) for c in clients.values())
    assert _call(executor, clients['robot_2'], False).message == 'disabled'
    assert not fleet.logic.members['robot_2'].enabled and fleet.logic.members['robot_1'].enabled


def test_the_goal_planner_feeds_the_filter_under_rclpy(executor):
    added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('mode', value='filter')]))
    planner = added(executor, GoalPlannerNode(namespace='robot_1', parameter_overrides=[
        Parameter('goal', value=[0.0, 0.5])]))
    robot = _Robot(executor, nominal=None)
    heard = []
    robot.node.create_subscription(Twist, '/robot_1/cmd_vel_nominal', heard.append, 10)
    assert spin_until(executor, lambda: heard and robot.commands and
                      robot.commands[-1].angular.z > 0.0)
    assert heard[-1].angular.z == 2.0 and heard[-1].linear.x < 1e-12   # turn to the goal first
    assert (robot.commands[-1].linear.x, robot.commands[-1].angular.z) == \
        (heard[-1].linear.x, heard[-1].angular.z)
    assert planner.logic.pose == (0.0, 0.0, 0.0)


def test_a_nominal_publisher_of_the_other_twist_type_is_reported(executor):
    node = added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('mode', value='filter'), Parameter('cmd_vel_stamped', value=True)]))
    # a Twist teleop, in a context (a DDS participant) of its own, as in another process
    context = rclpy.Context()
    rclpy.init(context=context)
    try:
        teleop = rclpy.create_node('teleop', context=context)
        teleop.create_publisher(Twist, '/robot_1/cmd_vel_nominal', 10)
        nominal = node.type_checks[-1]
        assert nominal.topic == '/robot_1/cmd_vel_nominal' and nominal.side == 'publishers'
        assert spin_until(executor, lambda: (node.check_types(), nominal.reported)[1])
        assert nominal.reported == {'geometry_msgs/msg/Twist'}
        teleop.destroy_node()
    finally:
        rclpy.shutdown(context=context)
