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

"""/diagnostics, QoS overrides and incompatible-QoS errors, with real rclpy."""

import itertools
import time

import pytest

from ros_support import added, require_rclpy, spin_until

rclpy = require_rclpy()

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from rcl_interfaces.msg import Log  # noqa: E402
from rclpy.duration import Duration  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402

from wpfcbf_ros.ros.controller_node import ControllerNode  # noqa: E402
from wpfcbf_ros.ros.fleet_controller_node import FleetControllerNode  # noqa: E402
from wpfcbf_ros.ros.shell import StartError  # noqa: E402
from wpfcbf_ros.ros.supervisor_node import SupervisorNode  # noqa: E402
from wpfcbf_ros.ros.unicycle_sim_node import UnicycleSimNode  # noqa: E402

CONTROL = '/robot_1/controller: control'
ODOM_RELIABILITY = 'qos_overrides./robot_1/odom.subscription.reliability'


def _level(status: DiagnosticStatus) -> int:
    return status.level[0]


class Diagnostics:
    """Every status heard on /diagnostics, by name, with when it arrived (steady clock)."""

    def __init__(self, helper):
        self.arrays = []
        self.by_name = {}
        helper.create_subscription(DiagnosticArray, '/diagnostics', self.callback, 50)

    def callback(self, msg: DiagnosticArray) -> None:
        self.arrays.append(msg)
        for status in msg.status:
            self.by_name.setdefault(status.name, []).append((time.monotonic(), status))

    def last(self, name: str):
        heard = self.by_name.get(name)
        return heard[-1][1] if heard else None


def _simulator():
    return UnicycleSimNode(parameter_overrides=[Parameter('robots', value=['robot_1']),
                                                Parameter('initial_poses', value=[0.5, 0.3, 1.0])])


def _ros_args(*rules):
    args = ['--ros-args']
    for rule in rules:
        args += ['-p', rule]
    return args


def test_every_node_reports_about_once_a_second_and_the_controller_errs_without_odometry(
        executor):
    sim = added(executor, _simulator())
    added(executor, ControllerNode(namespace='robot_1'))
    added(executor, SupervisorNode(parameter_overrides=[Parameter('robots', value=['robot_1'])]))
    heard = Diagnostics(added(executor, rclpy.create_node('helper')))
    names = {CONTROL, '/unicycle_sim: simulation', '/supervisor: algorithm 1'}

    def running():
        status = heard.last(CONTROL)
        return names <= set(heard.by_name) and status is not None and _level(status) != 2
    assert spin_until(executor, running, timeout=8.0)
    status = heard.last(CONTROL)
    values = {kv.key: kv.value for kv in status.values}
    assert status.hardware_id == 'robot_1' and values['qp_status'] != 'stopped'
    assert _level(heard.last('/supervisor: algorithm 1')) == 0      # its robot reports
    start = len(heard.by_name[CONTROL])
    spin_until(executor, lambda: False, timeout=3.0)
    times = [t for t, _ in heard.by_name[CONTROL][start - 1:]]
    gaps = [b - a for a, b in itertools.pairwise(times)]
    assert 2 <= len(gaps) <= 4 and all(0.5 < gap < 1.6 for gap in gaps)
    executor.remove_node(sim)                                # the odometry stops
    sim.destroy_node()

    def stale():
        status = heard.last(CONTROL)
        return _level(status) == 2 and 'own odometry stale' in status.message
    assert spin_until(executor, stale, timeout=4.0)
    assert {kv.key: kv.value for kv in heard.last(CONTROL).values}['qp_status'] == 'stopped'


def test_the_fleet_controller_reports_every_robot_in_one_array(executor):
    added(executor, FleetControllerNode(parameter_overrides=[
        Parameter('robots', value=['robot_1', 'robot_2'])]))
    heard = Diagnostics(added(executor, rclpy.create_node('helper')))
    assert spin_until(executor, lambda: len(heard.arrays) >= 2, timeout=5.0)
    for msg in heard.arrays:
        assert [s.name for s in msg.status] == [CONTROL, '/robot_2/controller: control']
        assert all(_level(s) == 2 and 'no odometry' in s.message for s in msg.status)


