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
``ros2 run wpfcbf_ros unicycle_sim``: the kinematic fleet simulator, a shell over SimulatorLogic.

Integrates every robot's ``/<robot>/cmd_vel`` every ``dt / real_time_factor`` wall seconds,
publishes each ``/<robot>/odom`` and the TF ``odom -> <robot>/base_link``, and reports collisions,
wall violations and command timeouts on ``/fleet/events`` (diagnostic_msgs/DiagnosticStatus)
and in the log.
"""

from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from tf2_ros import TransformBroadcaster

from wpfcbf_ros.nodes.logic import SimulatorLogic
from wpfcbf_ros.nodes.messages import FleetEvents, Odometry
from wpfcbf_ros.nodes.status_codec import ERROR, events_diagnostic
from wpfcbf_ros.nodes.topics import cmd_vel_topic, EVENTS_TOPIC, odom_topic
from wpfcbf_ros.params.schema import SIMULATOR
from wpfcbf_ros.ros.conversions import (diagnostic, odometry_msg, transform_msg,
                                        velocity_from_msg)
from wpfcbf_ros.ros.parameters import validation_callback
from wpfcbf_ros.ros.shell import build_logic, fixed_parameters, run

__all__ = ['UnicycleSimNode', 'main']


class UnicycleSimNode(Node):
    """The simulator node; ``kwargs`` go to ``rclpy.node.Node``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('unicycle_sim', **kwargs)
        self.logic = build_logic(self, SIMULATOR, SimulatorLogic)
        self.add_on_set_parameters_callback(validation_callback(fixed_parameters('simulator')))
        params = self.logic.params
        names = self.logic.fleet.names
        self.odom_publishers = {n: self.create_publisher(OdometryMsg, odom_topic(n), 10)
                                for n in names}
        self.events_publisher = self.create_publisher(DiagnosticStatus, EVENTS_TOPIC, 10)
        self.tf_broadcaster = TransformBroadcaster(self)
        twist_type = TwistStamped if params['cmd_vel_stamped'] else Twist
        handlers = self.logic.subscriptions()
        self.cmd_subscriptions = [
            self.create_subscription(twist_type, cmd_vel_topic(n),
                                     self._command(handlers[cmd_vel_topic(n)]), 10)
            for n in names]
        self.timer = self.create_timer(params['dt'] / params['real_time_factor'],
                                       self.timer_callback)
        self.publish(self.logic.odometry(0.0))
        self.get_logger().info(f'simulating {len(names)} robots, dt = {params["dt"]:g} s')

    def _command(self, handler):
        def callback(msg) -> None:
            handler(velocity_from_msg(msg, 0.0), 0.0)
        return callback

    def timer_callback(self) -> None:
        """Integrate one step; publish odometry, TF and any rule violation."""
        self.publish(self.logic.timer_callback(self.logic.fleet.time))

    def publish(self, publications) -> None:
        """Send the logic's publications as ROS messages."""
        stamp = self.get_clock().now().to_msg()
        transforms = []
        for topic, message in publications:
            if isinstance(message, Odometry):
                robot = topic.strip('/').split('/')[0]
                self.odom_publishers[robot].publish(odometry_msg(message, robot, stamp))
                transforms.append(transform_msg(message, robot, stamp))
            elif isinstance(message, FleetEvents):
                self.report(message)
        if transforms:
            self.tf_broadcaster.sendTransform(transforms)

    def report(self, events: FleetEvents) -> None:
        """Log and publish collisions, wall violations and command timeouts."""
        d = events_diagnostic(events)
        if d.level == ERROR:
            self.get_logger().error(d.message)
        else:
            self.get_logger().warning(d.message, throttle_duration_sec=1.0)
        self.events_publisher.publish(diagnostic(d))


def main(args=None) -> None:
    """Run the simulator node until SIGINT or shutdown."""
    run(UnicycleSimNode, args)


if __name__ == '__main__':
    main()
