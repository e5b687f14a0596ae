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

"""The /diagnostics statuses without ROS: the level rules, and what each node logic reports."""

from collections import Counter
import math

import pytest

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.controller import ControllerLogic
from wpfcbf_ros.nodes.diagnostics import (controller_record, ControllerStep, ERROR, KEYS,
                                          markdown_reference, new_rejections, OK, RULES,
                                          STALE, WARN)
from wpfcbf_ros.nodes.fleet_controller import FleetControllerLogic
from wpfcbf_ros.nodes.messages import ControllerStatus, Odometry, Velocity
from wpfcbf_ros.nodes.simulator import SimulatorLogic
from wpfcbf_ros.nodes.supervisor import SupervisorLogic
from wpfcbf_ros.nodes.topics import cmd_vel_topic, odom_topic, status_topic
from wpfcbf_ros.params.qos_overrides import check_qos_override, is_qos_override
from wpfcbf_ros.params.ros_arguments import check_ros_arguments
from wpfcbf_ros.params.schema import CONTROLLER


def _record(**overrides):
    figures = dict(odometry_age=0.01, odom_timeout=0.5,
                   step=ControllerStep('optimal', 'nominal', 'none', ''),
                   neighbours=['robot_2'], heard=['robot_2'], stale=[], fresh_rejections={},
                   rejected_total=0)
    figures.update(overrides)
    return controller_record('/robot_1/controller', 'robot_1', **figures)


def test_a_controller_is_ok_on_fresh_odometry_and_an_optimal_step():
    record = _record()
    assert (record.level, record.name, record.hardware_id) == \
        (OK, '/robot_1/controller: control', 'robot_1')
    assert record.message == 'optimal, stage nominal'
    values = dict(record.values)
    assert values['neighbours_heard'] == '1/1' and values['odometry_age'] == '0.010'


@pytest.mark.parametrize('overrides, level, text', [
    ({'odometry_age': None, 'step': None}, ERROR, 'no odometry of its own yet'),
    ({'odometry_age': 0.75, 'step': ControllerStep('stopped', 'nominal', 'none', 'stale')},
     ERROR, 'own odometry stale (0.750 s > odom_timeout 0.5 s)'),
    ({'step': ControllerStep('stopped', 'stage1', 'none', '')}, ERROR,
     'stopped: no rung of the QP ladder is feasible'),
    ({'step': ControllerStep('stopped', 'stage1', 'none', 'neighbour odometry older')}, ERROR,
     'stopped: neighbour odometry older'),
    ({'step': ControllerStep('fcbf_relaxed', 'stage1', 'none', '')}, WARN,
     'QP relaxed: fcbf_relaxed'),
    ({'step': ControllerStep('safety_relaxed', 'stage1', 'none', '')}, WARN,
     'QP relaxed: safety_relaxed'),
    ({'stale': ['robot_2']}, WARN, 'stale neighbours: robot_2'),
    ({'step': ControllerStep('stopped', 'stage1', 'none', 'disabled (~/enable)'),
      'held': 'disabled (~/enable)', 'disabled': True}, OK, 'disabled (~/enable)'),
    ({'step': ControllerStep('stopped', 'stage1', 'none', 'no nominal command yet'),
      'held': 'no nominal command yet on cmd_vel_nominal'}, WARN,
     'no nominal command yet on cmd_vel_nominal'),
    ({'fresh_rejections': {'non-finite odometry from robot_2': 3, 'zero quaternion': 1}}, WARN,
     '4 inputs rejected since the last report (non-finite odometry from robot_2: 3 and 1 '
     'other reasons)'),
])
def test_the_controller_level_rules(overrides, level, text):
    record = _record(**overrides)
    assert record.level == level
    assert record.message == text


def test_the_worst_problem_sets_the_level_and_the_message_lists_every_one():
    record = _record(odometry_age=2.0, stale=['robot_2'], fresh_rejections={'x': 1},
                     step=ControllerStep('stopped', 'nominal', 'none', 'odometry stale'))
    assert record.level == ERROR and record.level_name == 'ERROR'
    assert record.message.split('; ') == [
        'own odometry stale (2.000 s > odom_timeout 0.5 s)', 'stale neighbours: robot_2',
        '1 inputs rejected since the last report (x: 1)']


def test_rejections_are_counted_since_the_last_report():
    rejected, reported = Counter({'a': 2}), Counter()
    assert new_rejections(rejected, reported) == {'a': 2}
    assert new_rejections(rejected, reported) == {}
    rejected.update({'a': 1, 'b': 4})
    assert new_rejections(rejected, reported) == {'a': 1, 'b': 4}


