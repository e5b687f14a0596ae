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

"""The rclpy shell takes poses, commands and statuses raw, reads their bytes, counts bad ones."""

from ros_support import added, require_rclpy, spin_until

rclpy = require_rclpy()
from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402

from wpfcbf_ros.nodes import topics  # noqa: E402
from wpfcbf_ros.nodes.messages import ControllerStatus  # noqa: E402
from wpfcbf_ros.nodes.topics import DIAGNOSTIC_TYPE, route  # noqa: E402
from wpfcbf_ros.ros.controller_node import ControllerNode  # noqa: E402
from wpfcbf_ros.ros.supervisor_node import SupervisorNode  # noqa: E402
from wpfcbf_ros.ros.unicycle_sim_node import UnicycleSimNode  # noqa: E402

NEIGHBOUR = '/robot_2/odom'


def _controller(executor):
    return added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('neighbours', value=['robot_2'])]))


def test_pose_command_and_status_subscriptions_are_raw_and_the_others_are_not(executor):
    controller = _controller(executor)
    supervisor = added(executor, SupervisorNode(parameter_overrides=[
        Parameter('robots', value=['robot_1', 'robot_2'])]))
    simulator = added(executor, UnicycleSimNode(parameter_overrides=[
        Parameter('robots', value=['robot_1']),
        Parameter('initial_poses', value=[0.5, 0.3, 0.0])]))
    for node in (controller, supervisor, simulator):
        raw = {topic: sub.raw for topic, sub in node.endpoints.items()
               if hasattr(sub, 'raw')}
        assert all(flag == (topic.endswith(('/odom', '/cmd_vel'))
                            or route(topic).ros_type() == DIAGNOSTIC_TYPE)
                   for topic, flag in raw.items()), raw
    assert supervisor.endpoints['/robot_2/fcbf_status'].raw
    assert simulator.endpoints['/robot_1/cmd_vel'].raw
    assert not controller.endpoints['/robot_1/controller/parameter_requests'].raw
    assert {'/robot_1/odom', NEIGHBOUR} <= set(controller.endpoints)


def test_a_neighbour_pose_is_read_from_the_bytes(executor):
    controller = _controller(executor)
    helper = added(executor, rclpy.create_node('helper'))
    odom = helper.create_publisher(Odometry, NEIGHBOUR, 10)
    msg = Odometry()
    msg.header.stamp.sec = 3
    msg.child_frame_id = 'robot_2/base_link'
    msg.pose.pose.position.x, msg.pose.pose.position.y = 0.7, -0.4
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = 0.6, 0.8

    def heard():
        odom.publish(msg)
        return 'robot_2' in controller.logic._poses
    assert spin_until(executor, heard)
    x, y, phi = controller.logic._poses['robot_2']
    assert (x, y) == (0.7, -0.4) and abs(phi - 2 * 0.6435011087932844) < 1e-12
    assert not controller.decode_errors and not controller.logic.rejected


def test_bytes_that_are_no_odometry_are_dropped_and_counted_in_the_status(executor):
    controller = _controller(executor)
    helper = added(executor, rclpy.create_node('helper'))
    odom = helper.create_publisher(Odometry, NEIGHBOUR, 10)
    statuses = []
    helper.create_subscription(DiagnosticStatus, '/robot_1/fcbf_status', statuses.append, 10)
    good = serialize_message(Odometry())
    garbage = [good[:40], b'\x00\x07' + good[2:], b'']

    def counted():
        for data in garbage:
            odom.publish(data)          # rclpy publishes bytes as they are (serialized)
        return controller.decode_errors[NEIGHBOUR] >= 3
    assert spin_until(executor, counted)
    assert 'robot_2' not in controller.logic._poses
    rejected = controller.logic.rejected[f'undecodable message on {NEIGHBOUR}']
    assert rejected == controller.decode_errors[NEIGHBOUR]
    assert spin_until(executor, lambda: statuses and int(dict(
        (kv.key, kv.value) for kv in statuses[-1].values)['rejected_inputs']) >= rejected)


def test_the_supervisor_reads_a_status_from_its_bytes_and_drops_bytes_that_are_none(executor):
    supervisor = added(executor, SupervisorNode(parameter_overrides=[
        Parameter('robots', value=['robot_1', 'robot_2'])]))
    helper = added(executor, rclpy.create_node('helper'))
    topic = '/robot_2/fcbf_status'
    status = helper.create_publisher(DiagnosticStatus, topic, 10)
    good = ControllerStatus(1.0, 'robot_2', 'nominal', -0.25, 3.5, 'optimal', 0.0, 1e-4, 0.3,
                            deadlock='stalled')
    garbage = [topics.STATUS.encode_cdr(good, 'robot_2')[:30], b'\x00\x07']

    def heard():
        for data in (*garbage, topics.STATUS.encode_cdr(good, 'robot_2')):
            status.publish(data)
        return supervisor.logic.deadlocks.get('robot_2') == 'stalled' and \
            supervisor.decode_errors[topic] >= 2
    assert spin_until(executor, heard)
    assert supervisor.logic.upsilons['robot_2'] == -0.25
    assert supervisor.logic.rejected[f'undecodable message on {topic}'] == \
        supervisor.decode_errors[topic]
