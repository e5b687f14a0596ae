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
The managed (lifecycle) nodes under real rclpy, driven through their lifecycle services.

Each test calls ``<node>/change_state`` and ``<node>/get_state`` with rclpy service clients, as
``ros2 lifecycle set`` and ``ros2 lifecycle get`` do, and watches what the node publishes.
"""

import time

import pytest

from ros_support import added, require_rclpy, spin_until

rclpy = require_rclpy()

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from geometry_msgs.msg import Twist  # noqa: E402
from lifecycle_msgs.msg import Transition  # noqa: E402
from lifecycle_msgs.srv import ChangeState, GetState  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from std_srvs.srv import SetBool  # noqa: E402

from wpfcbf_ros.ros.managed import (INACTIVE_REASON, ManagedControllerNode,  # noqa: E402
                                    ManagedFleetControllerNode, ManagedGoalPlannerNode,
                                    ManagedSupervisorNode, ManagedUnicycleSimNode)

ROBOTS = ['robot_1', 'robot_2']


class Lifecycle:
    """The lifecycle services of one node, called from a helper node in the same executor."""

    def __init__(self, executor, helper, fqn: str) -> None:
        self.executor = executor
        self.change_client = helper.create_client(ChangeState, f'{fqn}/change_state')
        self.get_client = helper.create_client(GetState, f'{fqn}/get_state')
        assert self.change_client.wait_for_service(timeout_sec=10.0)

    def _call(self, client, request):
        future = client.call_async(request)
        assert spin_until(self.executor, future.done)
        return future.result()

    @property
    def state(self) -> str:
        return self._call(self.get_client, GetState.Request()).current_state.label

    def change(self, transition: int) -> bool:
        request = ChangeState.Request()
        request.transition.id = transition
        return self._call(self.change_client, request).success


def spin_for(executor, seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)


def moving(command: Twist) -> bool:
    return abs(command.linear.x) + abs(command.angular.z) > 1e-6


class Robot:
    """A helper's view of one robot: its commands and statuses, and odometry it publishes."""

    def __init__(self, helper, name: str, x: float) -> None:
        self.helper = helper
        self.commands: list = []
        self.statuses: list = []
        helper.create_subscription(Twist, f'/{name}/cmd_vel', self.commands.append, 10)
        helper.create_subscription(DiagnosticStatus, f'/{name}/fcbf_status',
                                   self.statuses.append, 10)
        self.odom = helper.create_publisher(Odometry, f'/{name}/odom', 10)
        self.msg = Odometry()
        self.msg.pose.pose.position.x, self.msg.pose.pose.position.y = x, -0.6
        self.msg.pose.pose.orientation.w = 1.0

    def publish(self) -> None:
        self.msg.header.stamp = self.helper.get_clock().now().to_msg()
        self.odom.publish(self.msg)


def drive(executor, robots, predicate, timeout: float = 10.0) -> bool:
    """Spin while publishing every robot's odometry, until ``predicate()``."""
    def step():
        for robot in robots:
            robot.publish()
        return predicate()
    return spin_until(executor, step, timeout)


def reason(status: DiagnosticStatus) -> str:
    return dict((kv.key, kv.value) for kv in status.values).get('reason', '')


def _controller(executor, *overrides):
    node = added(executor, ManagedControllerNode(namespace='robot_1', parameter_overrides=[
        Parameter('neighbours', value=['robot_2']), *overrides]))
    helper = added(executor, rclpy.create_node('helper'))
    return node, helper, Lifecycle(executor, helper, '/robot_1/controller')


def test_an_unconfigured_controller_has_no_parameters_and_publishes_nothing(executor):
    node, helper, lifecycle = _controller(executor)
    robot = Robot(helper, 'robot_1', 1.0)
    drive(executor, [robot], lambda: False, timeout=1.5)
    assert lifecycle.state == 'unconfigured'
    assert robot.commands == [] and robot.statuses == []
    assert not node.has_parameter('rate_hz') and node.has_parameter('executor')
    assert node.logic is None


def test_configure_with_a_bad_parameter_fails_naming_it_and_a_corrected_one_configures(
        executor, capfd):
    node, _, lifecycle = _controller(executor, Parameter('arena.bounds',
                                                         value=[1.0, -1.0, -1.0, 1.0]))
    assert not lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert lifecycle.state == 'unconfigured'
    log = capfd.readouterr().err
    assert 'invalid parameters: arena.bounds' in log and 'stays unconfigured' in log, log
    assert node.logic is None
    assert {p.topic_name for p in node.publishers} == {'/parameter_events'}
    # the parameters stay declared, unchecked until the next configure validates them
    assert node.set_parameters([Parameter('arena.bounds', value=[-1.6, 1.6, -1.0, 1.0])])[0] \
        .successful
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert lifecycle.state == 'inactive' and list(node.logic.params['arena.bounds']) == \
        [-1.6, 1.6, -1.0, 1.0]


