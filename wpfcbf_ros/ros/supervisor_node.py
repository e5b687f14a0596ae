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
``ros2 run wpfcbf_ros supervisor``: Algorithm 1 over the fleet, a shell over SupervisorLogic.

Reads every ``/<robot>/fcbf_status``, and ``/fleet/events`` for the robots the simulator reset
(Algorithm 1 restarts for them); a stage switch is sent to ``/<robot>/controller``
through ``AsyncParameterClient.set_parameters_atomically`` (``stage``, ``barrier.mu1``,
``barrier.mu2`` all together or not at all), retried until the controller answers. With
``switch_transport: topic`` it is published on
``/<robot>/controller/parameter_requests`` instead, as controllers over raw DDS take it, and
resent while the controller reports another stage. Publishes ``/fleet/status`` at ``rate_hz``
and, from every ``/<robot>/odom`` (sensor-data QoS), ``/fleet/markers``
(visualization_msgs/MarkerArray) at ``markers_hz`` unless it is 0. With
``deadlock.admission: supervisor`` it also publishes each robot's admission on
``/<robot>/admission`` (diagnostic_msgs/DiagnosticStatus) at ``rate_hz``.
With ``shutdown_on_converged`` the node exits (code 0) once every robot has converged.
"""

from typing import Any, Dict, List, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import ParameterEvent
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import qos_profile_sensor_data
from rclpy.task import Future
from visualization_msgs.msg import MarkerArray

from wpfcbf_ros.nodes.logic import Publication, SupervisorLogic
from wpfcbf_ros.nodes.messages import Admission, FleetStatus, ParameterChange
from wpfcbf_ros.nodes.status_codec import (admission_diagnostic, events_from_pairs,
                                           fleet_status_diagnostic, status_from_pairs)
from wpfcbf_ros.nodes.topics import (admission_topic, controller_fqn, EVENTS_TOPIC,
                                     FLEET_STATUS_TOPIC, MARKERS_TOPIC, odom_topic,
                                     parameter_topic, status_topic)
from wpfcbf_ros.params.schema import SUPERVISOR
from wpfcbf_ros.ros.conversions import diagnostic, marker_array_msg, odometry_from_msg
from wpfcbf_ros.ros.parameters import validation_callback
from wpfcbf_ros.ros.shell import build_logic, fixed_parameters, node_seconds, run

__all__ = ['SupervisorNode', 'main']


class SupervisorNode(Node):
    """The supervisor node; ``ros_args`` as for the controller, ``kwargs`` go to ``Node``."""

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__('supervisor', **kwargs)
        self.logic = build_logic(self, SUPERVISOR,
                                 lambda values: SupervisorLogic(values, strict=True), ros_args)
        self.logic.log = self.get_logger().warning
        self.add_on_set_parameters_callback(validation_callback(fixed_parameters('supervisor')))
        params = self.logic.params
        self.by_topic = params['switch_transport'] == 'topic'
        self.clients_by_robot = {} if self.by_topic else {
            r: AsyncParameterClient(self, controller_fqn(r)) for r in params['robots']}
        self.request_publishers = {
            r: self.create_publisher(ParameterEvent, parameter_topic(r), 10)
            for r in params['robots']} if self.by_topic else {}
        self.pending: Dict[str, ParameterChange] = {}
        self.in_flight: Dict[str, Future] = {}
        self.finished = False
        self.status_publisher = self.create_publisher(DiagnosticStatus, FLEET_STATUS_TOPIC, 10)
        self.status_subscriptions = [
            self.create_subscription(DiagnosticStatus, status_topic(r), self.status_callback, 10)
            for r in params['robots']]
        self.events_subscription = self.create_subscription(DiagnosticStatus, EVENTS_TOPIC,
                                                            self.events_callback, 10)
        self.admission_publishers = {
            r: self.create_publisher(DiagnosticStatus, admission_topic(r), 10)
            for r in params['robots']} if self.logic.admission is not None else {}
        self.markers_publisher = self.odom_subscriptions = self.markers_timer = None
        if self.logic.markers_on:
            self.markers_publisher = self.create_publisher(MarkerArray, MARKERS_TOPIC, 10)
        if self.logic.markers_on or self.logic.admission is not None:
            handlers = self.logic.subscriptions()
            self.odom_subscriptions = [
                self.create_subscription(Odometry, odom_topic(r),
                                         self._odom_callback(handlers[odom_topic(r)]),
                                         qos_profile_sensor_data)
                for r in params['robots']]
        self.timer = self.create_timer(1.0 / params['rate_hz'], self.timer_callback)
        self.logic.log = self.get_logger().info
        if self.logic.capacity_warning:
            self.get_logger().warning(self.logic.capacity_warning)
        if self.logic.markers_on:
            self.markers_timer = self.create_timer(1.0 / params['markers_hz'],
                                                   self.markers_callback)
        self.get_logger().info(
            f'Algorithm 1 over {len(params["robots"])} robots: mu_large = '
            f'{params["mu_large"]:g}, mu_safe = {self.logic.algorithm.mu_safe:.3g}')

    def now(self) -> float:
        """Return the node clock in seconds."""
        return node_seconds(self)

    def _odom_callback(self, handler):
        def callback(msg: Odometry) -> None:
            handler(odometry_from_msg(msg), self.now())
        return callback

    def markers_callback(self) -> None:
        """Publish the fleet's markers, stamped with the node clock."""
        stamp = self.get_clock().now().to_msg()
        for _, markers in self.logic.markers_callback(self.now()):
            self.markers_publisher.publish(marker_array_msg(markers, stamp))

    def status_callback(self, msg: DiagnosticStatus) -> None:
        """Feed a controller's status to Algorithm 1; queue the switch it causes."""
        try:
            status = status_from_pairs([(kv.key, kv.value) for kv in msg.values], self.now())
        except ValueError as exc:
            self.get_logger().warning(f'ignored a status from {msg.name}: {exc}',
                                      throttle_duration_sec=5.0)
            return
        self.dispatch(self.logic.status_callback(status, self.now()))

    def events_callback(self, msg: DiagnosticStatus) -> None:
        """Restart Algorithm 1 for the robots the simulator reset; queue their switches."""
        try:
            events = events_from_pairs([(kv.key, kv.value) for kv in msg.values], self.now())
        except ValueError as exc:
            self.get_logger().warning(f'ignored fleet events: {exc}', throttle_duration_sec=5.0)
            return
        self.dispatch(self.logic.events_callback(events, self.now()))

    def dispatch(self, switches: List[Publication]) -> None:
        """Send the logic's stage switches, on the request topic or the parameter services."""
        for topic, change in switches:
            robot = topic.strip('/').split('/')[0]
            self.get_logger().info(f'{robot}: switch to {dict(change.values)["stage"]}')
            if self.by_topic:
                self.request_publishers[robot].publish(ParameterEvent(
                    stamp=self.get_clock().now().to_msg(), node=change.node,
                    changed_parameters=[Parameter(name, value=value).to_parameter_msg()
                                        for name, value in change.values]))
            else:
                self.pending[robot] = change
        self.send_pending()

    def send_pending(self) -> None:
        """Send each pending switch whose controller's parameter services are up."""
        for robot, change in list(self.pending.items()):
            client = self.clients_by_robot[robot]
            if robot in self.in_flight or not client.services_are_ready():
                continue
            parameters = [Parameter(name, value=value) for name, value in change.values]
            future = client.set_parameters_atomically(parameters)
            self.in_flight[robot] = future
            future.add_done_callback(lambda f, r=robot, c=change: self.switch_done(r, c, f))

    def switch_done(self, robot: str, change: ParameterChange, future: Future) -> None:
        """Clear an accepted switch; keep a failed call for a retry, log a rejection."""
        self.in_flight.pop(robot, None)
        response: Optional[Any] = future.result()
        if response is None:
            self.get_logger().warning(f'{robot}: set_parameters_atomically failed, retrying')
            return
        if not response.result.successful:
            self.get_logger().error(f'{robot}: controller rejected the switch: '
                                    f'{response.result.reason}')
        if self.pending.get(robot) is change:
            del self.pending[robot]

    def timer_callback(self) -> None:
        """Retry pending switches, publish the fleet status, and finish when asked to."""
        self.send_pending()
        for _, message in self.logic.timer_callback(self.now()):
            if isinstance(message, FleetStatus):
                self.status_publisher.publish(diagnostic(fleet_status_diagnostic(message)))
            elif isinstance(message, Admission):
                self.admission_publishers[message.robot].publish(
                    diagnostic(admission_diagnostic(message)))
        if self.logic.done and not self.pending and self.logic.params['shutdown_on_converged']:
            if not self.finished:
                self.get_logger().info('every robot converged: shutting down')
            self.finished = True


def main(args=None) -> None:
    """Run the supervisor until SIGINT, shutdown, or convergence with shutdown_on_converged."""
    run(SupervisorNode, args, finished=lambda node: node.finished, name='supervisor')


if __name__ == '__main__':
    main()
