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
The DDS runtime on loopback.

Publications reach another participant, timers keep their grid, injected faults drop and delay,
and bad fault rules and domains are refused by name.
"""

import math
import sys
import time

import numpy as np
import pytest

from dds_support import require

require('cyclonedds')
pub = require('cyclonedds.pub')
topics = require('cyclonedds.topic')
channels = require('wpfcbf_ros.dds.channels')
faults = require('wpfcbf_ros.dds.faults')
participant = require('wpfcbf_ros.dds.participant')
ros = require('wpfcbf_ros.dds.ros_types')
runtime = require('wpfcbf_ros.dds.runtime')

from wpfcbf_ros.cli.main import main as wpfcbf  # noqa: E402
from wpfcbf_ros.nodes.simulator import SimulatorLogic  # noqa: E402
from wpfcbf_ros.nodes.supervisor import SupervisorLogic  # noqa: E402
from wpfcbf_ros.nodes.messages import PoseReset, Velocity  # noqa: E402


class Talker:
    """Publishes a command on ``/t/cmd_vel`` every 20 ms: v counts, omega is the send time."""

    def __init__(self):
        self.ticks = []

    def subscriptions(self):
        return {}

    def publications(self):
        return ['/t/cmd_vel']

    def timers(self):
        return [(0.02, self.tick)]

    def tick(self, now):
        self.ticks.append(now)
        return [('/t/cmd_vel', Velocity(now, float(len(self.ticks)), now))]


class Listener:
    """Keeps what arrives on ``/t/cmd_vel`` and when."""

    def __init__(self):
        self.heard = []

    def subscriptions(self):
        return {'/t/cmd_vel': self.callback}

    def timers(self):
        return []

    def callback(self, msg, now):
        self.heard.append((now, msg))
        return []


def spin_both(a, b, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        a.spin_once(0.005)
        b.spin_once(0.005)


def test_publications_arrive_and_timers_keep_their_period(ros_domain):
    talker, listener = Talker(), Listener()
    a = runtime.DdsNode(talker, participant.open_participant(loopback=True))
    b = runtime.DdsNode(listener, participant.open_participant(loopback=True))
    spin_both(a, b, 1.5)
    assert 60 <= len(talker.ticks) <= 76
    mean_step = (talker.ticks[-1] - talker.ticks[0]) / (len(talker.ticks) - 1)
    assert abs(mean_step - 0.02) < 0.002
    assert len(listener.heard) >= len(talker.ticks) - 15        # discovery takes a moment
    values = [msg.v for _, msg in listener.heard]
    assert values == sorted(values)                             # in order, none twice
    a.close()
    b.close()


def test_injected_faults_drop_and_delay(ros_domain):
    talker, listener = Talker(), Listener()
    plan = faults.FaultPlan.parse(['drop:/t/cmd_vel:0.6:0.9', 'delay:/t/cmd_vel:1.0:1.4:0.25'])
    a = runtime.DdsNode(talker, participant.open_participant(loopback=True), faults=plan)
    b = runtime.DdsNode(listener, participant.open_participant(loopback=True))
    spin_both(a, b, 2.0)
    # Both clocks start within milliseconds of each other: lags are compared with margins.
    sent = [msg.omega for _, msg in listener.heard]
    assert [t for t in talker.ticks if 0.6 <= t < 0.9]
    assert not any(0.6 <= t < 0.9 for t in sent)
    lags = [now - msg.omega for now, msg in listener.heard if 1.0 <= msg.omega < 1.4]
    assert len(lags) >= 15 and min(lags) >= 0.23
    on_time = [now - msg.omega for now, msg in listener.heard if 0.2 <= msg.omega < 0.6]
    assert len(on_time) >= 15 and max(on_time) < 0.1


class StatusListener(Listener):
    """Keeps what arrives on ``/fleet/status``."""

    def subscriptions(self):
        return {'/fleet/status': self.callback}


def test_a_message_that_does_not_decode_is_logged_and_dropped(ros_domain):
    logged, listener = [], StatusListener()
    node = runtime.DdsNode(listener, participant.open_participant(loopback=True),
                           log=logged.append)
    other = participant.open_participant(loopback=True)
    writer = pub.DataWriter(other, topics.Topic(other, 'rt/fleet/status', ros.DiagnosticStatus),
                            qos=channels.reliable_qos())
    bad = ros.DiagnosticStatus(values=[ros.KeyValue('robot_1', 'nominal')])
    good = ros.DiagnosticStatus(values=[ros.KeyValue('robot_1', 'nominal'),
                                        ros.KeyValue('all_converged', 'false')])
    end = time.monotonic() + 3.0
    while not listener.heard and time.monotonic() < end:
        writer.write(bad)
        writer.write(good)
        node.spin_once(0.05)
    assert listener.heard and listener.heard[0][1].stages == (('robot_1', 'nominal'),)
    assert logged and 'ignored a message on /fleet/status' in logged[0]
    assert 'all_converged' in logged[0]


def test_receiving_side_faults_drop_and_delay_at_that_reader_only(ros_domain):
    talker, listener, other = Talker(), Listener(), Listener()
    plan = faults.FaultPlan.parse(['in:drop:/t/cmd_vel:0.6:0.9',
                                   'in:delay:/t/cmd_vel:1.0:1.4:0.25'])
    a = runtime.DdsNode(talker, participant.open_participant(loopback=True))
    b = runtime.DdsNode(listener, participant.open_participant(loopback=True), faults=plan)
    c = runtime.DdsNode(other, participant.open_participant(loopback=True))
    end = time.monotonic() + 2.0
    while time.monotonic() < end:
        for node in (a, b, c):
            node.spin_once(0.003)
    # The windows are on the reader's clock, which is what ``now`` is; a lag (receipt minus
    # the talker's send time) carries the offset between the two clocks, taken on time.
    assert [t for t in talker.ticks if 0.6 <= t < 0.9]
    assert listener.heard and not any(0.6 <= now < 0.9 for now, _ in listener.heard)
    lags = np.array([now - msg.omega for now, msg in listener.heard])
    offset = np.median(lags[lags < np.median(lags) + 0.1])
    late = [now for now, lag in zip([n for n, _ in listener.heard], lags, strict=True)
            if lag - offset > 0.2]
    assert len(late) >= 15 and all(1.2 <= now < 1.7 for now in late)
    # The publisher and every other reader are untouched.
    heard = [msg.omega for _, msg in other.heard]
    assert sum(0.6 <= t < 0.9 for t in heard) >= 10
    other_lags = np.array([now - msg.omega for now, msg in other.heard])
    assert np.sum(other_lags - np.median(other_lags) > 0.2) < 5


class Resetter:
    """Publishes pose resets; keeps the simulator's events and robot_1's odometry."""

    def __init__(self):
        self.events, self.odometry = [], []

    def subscriptions(self):
        return {'/fleet/events': lambda m, now: self.events.append(m) or [],
                '/robot_1/odom': lambda m, now: self.odometry.append(m) or []}

    def publications(self):
        return ['/unicycle_sim/set_pose']

    def timers(self):
        return []


def test_a_pose_reset_over_dds_moves_the_robot_and_a_bad_one_is_counted(ros_domain):
    sim = SimulatorLogic({'robots': ['robot_1', 'robot_2'],
                          'initial_poses': [0.5, 0.3, 1.0, -0.5, 0.3, 0.0]})
    helper = Resetter()
    a = runtime.DdsNode(sim, participant.open_participant(loopback=True))
    b = runtime.DdsNode(helper, participant.open_participant(loopback=True))
    end = time.monotonic() + 10.0
    while time.monotonic() < end and not (helper.events and len(sim.rejected) == 2):
        b.publish([('/unicycle_sim/set_pose', PoseReset(0.0, 'robot_7', 0.0, 0.0, 0.0)),
                   ('/unicycle_sim/set_pose', PoseReset(0.0, 'robot_1', 0.0, math.inf, 0.0)),
                   ('/unicycle_sim/set_pose', PoseReset(0.0, 'robot_1', 0.2, -0.4, 2.5))])
        for _ in range(5):
            a.spin_once(0.01)
            b.spin_once(0.01)
    assert any(e.reset == ('robot_1',) for e in helper.events)
    assert sim.fleet.pose(0) == pytest.approx((0.2, -0.4, 2.5))
    assert sorted(sim.rejected) == ["pose reset refused: robot_1: a non-finite pose",
                                    "pose reset refused: unknown robot 'robot_7'"]
    end = time.monotonic() + 5.0
    while time.monotonic() < end and not (helper.odometry and
                                          helper.odometry[-1].x == pytest.approx(0.2)):
        a.spin_once(0.01)
        b.spin_once(0.01)
    assert (helper.odometry[-1].x, helper.odometry[-1].y) == pytest.approx((0.2, -0.4))
    a.close()
    b.close()


@pytest.mark.parametrize('rule, side', [('in:drop:/t/odom:1:2', 'receives'),
                                        ('out:delay:/t/cmd_vel:1:2:0.1', 'publishes'),
                                        ('drop:/t/cmd_vel:1:2', 'publishes')])
def test_a_fault_on_a_topic_the_node_does_not_have_there_is_refused(ros_domain, rule, side):
    with pytest.raises(ValueError, match=f'this node {side} no /t/'):
        runtime.DdsNode(Listener(), participant.open_participant(loopback=True),
                        faults=faults.FaultPlan.parse([rule]))


def test_the_side_of_a_rule_is_parsed_and_defaults_to_out():
    assert faults.parse_fault('drop:/a:1:2').side == 'out'
    assert faults.parse_fault('out:drop:/a:1:2') == faults.parse_fault('drop:/a:1:2')
    rule = faults.parse_fault('in:delay:/a:1:2:0.5')
    assert (rule.side, rule.kind, rule.topic, rule.delay) == ('in', 'delay', '/a', 0.5)
    plan = faults.FaultPlan((rule,))
    assert plan.delay('/a', 1.5, 'in') == 0.5 and plan.delay('/a', 1.5, 'out') == 0.0


@pytest.mark.parametrize('rule, match', [
    ('lose:/a:1:2', 'expected drop'), ('drop:/a:1', 'takes 3 fields'),
    ('drop:a:1:2', 'absolute'), ('drop:/a:x:2', 'numbers'), ('delay:/a:2:1:0.1', 'START < END'),
    ('delay:/a:1:2:0', 'SECONDS > 0'), ('in:lose:/a:1:2', 'after in: or out:'),
    ('in:out:drop:/a:1:2', 'expected drop'), ('in:drop:/a:1', 'takes 3 fields'),
])
def test_bad_fault_rules_are_refused_by_name(rule, match):
    with pytest.raises(ValueError, match=match):
        faults.parse_fault(rule)


@pytest.mark.parametrize('value, expected', [(None, 0), ('', 0), ('7', 7), (' 232 ', 232)])
def test_domain_from_ros_domain_id(value, expected):
    env = {} if value is None else {'ROS_DOMAIN_ID': value}
    assert participant.domain_id(env) == expected


@pytest.mark.parametrize('value', ['x', '-1', '233'])
def test_bad_ros_domain_id_is_refused(value):
    with pytest.raises(ValueError, match='ROS_DOMAIN_ID'):
        participant.domain_id({'ROS_DOMAIN_ID': value})


def test_node_command_names_what_is_wrong(capsys):
    assert wpfcbf(['node', 'controller', '--loopback']) == 2
    assert '--name' in capsys.readouterr().err
    assert wpfcbf(['fleet', '--transport', 'inprocess', '--inject',
                   'unicycle_sim=drop:/robot_1/odom:1:2']) == 2
    assert '--transport dds' in capsys.readouterr().err
    assert wpfcbf(['node', 'controller', '--name', 'robot_9', '--loopback']) == 2
    assert 'robot_9' in capsys.readouterr().err
    assert wpfcbf(['node', 'unicycle_sim', '--inject', 'drop:/a:2:1']) == 2
    assert 'START < END' in capsys.readouterr().err


def test_without_cyclonedds_the_commands_say_how_to_install_it(monkeypatch, capsys):
    for name in list(sys.modules):
        if name == 'cyclonedds' or name.startswith(('cyclonedds.', 'wpfcbf_ros.dds')):
            monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, 'cyclonedds', None)
    assert wpfcbf(['fleet', '--out', 'unused', '--loopback']) == 2
    assert "pip install 'wpfcbf_ros[dds]'" in capsys.readouterr().err


class DiagnosticsListener(Listener):
    """Keeps what arrives on ``/diagnostics``."""

    def subscriptions(self):
        return {'/diagnostics': self.callback}


def test_a_logic_with_diagnostics_publishes_them_once_a_second(ros_domain):
    listener = DiagnosticsListener()
    a = runtime.DdsNode(SupervisorLogic({'robots': ['robot_1']}),
                        participant.open_participant(loopback=True))
    b = runtime.DdsNode(listener, participant.open_participant(loopback=True))
    spin_both(a, b, 2.6)
    assert 1 <= len(listener.heard) <= 3
    [status] = listener.heard[-1][1].statuses
    assert status.name == '/supervisor: algorithm 1' and status.level == 1
    assert 'no status yet from 1 of 1 robots' in status.message
    assert ('robots_heard', '0/1') in status.values
    a.close()
    b.close()
