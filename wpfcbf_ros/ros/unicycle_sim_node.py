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

from wpfcbf_ros.nodes.logic import Publication
from wpfcbf_ros.nodes.messages import FleetEvents, Odometry
from wpfcbf_ros.nodes.simulator import SimulatorLogic
from wpfcbf_ros.nodes.status_codec import ERROR, events_diagnostic
from wpfcbf_ros.nodes.topics import cmd_vel_topic, EVENTS_TOPIC, odom_topic
from wpfcbf_ros.params.schema import SIMULATOR
from wpfcbf_ros.ros.conversions import transform_msg
from wpfcbf_ros.ros.shell import EndpointTypeCheck, LogicNode, run, steady_timer

try:
    from tf2_ros import TransformBroadcaster  # type: ignore[import-not-found]
except ImportError:       # tf2_ros has no PyPI wheel: without it, no /tf
    TransformBroadcaster = None

__all__ = ['UnicycleSimNode', 'main']


class UnicycleSimNode(LogicNode):
    """The simulator node; ``ros_args`` as for the controller, ``kwargs`` go to ``Node``."""

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__('unicycle_sim', SIMULATOR, SimulatorLogic, ros_args=ros_args, **kwargs)
        params = self.logic.params
        names = self.logic.fleet.names
        #: Each odometry topic's robot, for its transform.
        self.robots = {odom_topic(n): n for n in names}
        if TransformBroadcaster is None:
            self.tf_broadcaster = None
            self.get_logger().info('tf2_ros is not installed: no /tf is published (the '
                                   'odometry carries the same poses)')
        else:
            self.tf_broadcaster = TransformBroadcaster(self)
        self.events_publisher = self.publisher(EVENTS_TOPIC)
        self.wire(outlets={EVENTS_TOPIC: self.report}, steady=True,
                  rate_scale=params['real_time_factor'])
        twist_type = 'geometry_msgs/msg/TwistStamped' if self.stamped \
            else 'geometry_msgs/msg/Twist'
        self.type_checks = [
            EndpointTypeCheck(self, cmd_vel_topic(n), twist_type, 'publishers',
                              'set cmd_vel_stamped the same on the simulator and the '
                              'controllers')
            for n in names]
        self.check_timer = steady_timer(self, 1.0, self.check_types)
        self.get_logger().info(f'simulating {len(names)} robots, dt = {params["dt"]:g} s, '
                               f'real-time factor {params["real_time_factor"]:g}')

    def now(self) -> float:
        """Return the simulated time: commands and resets are timed on the simulator's clock."""
        return self.logic.fleet.time

    def send(self, publications: List[Publication]) -> None:
        """Publish the logic's messages; broadcast the TF of the poses among them."""
        super().send(publications)
        if self.tf_broadcaster is not None:
            transforms = [transform_msg(message, self.robots[topic])
                          for topic, message in publications if isinstance(message, Odometry)]
            if transforms:
                self.tf_broadcaster.sendTransform(transforms)

    def report(self, events: FleetEvents) -> None:
        """Log and publish collisions, wall violations, command timeouts and resets."""
        d = events_diagnostic(events)
        if d.level == ERROR:
            self.get_logger().error(d.message)
        else:
            self.get_logger().warning(d.message, throttle_duration_sec=1.0)
        self.events_publisher(events)


def main(args=None) -> None:
    """Run the simulator node until SIGINT, SIGTERM or shutdown."""
    run(UnicycleSimNode, args, name='unicycle_sim')


if __name__ == '__main__':
    main()
