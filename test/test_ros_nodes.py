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

"""Unit tests of the rclpy shells with real rclpy; they skip where ROS 2 is not installed."""

import itertools
import math
import time

import pytest

from ros_support import added, require_rclpy, spin_until

rclpy = require_rclpy()

from diagnostic_msgs.msg import DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rcl_interfaces.msg import ParameterEvent  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402

from wpfcbf_ros.nodes.messages import ControllerStatus  # noqa: E402
from wpfcbf_ros.params.schema import CONTROLLER  # noqa: E402
from wpfcbf_ros.ros.conversions import to_ros  # noqa: E402
from wpfcbf_ros.ros.controller_node import ControllerNode  # noqa: E402
from wpfcbf_ros.ros.supervisor_node import SupervisorNode  # noqa: E402
from wpfcbf_ros.ros.unicycle_sim_node import UnicycleSimNode  # noqa: E402


def test_controller_declares_the_parameter_table(executor):
    node = added(executor, ControllerNode(namespace='robot_1'))
    assert all(node.has_parameter(name) for name in CONTROLLER)
    assert node.logic.robot == 'robot_1'
    rho = node.describe_parameter('fcbf.rho')
    assert rho.floating_point_range[0].to_value == 1.0 and '< 1' in rho.additional_constraints
    assert node.describe_parameter('barrier.p').integer_range[0].step == 2
    assert node.describe_parameter('neighbours').read_only


def test_a_rejected_change_keeps_the_old_value(executor):
    node = added(executor, ControllerNode(namespace='robot_1'))
    result = node.set_parameters([Parameter('fcbf.rho', value=1.0)])[0]
    assert not result.successful and 'fcbf.rho' in result.reason
    assert node.get_parameter('fcbf.rho').value == 0.5 and node.logic.params['fcbf.rho'] == 0.5
    result = node.set_parameters([Parameter('fcbf.gamma', value=1)])[0]
    assert not result.successful
    assert node.logic.params['fcbf.gamma'] == 1.0


def test_stage_switch_through_the_parameter_client(executor):
    controller = added(executor, ControllerNode(namespace='robot_1'))
    helper = added(executor, rclpy.create_node('helper'))
    client = AsyncParameterClient(helper, '/robot_1/controller')
    assert client.wait_for_services(timeout_sec=5.0)
    future = client.set_parameters([Parameter('stage', value='stage2'),
                                    Parameter('barrier.mu1', value=0.0),
                                    Parameter('barrier.mu2', value=100.0)])
    assert spin_until(executor, future.done)
    assert all(r.successful for r in future.result().results)
    assert controller.logic.params['stage'] == 'stage2'
    assert controller.logic.controller.barrier.mu1 == 0.0


def _request(node, *params):
    return ParameterEvent(node=node, changed_parameters=[
        Parameter(name, value=value).to_parameter_msg() for name, value in params])


def test_stage_switch_through_the_parameter_request_topic(executor):
    controller = added(executor, ControllerNode(namespace='robot_1'))
    helper = added(executor, rclpy.create_node('helper'))
    requests = helper.create_publisher(ParameterEvent, '/robot_1/controller/parameter_requests',
                                       10)
    switch = _request('/robot_1/controller', ('stage', 'stage1'), ('barrier.mu2', 0.5))

    def applied():
        requests.publish(switch)
        return controller.get_parameter('stage').value == 'stage1'
    assert spin_until(executor, applied)
    assert controller.logic.params['barrier.mu2'] == 0.5


def _send_then_a_marker(executor, request):
    """Publish ``request``, then a valid change of barrier.mu2; return once that one took."""
    controller = added(executor, ControllerNode(namespace='robot_1'))
    helper = added(executor, rclpy.create_node('helper'))
    requests = helper.create_publisher(ParameterEvent, '/robot_1/controller/parameter_requests',
                                       10)
    marker = _request('/robot_1/controller', ('barrier.mu2', 50.0))

    def marker_applied():
        requests.publish(request)
        requests.publish(marker)
        return controller.get_parameter('barrier.mu2').value == 50.0
    assert spin_until(executor, marker_applied)
    return controller