def test_the_controller_logic_reports_missing_fresh_and_stale_odometry_and_rejections():
    ctl = ControllerLogic({'robot_name': 'r', 'neighbours': ['n'], 'odom_timeout': 0.5,
                           'control.trigger': 'timer'})
    [record] = ctl.diagnostics(0.0)
    assert record.level == ERROR and record.message == 'no odometry of its own yet'
    assert dict(record.values)['neighbours_not_heard'] == 'n'
    ctl.odom_callback(Odometry(1.0, 0.6, 0.5, 0.0), 1.0)
    ctl.subscriptions()[odom_topic('n')](Odometry(1.0, -0.6, 0.5, math.pi), 1.0)
    ctl.timer_callback(1.0)
    [record] = ctl.diagnostics(1.1)
    assert record.level in (OK, WARN) and dict(record.values)['neighbours_heard'] == '1/1'
    assert dict(record.values)['qp_status'] != 'stopped'
    ctl.odom_callback(Odometry(float('nan'), 0.6, 0.5, 0.0), 1.2)      # rejected
    [record] = ctl.diagnostics(1.3)
    assert record.level == WARN and 'non-finite odometry from r: 1' in record.message
    assert dict(record.values)['rejected_since_last_report'] == '1'
    [record] = ctl.diagnostics(1.4)                                     # reported already
    assert 'rejected' not in record.message and dict(record.values)['rejected_inputs'] == '1'
    [record] = ctl.diagnostics(2.0)
    assert record.level == ERROR and record.message.startswith('own odometry stale (1.000 s')


def test_a_stale_neighbour_warns():
    ctl = ControllerLogic({'robot_name': 'r', 'neighbours': ['n'], 'rate_hz': 10.0,
                           'control.trigger': 'timer', 'neighbour_timeout': 5.0})
    ctl.subscriptions()[odom_topic('n')](Odometry(1.0, -0.6, 0.5, math.pi), 1.0)
    ctl.odom_callback(Odometry(1.5, 0.6, 0.5, 0.0), 1.5)
    ctl.timer_callback(1.5)
    [record] = ctl.diagnostics(1.55)
    assert record.level == WARN and 'stale neighbours: n' in record.message


def test_the_fleet_controller_reports_each_robot_as_its_own_node():
    members = [ControllerLogic({'robot_name': r, 'neighbours': [o]})
               for r, o in (('a', 'b'), ('b', 'a'))]
    fleet = FleetControllerLogic(members)
    records = fleet.diagnostics(0.0)
    assert [r.name for r in records] == ['/a/controller: control', '/b/controller: control']
    assert [r.hardware_id for r in records] == ['a', 'b']
    assert all(r.level == ERROR for r in records)


def test_the_simulator_reports_commands_the_clock_and_rejections():
    sim = SimulatorLogic({'robots': ['r1', 'r2'],
                          'initial_poses': [0.5, 0.3, 1.0, -0.5, 0.3, 0.0]})
    [record] = sim.diagnostics(0.0)
    assert record.name == '/unicycle_sim: simulation'
    assert record.level == WARN and 'no command yet for 2 of 2 robots' in record.message
    for name in ('r1', 'r2'):
        sim.subscriptions()[cmd_vel_topic(name)](Velocity(0.0, 0.0, 0.0), 0.0)
    sim.timer_callback(0.0)
    [record] = sim.diagnostics(0.033)
    assert record.level == OK and dict(record.values)['robots_commanded'] == '2/2'
    [record] = sim.diagnostics(0.033)                      # no step since: time stands still
    assert record.level == WARN and 'simulated time has not advanced' in record.message
    sim.subscriptions()[cmd_vel_topic('r1')](Velocity(0.0, float('nan'), 0.0), 0.0)
    sim.timer_callback(0.033)
    [record] = sim.diagnostics(0.066)
    assert record.level == WARN and 'non-finite command to r1: 1' in record.message


def test_the_simulator_reports_a_collision_as_an_error():
    sim = SimulatorLogic({'robots': ['r1', 'r2'],
                          'initial_poses': [0.0, 0.0, 0.0, 0.05, 0.0, 0.0]})
    for name in ('r1', 'r2'):
        sim.subscriptions()[cmd_vel_topic(name)](Velocity(0.0, 0.0, 0.0), 0.0)
    sim.timer_callback(0.0)
    [record] = sim.diagnostics(0.033)
    assert record.level == ERROR and '1 collisions' in record.message