def test_a_qos_override_on_the_command_line_changes_the_profiles(executor):
    args = _ros_args(f'{ODOM_RELIABILITY}:=reliable',
                     'qos_overrides./robot_1/cmd_vel.publisher.reliability:=best_effort')
    added(executor, ControllerNode(namespace='robot_1', ros_args=args, cli_args=args))
    helper = added(executor, rclpy.create_node('helper'))

    def profiles():
        subs = [i for i in helper.get_subscriptions_info_by_topic('/robot_1/odom')
                if i.node_name == 'controller']
        pubs = [i for i in helper.get_publishers_info_by_topic('/robot_1/cmd_vel')
                if i.node_name == 'controller']
        return subs and pubs and (subs[0].qos_profile.reliability, pubs[0].qos_profile.reliability)
    assert spin_until(executor, profiles, timeout=5.0)
    assert profiles() == (ReliabilityPolicy.RELIABLE, ReliabilityPolicy.BEST_EFFORT)
    client = AsyncParameterClient(helper, '/robot_1/controller')      # what ros2 param list asks
    assert client.wait_for_services(timeout_sec=5.0)
    future = client.list_parameters(prefixes=['qos_overrides'])
    assert spin_until(executor, future.done)
    listed = set(future.result().result.names)
    assert {ODOM_RELIABILITY, 'qos_overrides./robot_1/odom.subscription.depth',
            'qos_overrides./robot_1/odom.subscription.history',
            'qos_overrides./robot_1/cmd_vel.publisher.reliability'} <= listed
    future = client.get_parameters([ODOM_RELIABILITY])
    assert spin_until(executor, future.done)
    assert future.result().values[0].string_value == 'reliable'


def test_without_override_odometry_is_read_best_effort_and_overrides_stay_read_only(executor):
    node = added(executor, ControllerNode(namespace='robot_1'))
    odom = node.endpoints['/robot_1/odom']
    assert odom.raw and odom.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert node.get_parameter(ODOM_RELIABILITY).value == 'best_effort'
    result = node.set_parameters([Parameter(ODOM_RELIABILITY, value='reliable')])[0]
    assert not result.successful and 'read-only' in result.reason


@pytest.mark.parametrize('rule, match', [
    (f'{ODOM_RELIABILITY}:=sometimes', 'expected one of reliable, best_effort'),
    ('qos_overrides./robot_1/odom.subscription.deadline:=100', 'not deadline'),
])
def test_a_bad_qos_override_stops_the_node_with_one_line(executor, rule, match):
    args = _ros_args(rule)
    with pytest.raises(StartError, match=match):
        ControllerNode(namespace='robot_1', ros_args=args, cli_args=args)


def test_an_override_rclpy_refuses_past_the_command_line_check_stops_the_node(executor):
    with pytest.raises(StartError, match='sometimes'):
        ControllerNode(namespace='robot_1', parameter_overrides=[
            Parameter(ODOM_RELIABILITY, value='sometimes')])


def test_an_incompatible_peer_is_logged_as_an_error_naming_topic_policy_and_peer(executor):
    added(executor, _simulator())
    added(executor, ControllerNode(namespace='robot_1'))
    helper = added(executor, rclpy.create_node('helper'))
    errors = []
    helper.create_subscription(Log, '/rosout',
                               lambda m: errors.append(m) if m.level == Log.ERROR else None, 50)
    # a best-effort command publisher: the simulator's reliable subscription cannot match it
    helper.create_publisher(Twist, '/robot_1/cmd_vel',
                            QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    # a subscription asking for a deadline the controller's publisher does not offer
    helper.create_subscription(Twist, '/robot_1/cmd_vel', lambda m: None,
                               QoSProfile(depth=10, deadline=Duration(seconds=0.1)))

    def logged(node, policy):
        return [m.msg for m in errors if m.name == node and f'policy {policy}' in m.msg]
    assert spin_until(executor, lambda: logged('unicycle_sim', 'reliability') and
                      logged('robot_1.controller', 'deadline'), timeout=8.0)
    [sim_line] = logged('unicycle_sim', 'reliability')
    assert sim_line.startswith('/robot_1/cmd_vel: incompatible QoS, policy reliability: this '
                               'subscription (reliable, keep last 10, volatile)')
    assert 'the publisher of /helper (best effort' in sim_line
    assert 'qos_overrides./robot_1/cmd_vel.subscription.reliability' in sim_line
    [controller_line] = logged('robot_1.controller', 'deadline')
    assert controller_line.startswith('/robot_1/cmd_vel: incompatible QoS, policy deadline: '
                                      'this publisher')
    assert 'the subscription of /helper (' in controller_line and 'deadline 0.1 s' in \
        controller_line
    assert '/unicycle_sim' not in controller_line              # its subscription matches