def test_a_request_with_one_bad_value_changes_nothing(executor):
    controller = _send_then_a_marker(executor, _request(
        '/robot_1/controller', ('stage', 'stage1'), ('barrier.mu1', 0.5), ('barrier.mu2', -0.5)))
    assert controller.get_parameter('stage').value == 'nominal'
    assert controller.logic.params['stage'] == 'nominal'
    assert controller.logic.params['barrier.mu1'] == 1.0
    assert controller.get_parameter('barrier.mu1').value == 1.0


def test_a_request_for_another_node_is_refused(executor):
    controller = _send_then_a_marker(executor, _request('/robot_2/controller',
                                                        ('stage', 'stage1')))
    assert controller.logic.params['stage'] == 'nominal'


def test_a_request_for_anything_but_algorithm1_is_refused_and_counted(executor):
    controller = _send_then_a_marker(executor, _request(
        '/robot_1/controller', ('stage', 'stage1'), ('safety.distance', 0.3)))
    assert controller.get_parameter('safety.distance').value == 0.2
    assert controller.logic.params['stage'] == 'nominal'
    assert controller.logic.rejected['parameter request'] >= 1


@pytest.mark.parametrize('name, value', [('safety.distance', 0.001), ('arena.enabled', False),
                                         ('actuator.max_linear_speed', 5.0), ('nid.l', 0.1)])
def test_a_weakening_parameter_set_is_unsuccessful_with_the_reason(executor, name, value):
    node = added(executor, ControllerNode(namespace='robot_1'))
    before = node.get_parameter(name).value
    result = node.set_parameters([Parameter(name, value=value)])[0]
    assert not result.successful and result.reason.startswith(f'{name}: ')
    assert 'while the controller runs' in result.reason
    assert node.get_parameter(name).value == before and node.logic.params[name] == before


def test_the_parameter_client_gets_the_refusal_and_a_tightening_goes_through(executor):
    controller = added(executor, ControllerNode(namespace='robot_1'))
    helper = added(executor, rclpy.create_node('helper'))
    client = AsyncParameterClient(helper, '/robot_1/controller')
    assert client.wait_for_services(timeout_sec=5.0)
    future = client.set_parameters([Parameter('safety.distance', value=0.001),
                                    Parameter('safety.gamma', value=1.0)])
    assert spin_until(executor, future.done)
    weaker, tighter = future.result().results
    assert not weaker.successful and 'safety.distance: may only grow' in weaker.reason
    assert tighter.successful and controller.logic.params['safety.gamma'] == 1.0
    assert controller.logic.params['safety.distance'] == 0.2


def test_allow_unsafe_changes_at_start_lifts_the_rule(executor):
    node = added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('allow_unsafe_changes', value=True)]))
    assert node.set_parameters([Parameter('safety.distance', value=0.001)])[0].successful
    assert node.logic.params['safety.distance'] == 0.001
    assert not node.set_parameters([Parameter('allow_unsafe_changes', value=False)])[0].successful


def test_the_supervisor_switches_all_weights_at_once(executor):
    controller = added(executor, ControllerNode(namespace='robot_1'))
    added(executor, SupervisorNode(parameter_overrides=[Parameter('robots', value=['robot_1'])]))
    helper = added(executor, rclpy.create_node('helper'))
    statuses = helper.create_publisher(DiagnosticStatus, '/robot_1/fcbf_status', 10)
    singular = ControllerStatus(0.0, 'robot_1', 'nominal', -0.5, 1e-6, 'optimal', 0.0, 0.0, 0.0)

    def switched():
        statuses.publish(to_ros('/robot_1/fcbf_status', singular))
        return controller.logic.params['stage'] == 'stage1'
    assert spin_until(executor, switched)
    params = controller.logic.params
    assert params['barrier.mu1'] == 1.0 and 0.0 < params['barrier.mu2'] < 1.0


def test_controller_commands_from_odometry_and_stops_without(executor):
    added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('odom_timeout', value=0.3)]))
    helper = added(executor, rclpy.create_node('helper'))
    commands = []
    helper.create_subscription(Twist, '/robot_1/cmd_vel', commands.append, 10)
    odom = helper.create_publisher(Odometry, '/robot_1/odom', 10)
    assert spin_until(executor, lambda: len(commands) >= 3)
    assert commands[-1].linear.x == 0.0 and commands[-1].angular.z == 0.0
    msg = Odometry()
    msg.pose.pose.position.x, msg.pose.pose.position.y = 1.0, -0.6
    msg.pose.pose.orientation.w = 1.0

    def moving():
        msg.header.stamp = helper.get_clock().now().to_msg()    # a repeated stamp is refused
        odom.publish(msg)
        return abs(commands[-1].linear.x) + abs(commands[-1].angular.z) > 1e-6
    assert spin_until(executor, moving)
    assert all(math.isfinite(c.linear.x) and math.isfinite(c.angular.z) for c in commands)