def test_the_supervisor_reports_the_robots_heard_and_their_stages():
    sup = SupervisorLogic({'robots': ['r1', 'r2']})
    [record] = sup.diagnostics(0.0)
    assert record.name == '/supervisor: algorithm 1'
    assert record.level == WARN and 'no status yet from 2 of 2 robots' in record.message
    for robot in ('r1', 'r2'):
        sup.subscriptions()[status_topic(robot)](ControllerStatus(
            1.0, robot, 'nominal', -0.5, 1.0, 'optimal', 0.0, 0.0, 0.0), 1.0)
    [record] = sup.diagnostics(1.0)
    values = dict(record.values)
    assert record.level == OK and record.message == '0 of 2 robots converged'
    assert values['robots_heard'] == '2/2' and values['stage.nominal'] == '2'
    sup.subscriptions()[status_topic('r1')](ControllerStatus(
        1.1, 'ghost', 'nominal', -0.5, 1.0, 'optimal', 0.0, 0.0, 0.0), 1.1)
    [record] = sup.diagnostics(1.2)
    assert record.level == WARN and "status of unknown robot 'ghost': 1" in record.message


def test_the_reference_lists_every_rule_and_key():
    text = markdown_reference()
    for node, keys in KEYS.items():
        assert all(f'`{key}`' in text for key, _ in keys)
        assert all(description in text for _, description in RULES[node])
    assert STALE not in {level for rules in RULES.values() for level, _ in rules}


# -- QoS override parameters ----------------------------------------------------------------------
@pytest.mark.parametrize('name, value', [
    ('qos_overrides./robot_1/odom.subscription.reliability', 'reliable'),
    ('qos_overrides./robot_1/odom.subscription.reliability', 'BEST_EFFORT'),
    ('qos_overrides./robot_1/cmd_vel.publisher.depth', 1),
    ('qos_overrides./clock.subscription.history', 'keep_all'),
])
def test_a_qos_override_rclpy_takes_is_accepted(name, value):
    assert is_qos_override(name)
    check_qos_override(name, value)


@pytest.mark.parametrize('name, value, match', [
    ('qos_overrides./robot_1/odom.subscription.reliability', 'sometimes',
     'expected one of reliable, best_effort, system_default'),
    ('qos_overrides./robot_1/odom.subscription.durability', 'transient_local',
     'can override history, depth, reliability, not durability'),
    ('qos_overrides./robot_1/odom.subscription.depth', -1, 'integer >= 0'),
    ('qos_overrides./robot_1/odom.subscription.depth', 'ten', 'integer >= 0'),
    ('qos_overrides.odom.subscription.depth', 5, 'topic in full'),
])
def test_a_qos_override_rclpy_would_refuse_names_the_parameter(name, value, match):
    with pytest.raises(ParameterError, match=match) as info:
        check_qos_override(name, value)
    assert info.value.name == name


def test_the_command_line_check_takes_qos_overrides_and_refuses_bad_ones():
    good = ['--ros-args', '-p', 'qos_overrides./robot_1/odom.subscription.reliability:=reliable',
            '-p', 'controller:qos_overrides./robot_1/cmd_vel.publisher.depth:=3']
    check_ros_arguments('/robot_1/controller', CONTROLLER, good)
    bad = ['--ros-args', '-p', 'qos_overrides./robot_1/odom.subscription.reliability:=maybe']
    with pytest.raises(ParameterError, match='reliability: expected one of'):
        check_ros_arguments('/robot_1/controller', CONTROLLER, bad)


def test_a_parameter_file_takes_qos_overrides_as_rcl_nests_them(tmp_path):
    path = tmp_path / 'qos.yaml'
    path.write_text('/**:\n  ros__parameters:\n    qos_overrides:\n      /robot_1/odom:\n'
                    '        subscription:\n          reliability: reliable\n          depth: 1\n')
    check_ros_arguments('/robot_1/controller', CONTROLLER, ['--ros-args', '--params-file',
                                                            str(path)])
    path.write_text('/robot_1/controller:\n  ros__parameters:\n    qos_overrides:\n'
                    '      /robot_1/odom:\n        subscription:\n          deadline: 100\n')
    with pytest.raises(ParameterError, match='not deadline .in .*block /robot_1/controller'):
        check_ros_arguments('/robot_1/controller', CONTROLLER, ['--ros-args', '--params-file',
                                                                str(path)])