def test_a_configured_controller_commands_only_while_active_and_stops_with_zero(executor):
    node, helper, lifecycle = _controller(executor)
    robot = Robot(helper, 'robot_1', 1.0)
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert node.has_parameter('rate_hz') and lifecycle.state == 'inactive'
    drive(executor, [robot], lambda: False, timeout=1.5)
    assert robot.commands == []                                   # inactive: silent

    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, [robot], lambda: robot.commands and moving(robot.commands[-1]))

    assert lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    assert spin_until(executor, lambda: robot.statuses and
                      reason(robot.statuses[-1]) == INACTIVE_REASON)
    assert not moving(robot.commands[-1])                        # a zero command, said why
    assert robot.statuses[-1].message == 'stopped'
    heard = len(robot.commands)
    drive(executor, [robot], lambda: False, timeout=1.5)         # odometry keeps coming
    assert len(robot.commands) == heard and lifecycle.state == 'inactive'
    assert not list(node.subscriptions)

    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)     # resumes
    assert drive(executor, [robot], lambda: len(robot.commands) > heard and
                 moving(robot.commands[-1]))


def test_a_controller_cleans_up_configures_again_and_shuts_down_from_active(executor):
    node, helper, lifecycle = _controller(executor)
    robot = Robot(helper, 'robot_1', 1.0)
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert lifecycle.change(Transition.TRANSITION_CLEANUP)
    assert lifecycle.state == 'unconfigured' and node.logic is None
    assert {p.topic_name for p in node.publishers} == {'/parameter_events'}
    assert not list(node.timers)
    node.set_parameters([Parameter('use_sim_time', value=True)])    # rclpy's own callback stays
    assert node.get_clock().ros_time_is_active
    node.set_parameters([Parameter('use_sim_time', value=False)])
    # a parameter set while unconfigured is taken at the next configure
    assert node.set_parameters([Parameter('rate_hz', value=20.0)])[0].successful
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert node.logic.params['rate_hz'] == 20.0
    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, [robot], lambda: robot.commands and moving(robot.commands[-1]))
    assert not node.ended()
    assert lifecycle.change(Transition.TRANSITION_ACTIVE_SHUTDOWN)
    assert spin_until(executor, lambda: not moving(robot.commands[-1]))
    assert node.ended() and node.logic is None


def test_a_managed_fleet_controller_drives_its_robots_nodes_through_the_lifecycle(executor):
    fleet = added(executor, ManagedFleetControllerNode(parameter_overrides=[
        Parameter('robots', value=ROBOTS)]))
    helper = added(executor, rclpy.create_node('helper'))
    lifecycle = Lifecycle(executor, helper, '/fleet_controller')
    robots = [Robot(helper, name, x) for name, x in zip(ROBOTS, (1.0, -1.0), strict=True)]
    assert fleet.robot_nodes == []
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert [n.get_fully_qualified_name() for n in fleet.robot_nodes] == \
        ['/robot_1/controller', '/robot_2/controller']
    drive(executor, robots, lambda: False, timeout=1.5)
    assert all(r.commands == [] for r in robots)

    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, robots, lambda: all(r.commands and moving(r.commands[-1])
                                               for r in robots))
    assert lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    assert spin_until(executor, lambda: all(r.statuses and reason(r.statuses[-1]) ==
                                            INACTIVE_REASON for r in robots))
    assert not any(moving(r.commands[-1]) for r in robots)
    heard = [len(r.commands) for r in robots]
    drive(executor, robots, lambda: False, timeout=1.5)
    assert [len(r.commands) for r in robots] == heard

    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, robots, lambda: all(len(r.commands) > n and moving(r.commands[-1])
                                               for r, n in zip(robots, heard, strict=True)))
    assert lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    assert lifecycle.change(Transition.TRANSITION_CLEANUP)
    assert fleet.robot_nodes == []
    assert spin_until(executor, lambda: '/robot_1/controller' not in
                      {f'{ns.rstrip("/")}/{name}'
                       for name, ns in helper.get_node_names_and_namespaces()})


