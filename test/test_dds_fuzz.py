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
Fuzzed samples on every DDS decode path (hypothesis), and the count of samples that do not decode.

Each channel's decode either returns a message or raises ValueError, which DdsNode counts and
drops; the samples go through CDR and back first, as they would over the wire.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np

from dds_support import require

require('cyclonedds')
channels = require('wpfcbf_ros.dds.channels')
participant = require('wpfcbf_ros.dds.participant')
ros = require('wpfcbf_ros.dds.ros_types')
runtime = require('wpfcbf_ros.dds.runtime')

from wpfcbf_ros.nodes import ControllerLogic, SimulatorLogic  # noqa: E402
from wpfcbf_ros.nodes.topics import (CLOCK_TOPIC, cmd_vel_topic, EVENTS_TOPIC,  # noqa: E402
                                     FLEET_STATUS_TOPIC, odom_topic, parameter_topic,
                                     RESET_TOPIC, status_topic)

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
TEXT = st.one_of(st.text(max_size=20), st.just('é' * 5000),
                 st.sampled_from(['', 'nan', 'inf', '1e999', 'nominal', 'optimal', 'true']))
INT32 = st.integers(-2**31, 2**31 - 1)
UINT32 = st.integers(0, 2**32 - 1)


def over_the_wire(sample):
    return type(sample).deserialize(sample.serialize())


def time_msg():
    return st.builds(ros.Time, INT32, UINT32)


def odometry_sample(text=TEXT):
    point = st.builds(ros.Point, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)
    quaternion = st.builds(ros.Quaternion, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)
    pose = st.builds(ros.PoseWithCovariance, st.builds(ros.Pose, point, quaternion))
    twist = st.builds(ros.TwistWithCovariance, st.builds(
        ros.Twist, st.builds(ros.Vector3, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT),
        st.builds(ros.Vector3, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT)))
    return st.builds(ros.Odometry, st.builds(ros.Header, time_msg(), text), text, pose, twist)


KEYS = st.sampled_from(['robot', 'stage', 'qp_status', 'upsilon', 'lie_norm', 'slack',
                        'solve_time', 'phi_term', 'reason', 'deadlock', 'rejected_inputs',
                        'collisions', 'wall_violations', 'timed_out', 'min_pair_distance',
                        'all_converged', 'stalled'])
DIAGNOSTIC = st.builds(ros.DiagnosticStatus, st.integers(0, 255), TEXT, TEXT, TEXT,
                       st.one_of(st.lists(st.builds(ros.KeyValue, st.one_of(KEYS, TEXT), TEXT),
                                          max_size=20),
                                 st.lists(st.builds(ros.KeyValue, KEYS, TEXT), min_size=300,
                                          max_size=400)))


def parameter_event(text=TEXT):
    value = st.builds(ros.ParameterValue, st.integers(0, 255), st.booleans(),
                      st.integers(-2**63, 2**63 - 1), ANY_FLOAT, text,
                      st.lists(st.integers(0, 255), max_size=4),
                      st.lists(st.booleans(), max_size=4),
                      st.lists(st.integers(-2**63, 2**63 - 1), max_size=4),
                      st.lists(ANY_FLOAT, max_size=4), st.lists(text, max_size=3))
    parameters = st.lists(st.builds(ros.Parameter, st.one_of(st.sampled_from(
        ['stage', 'barrier.mu1', 'barrier.mu2', 'safety.distance']), text), value), max_size=4)
    return st.builds(ros.ParameterEvent, time_msg(),
                     st.one_of(st.just('/r/controller'), text), parameters, parameters,
                     parameters)


EVENT = parameter_event()
TWIST = st.builds(ros.Twist, st.builds(ros.Vector3, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT),
                  st.builds(ros.Vector3, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT))
SAMPLES = st.one_of(
    st.tuples(st.just(odom_topic('r')), odometry_sample()),
    st.tuples(st.just('/r/cmd_vel'), TWIST),
    st.tuples(st.just(status_topic('r')), DIAGNOSTIC),
    st.tuples(st.just(EVENTS_TOPIC), DIAGNOSTIC),
    st.tuples(st.just(FLEET_STATUS_TOPIC), DIAGNOSTIC),
    st.tuples(st.just(parameter_topic('r')), EVENT),
    st.tuples(st.just(CLOCK_TOPIC), st.builds(ros.Clock, time_msg())),
    st.tuples(st.just(RESET_TOPIC), odometry_sample(st.one_of(
        TEXT, st.sampled_from(['robot_1/base_link', 'robot_2/base_link', '/base_link'])))))