def test_the_odometry_trigger_commands_when_odometry_arrives(executor):
    added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('control.trigger', value='odometry'), Parameter('rate_hz', value=0.2)]))
    helper = added(executor, rclpy.create_node('helper'))
    commands = []
    helper.create_subscription(Twist, '/robot_1/cmd_vel', commands.append, 10)
    odom = helper.create_publisher(Odometry, '/robot_1/odom', 10)
    msg = Odometry()
    msg.pose.pose.position.x, msg.pose.pose.position.y = 1.0, -0.6
    msg.pose.pose.orientation.w = 1.0

    def moving():
        odom.publish(msg)
        return any(abs(c.linear.x) + abs(c.angular.z) > 1e-6 for c in commands)
    start = time.monotonic()
    assert spin_until(executor, moving, timeout=5.0)
    assert time.monotonic() - start < 4.0          # not the 5 s timer: the odometry


def test_simulator_publishes_odometry(executor):
    added(executor, UnicycleSimNode(parameter_overrides=[
        Parameter('robots', value=['robot_1']),
        Parameter('initial_poses', value=[0.5, 0.3, 1.0])]))
    helper = added(executor, rclpy.create_node('helper'))
    received = []
    helper.create_subscription(Odometry, '/robot_1/odom', received.append, 10)
    assert spin_until(executor, lambda: len(received) > 0)
    msg = received[-1]
    assert msg.header.frame_id == 'odom' and msg.child_frame_id == 'robot_1/base_link'
    assert msg.pose.pose.position.x == pytest.approx(0.5)
    q = msg.pose.pose.orientation
    assert math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y**2 + q.z**2)) == \
        pytest.approx(1.0)


def test_simulator_publishes_clock_and_stamps_simulated_time(executor):
    added(executor, UnicycleSimNode(parameter_overrides=[
        Parameter('robots', value=['robot_1']),
        Parameter('initial_poses', value=[0.5, 0.3, 1.0]),
        Parameter('real_time_factor', value=4.0)]))
    helper = added(executor, rclpy.create_node('helper'))
    clocks, odometry = [], []
    helper.create_subscription(Clock, '/clock', clocks.append, 10)
    helper.create_subscription(Odometry, '/robot_1/odom', odometry.append, 10)
    start = time.monotonic()
    assert spin_until(executor, lambda: len(clocks) > 30)
    wall = time.monotonic() - start
    seconds = [c.clock.sec + 1e-9 * c.clock.nanosec for c in clocks]
    assert all(b > a for a, b in itertools.pairwise(seconds))
    assert seconds[-1] > 2.0 * wall                       # four times faster than the wall clock
    stamp = odometry[-1].header.stamp
    assert stamp.sec + 1e-9 * stamp.nanosec < 1000.0       # simulated, not the epoch


def test_a_node_gives_its_logic_the_time_of_its_ros_clock(executor):
    node = added(executor, ControllerNode(namespace='robot_1'))
    before = node.get_clock().now().nanoseconds * 1e-9
    now = node.now()
    assert before <= now <= node.get_clock().now().nanoseconds * 1e-9
    assert node.set_parameters([Parameter('use_sim_time', value=True)])[0].successful
    assert node.now() == 0.0                              # no /clock yet
    assert node.set_parameters([Parameter('use_sim_time', value=False)])[0].successful
    assert node.now() >= now


def test_controller_on_sim_time_says_it_waits_for_the_clock(executor):
    added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('use_sim_time', value=True)]))
    helper = added(executor, rclpy.create_node('helper'))
    statuses = []
    helper.create_subscription(DiagnosticStatus, '/robot_1/fcbf_status', statuses.append, 10)
    assert spin_until(executor, lambda: bool(statuses), timeout=5.0)
    values = {kv.key: kv.value for kv in statuses[-1].values}
    assert values['qp_status'] == 'stopped' and 'waiting for /clock' in values['reason']


