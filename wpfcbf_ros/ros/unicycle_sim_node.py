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

Integrates every robot's ``/<robot>/cmd_vel`` every ``dt / real_time_factor`` seconds of the
steady clock, publishes each ``/<robot>/odom`` stamped with simulated time, the simulated time on
``/clock`` (rosgraph_msgs/Clock) for nodes with ``use_sim_time``, the TF
``odom -> <robot>/base_link`` where tf2_ros is installed, and collisions, wall violations and
command timeouts on ``/fleet/events`` (diagnostic_msgs/DiagnosticStatus) and in the log.
A nav_msgs/Odometry on ``/unicycle_sim/set_pose`` (child frame ``<robot>/base_link``) puts that
robot at its pose, at rest, if it is valid (see SimulatorLogic); the reset is announced on
``/fleet/events``.
"""

from typing import Any, List, Sequence

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Twist, TwistStamped
from nav_msgs.msg import Odometry as OdometryMsg
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg

from wpfcbf_ros.nodes.logic import Publication, SimulatorLogic
from wpfcbf_ros.nodes.messages import Clock, FleetEvents, Odometry
from wpfcbf_ros.nodes.status_codec import ERROR, events_diagnostic
from wpfcbf_ros.nodes.topics import (CLOCK_TOPIC, cmd_vel_topic, EVENTS_TOPIC, odom_topic,
                                     RESET_TOPIC)
from wpfcbf_ros.params.schema import SIMULATOR
from wpfcbf_ros.ros.conversions import (diagnostic, odometry_msg, pose_reset_from_msg,
                                        stamp_msg, transform_msg, velocity_from_msg)
from wpfcbf_ros.ros.parameters import validation_callback
from wpfcbf_ros.ros.shell import (build_logic, EndpointTypeCheck, fixed_parameters, run,
                                  steady_timer)

try:
    from tf2_ros import TransformBroadcaster
except ImportError:       # tf2_ros has no PyPI wheel: without it, no /tf
    TransformBroadcaster = None

__all__ = ['UnicycleSimNode', 'main']


class UnicycleSimNode(Node):
    """The simulator node; ``ros_args`` as for the controller, ``kwargs`` go to ``Node``."""

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__('unicycle_sim', **kwargs)
        self.logic = build_logic(self, SIMULATOR, SimulatorLogic, ros_args)
        self.logic.log = self.get_logger().warning
        self.add_on_set_parameters_callback(validation_callback(fixed_parameters('simulator')))
        params = self.logic.params
        names = self.logic.fleet.names
        self.odom_publishers = {n: self.create_publisher(OdometryMsg, odom_topic(n), 10)
                                for n in names}
        self.events_publisher = self.create_publisher(DiagnosticStatus, EVENTS_TOPIC, 10)
        self.clock_publisher = self.create_publisher(ClockMsg, CLOCK_TOPIC, 10)
        if TransformBroadcaster is None:
            self.tf_broadcaster = None
            self.get_logger().info('tf2_ros is not installed: no /tf is published (the '
                                   'odometry carries the same poses)')
        else:
            self.tf_broadcaster = TransformBroadcaster(self)
        twist_type = TwistStamped if params['cmd_vel_stamped'] else Twist
        handlers = self.logic.subscriptions()
        self.cmd_subscriptions = [
            self.create_subscription(twist_type, cmd_vel_topic(n),
                                     self._command(handlers[cmd_vel_topic(n)]), 10)
            for n in names]
        self.reset_subscription = self.create_subscription(
            OdometryMsg, RESET_TOPIC, self.set_pose_callback, 10)
        self.type_checks = [
            EndpointTypeCheck(self, cmd_vel_topic(n), f'geometry_msgs/msg/{twist_type.__name__}',
                              'publishers', 'set cmd_vel_stamped the same on the simulator and '
                                            'the controllers')
            for n in names]
        self.check_timer = steady_timer(self, 1.0, self.check_callback)
        self.timer = steady_timer(self, params['dt'] / params['real_time_factor'],
                                  self.timer_callback)
        self.publish(self.logic.start())
        self.get_logger().info(f'simulating {len(names)} robots, dt = {params["dt"]:g} s, '
                               f'real-time factor {params["real_time_factor"]:g}')

    def _command(self, handler):
        def callback(msg) -> None:
            handler(velocity_from_msg(msg, 0.0), 0.0)
        return callback

    def set_pose_callback(self, msg: OdometryMsg) -> None:
        """Hand a pose reset to the logic; publish the reset it announces."""
        reset = self.logic.subscriptions()[RESET_TOPIC]
        self.publish(reset(pose_reset_from_msg(msg), self.logic.fleet.time))

    def check_callback(self) -> None:
        """Look for command publishers of another message type."""
        for check in self.type_checks:
            check()

    def timer_callback(self) -> None:
        """Integrate one step; publish odometry, TF, any rule violation, and the time."""
        self.publish(self.logic.timer_callback(self.logic.fleet.time))

    def publish(self, publications: List[Publication]) -> None:
        """Send the logic's publications as ROS messages, stamped with simulated time."""
        transforms = []
        for topic, message in publications:
            if isinstance(message, Odometry):
                robot = topic.strip('/').split('/')[0]
                stamp = stamp_msg(message.stamp)
                self.odom_publishers[robot].publish(odometry_msg(message, robot, stamp))
                transforms.append(transform_msg(message, robot, stamp))
            elif isinstance(message, FleetEvents):
                self.report(message)
            elif isinstance(message, Clock):
                self.clock_publisher.publish(ClockMsg(clock=stamp_msg(message.stamp)))
        if transforms and self.tf_broadcaster is not None:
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
    """Run the simulator node until SIGINT, SIGTERM or shutdown."""
    run(UnicycleSimNode, args, name='unicycle_sim')


if __name__ == '__main__':
    main()