def test_a_fleet_controller_without_robots_fails_to_configure(executor, capfd):
    added(executor, ManagedFleetControllerNode())
    helper = added(executor, rclpy.create_node('helper'))
    lifecycle = Lifecycle(executor, helper, '/fleet_controller')
    assert not lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert lifecycle.state == 'unconfigured'
    assert 'invalid parameters: robots' in capfd.readouterr().err


@pytest.mark.parametrize('make, fqn, topic, kind, count', [
    (lambda: ManagedUnicycleSimNode(parameter_overrides=[
        Parameter('robots', value=['robot_1']),
        Parameter('initial_poses', value=[0.5, 0.3, 1.0])]),
     '/unicycle_sim', '/robot_1/odom', Odometry, 5),
    (lambda: ManagedSupervisorNode(parameter_overrides=[Parameter('robots', value=ROBOTS)]),
     '/supervisor', '/fleet/status', DiagnosticStatus, 3),
], ids=['simulator odometry', 'supervisor fleet status'])
def test_a_managed_simulator_and_supervisor_publish_only_while_active(
        executor, make, fqn, topic, kind, count):
    added(executor, make())
    helper = added(executor, rclpy.create_node('helper'))
    lifecycle = Lifecycle(executor, helper, fqn)
    heard: list = []
    helper.create_subscription(kind, topic, heard.append, 10)
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    spin_for(executor, 1.0)
    assert heard == []
    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert spin_until(executor, lambda: len(heard) > count)
    assert lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    spin_for(executor, 0.3)
    before = len(heard)
    spin_for(executor, 1.0)
    assert len(heard) == before


def test_a_managed_goal_planner_drives_only_while_active_and_stops_with_a_zero_nominal(
        executor):
    added(executor, ManagedGoalPlannerNode(namespace='robot_1', parameter_overrides=[
        Parameter('goal', value=[0.8, 0.0])]))
    helper = added(executor, rclpy.create_node('helper'))
    lifecycle = Lifecycle(executor, helper, '/robot_1/goal_planner')
    robot = Robot(helper, 'robot_1', -0.5)
    nominal: list = []
    helper.create_subscription(Twist, '/robot_1/cmd_vel_nominal', nominal.append, 10)
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    drive(executor, [robot], lambda: False, timeout=1.0)
    assert nominal == [] and lifecycle.state == 'inactive'
    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, [robot], lambda: sum(moving(c) for c in nominal) >= 3)
    assert lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    spin_for(executor, 0.3)
    assert not moving(nominal[-1])              # the last word: stop
    before = len(nominal)
    drive(executor, [robot], lambda: False, timeout=1.0)
    assert len(nominal) == before
    assert lifecycle.change(Transition.TRANSITION_INACTIVE_SHUTDOWN)
    assert lifecycle.state == 'finalized'


def test_a_transition_that_raises_leaves_the_controller_unconfigured_and_reusable(
        executor, capfd):
    node, helper, lifecycle = _controller(executor)
    robot = Robot(helper, 'robot_1', 1.0)
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)

    def broken(now):
        raise RuntimeError('halt failed')
    node.halt = broken
    assert not lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    assert lifecycle.state == 'unconfigured' and node.logic is None
    assert 'the node is unconfigured again' in capfd.readouterr().err
    assert {p.topic_name for p in node.publishers} == {'/parameter_events'}
    assert not list(node.subscriptions) and not list(node.timers)
    del node.halt
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, [robot], lambda: robot.commands and moving(robot.commands[-1]))


def test_a_managed_controller_has_enable_from_configure_and_diagnostics_while_active(executor):
    _, helper, lifecycle = _controller(executor)
    robot = Robot(helper, 'robot_1', 1.0)
    arrays: list = []
    helper.create_subscription(DiagnosticArray, '/diagnostics', arrays.append, 10)
    enable = helper.create_client(SetBool, '/robot_1/controller/enable')
    assert lifecycle.change(Transition.TRANSITION_CONFIGURE)
    assert enable.wait_for_service(timeout_sec=10.0)
    drive(executor, [robot], lambda: False, timeout=2.0)
    assert arrays == [] and robot.commands == []                 # inactive: silent
    assert lifecycle.change(Transition.TRANSITION_ACTIVATE)
    assert drive(executor, [robot], lambda: arrays and robot.commands and
                 moving(robot.commands[-1]))
    future = enable.call_async(SetBool.Request(data=False))
    assert spin_until(executor, future.done) and future.result().success
    assert drive(executor, [robot], lambda: not moving(robot.commands[-1]))
    assert lifecycle.change(Transition.TRANSITION_DEACTIVATE)
    assert lifecycle.change(Transition.TRANSITION_CLEANUP)
    assert spin_until(executor, lambda: not enable.service_is_ready())