@FUZZ
@given(sample=SAMPLES, now=st.floats(0.0, 1e6))
def test_every_decode_returns_a_message_or_raises_value_error(sample, now):
    topic, msg = sample
    try:
        channels.channel(topic).decode(over_the_wire(msg), now)
    except ValueError:
        assert not topic.endswith(('/odom', '/cmd_vel'))
        assert topic not in (CLOCK_TOPIC, RESET_TOPIC)


@settings(FUZZ, max_examples=60)
@given(samples=st.lists(odometry_sample(st.sampled_from(
    ['robot_1/base_link', 'robot_2/base_link', 'robot_3/base_link', '', 'x' * 5000])),
    max_size=8))
def test_decoded_resets_move_robots_only_to_valid_poses_or_are_counted(samples):
    sim = SimulatorLogic({'robots': ['robot_1', 'robot_2'],
                          'initial_poses': [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]})
    handler = sim.subscriptions()[RESET_TOPIC]
    for k, msg in enumerate(samples):
        before, refused = sim.fleet.poses.copy(), sum(sim.rejected.values())
        out = handler(channels.channel(RESET_TOPIC).decode(over_the_wire(msg), float(k)),
                      float(k))
        moved = np.flatnonzero((sim.fleet.poses != before).any(axis=1))
        if out:                                   # applied: that robot, announced
            assert out[0][1].reset[0] in ('robot_1', 'robot_2')
            assert set(moved) <= {sim.fleet.names.index(out[0][1].reset[0])}
            assert sum(sim.rejected.values()) == refused
        else:                                     # refused: counted, nothing moved
            assert sum(sim.rejected.values()) == refused + 1 and not len(moved)
        assert np.isfinite(sim.fleet.poses).all()
        assert not sim.fleet.wall_violations() and not sim.fleet.collisions()[0]


@settings(FUZZ, max_examples=40)
@given(samples=st.lists(st.one_of(st.tuples(st.just(odom_topic('r')),
                                            odometry_sample(st.text(max_size=5))),
                                  st.tuples(st.just(parameter_topic('r')),
                                            parameter_event(st.text(max_size=5)))),
                        max_size=10))
def test_decoded_samples_never_break_the_controller(samples):
    ctl = ControllerLogic({'robot_name': 'r', 'qp.solver': 'exact'})
    handlers = ctl.subscriptions()
    for k, (topic, msg) in enumerate(samples):
        try:
            message = channels.channel(topic).decode(over_the_wire(msg), float(k))
        except ValueError:
            continue
        # the odometry trigger steps on the own odometry; the timer stops a robot without any
        out = handlers[topic](message, float(k)) + ctl.timer_callback(float(k))
        commands = [m for t, m in out if t == cmd_vel_topic('r')]
        statuses = [m for t, m in out if t == status_topic('r')]
        assert commands and len(statuses) == len(commands)
        for cmd in commands:
            assert math.isfinite(cmd.v) and abs(cmd.v) + 0.055 * abs(cmd.omega) <= 0.2
        assert statuses[-1].rejected_inputs == sum(ctl.rejected.values())
    assert ctl.params['safety.distance'] == 0.2


class Sink:
    """A logic that takes the controller status topic and keeps what decodes."""

    def __init__(self):
        self.heard = []

    def subscriptions(self):
        return {status_topic('r'): self.callback}

    def timers(self):
        return []

    def callback(self, msg, now):
        self.heard.append(msg)
        return []


def test_a_sample_that_does_not_decode_is_counted_logged_and_dropped():
    sink, logged = Sink(), []
    node = runtime.DdsNode(sink, participant.open_participant(loopback=True), log=logged.append)
    try:
        ch = channels.channel(status_topic('r'))
        garbage = ros.DiagnosticStatus(values=[ros.KeyValue('upsilon', 'not a number')])
        for _ in range(12):
            node.deliver(status_topic('r'), ch, sink.callback, over_the_wire(garbage))
        assert node.decode_errors == {status_topic('r'): 12} and sink.heard == []
        # the 1st and the 10th are logged, as rejected inputs are
        assert len(logged) == 2 and '(1 so far)' in logged[0] and '(10 so far)' in logged[1]
    finally:
        node.close()