def test_supervisor_can_switch_stages_over_the_request_topic(executor):
    added(executor, SupervisorNode(parameter_overrides=[
        Parameter('robots', value=['robot_1']), Parameter('switch_transport', value='topic')]))
    helper = added(executor, rclpy.create_node('helper'))
    requests = []
    helper.create_subscription(ParameterEvent, '/robot_1/controller/parameter_requests',
                               requests.append, 10)
    statuses = helper.create_publisher(DiagnosticStatus, '/robot_1/fcbf_status', 10)
    report = ControllerStatus(0.0, 'robot_1', 'nominal', 0.2, 1.0, 'optimal', 0.0, 0.0, 0.0)

    def switched():
        statuses.publish(to_ros('/robot_1/fcbf_status', report))
        return bool(requests)
    assert spin_until(executor, switched)
    values = {p.name: Parameter.from_parameter_msg(p).value
              for p in requests[0].changed_parameters}
    assert requests[0].node == '/robot_1/controller' and values['stage'] == 'converged'


def test_coordinated_entry_over_rclpy_the_supervisor_admits_and_the_controller_holds(executor):
    robots = ['robot_1', 'robot_2']
    admission = Parameter('deadlock.admission', value='supervisor')
    added(executor, SupervisorNode(parameter_overrides=[
        Parameter('robots', value=robots), admission]))
    controller = added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        admission, Parameter('qp.solver', value='exact')]))
    helper = added(executor, rclpy.create_node('helper'))
    words, statuses = [], []
    helper.create_subscription(DiagnosticStatus, '/robot_1/admission', words.append, 10)
    helper.create_subscription(DiagnosticStatus, '/robot_1/fcbf_status', statuses.append, 10)
    odom = {r: helper.create_publisher(Odometry, f'/{r}/odom', 10) for r in robots}
    # robot_1 on the ring above G's top, robot_2 below its bottom: both at their gates,
    # facing out (+y and -y: their heading targets)
    places = {'robot_1': (0.0, 0.402, 1.0), 'robot_2': (0.0, -0.402, -1.0)}

    def publish(names):
        for robot in names:
            msg = Odometry()
            msg.header.stamp = helper.get_clock().now().to_msg()
            x, y, up = places[robot]
            msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
            msg.pose.pose.orientation.z = msg.pose.pose.orientation.w = math.sqrt(0.5)
            msg.pose.pose.orientation.z *= up
            odom[robot].publish(msg)

    def holding():          # robot_2 not heard from: no plan, robot_1 holds
        publish(['robot_1'])
        return bool(statuses) and any(kv.key == 'deadlock' and kv.value == 'hold'
                                      for kv in statuses[-1].values)

    def admitted():
        publish(robots)
        return controller.logic.admission is not None and controller.logic.admission.admitted
    assert spin_until(executor, holding)
    assert not words
    assert spin_until(executor, admitted)
    assert spin_until(executor, lambda: publish(robots) or any(
        kv.key == 'admitted' and kv.value == 'true' for w in words for kv in w.values))
    heard = [{kv.key: kv.value for kv in w.values} for w in words]
    assert all(h['robot'] == 'robot_1' for h in heard) and heard[-1]['admitted'] == 'true'
    assert spin_until(executor, lambda: publish(['robot_1']) or any(
        kv.key == 'deadlock' and kv.value != 'hold' for kv in statuses[-1].values))


def test_a_malformed_admission_is_an_undecodable_input_not_a_parameter_request(executor):
    controller = added(executor, ControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('deadlock.admission', value='supervisor')]))
    helper = added(executor, rclpy.create_node('helper'))
    words = helper.create_publisher(DiagnosticStatus, '/robot_1/admission', 10)
    bad = DiagnosticStatus(name='wpfcbf/robot_1/admission')

    def counted():
        words.publish(bad)
        return controller.decode_errors['/robot_1/admission'] > 0
    assert spin_until(executor, counted)
    rejected = controller.logic.rejected
    assert rejected['undecodable message on /robot_1/admission'] == \
        controller.decode_errors['/robot_1/admission']
    assert 'parameter request' not in rejected and controller.logic.admission is None


def test_every_shell_logs_rejections_as_warnings_and_what_it_does_as_information(executor):
    for node in (ControllerNode(namespace='robot_1'), UnicycleSimNode(),
                 SupervisorNode(parameter_overrides=[Parameter('robots', value=['robot_1'])])):
        added(executor, node)
        logger = node.get_logger()
        assert node.logic.log == logger.warning and node.logic.info == logger.info
