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
The topic table: names route back to their entry, and one codec serves every library.

rosbags (bags), the Cyclone DDS mirrors and rclpy each make their own message objects; the
table's codec must give the same messages from all three: the same CDR bytes (DDS and rosbags),
and the same node logic's message read back from what any of them wrote.
"""

import pytest

from dds_support import require
from ros_support import require_rclpy

from wpfcbf_ros.nodes import topics
from wpfcbf_ros.nodes.diagnostics import DiagnosticRecord, DiagnosticReport, ERROR, OK
from wpfcbf_ros.nodes.messages import (Admission, Clock, ControllerStatus, FleetEvents,
                                       FleetPoses, FleetStatus, Marker, MarkerArray, Odometry,
                                       ParameterChange, PoseReset, Velocity)

MESSAGES = [
    ('/robot_1/odom', Odometry(12.345678901, 0.78, -0.56, -1.54, 0.12, -0.4)),
    ('/fleet/poses', FleetPoses(12.5, (Odometry(12.5, 0.78, -0.56, -1.54),
                                       Odometry(12.5, -0.2, 0.35, 2.9)))),
    ('/robot_2/cmd_vel', Velocity(3.0, 0.15, -1.2)),
    ('/robot_2/cmd_vel_nominal', Velocity(3.0, 0.1, 0.4)),
    ('/robot_1/fcbf_status', ControllerStatus(1.0, 'robot_1', 'stage1', -0.25, 3.5,
                                              'fcbf_relaxed', 0.01, 1.2e-4, 0.3, 'r', 'detour',
                                              4, ('robot_2',))),
    ('/robot_3/admission', Admission(7.0, 'robot_3', True, 0.1234567890123, -0.45, -1.0)),
    ('/robot_1/controller/parameter_requests',
     ParameterChange(4.0, (('stage', 'stage1'), ('barrier.mu1', 1.0),
                           ('deadlock.resolution', False), ('barrier.p', 4),
                           ('neighbours', ('robot_2', 'robot_3')),
                           ('arena.bounds', (-1.6, 1.6, -1.0, 1.0)), ('ids', (3, -2)),
                           ('flags', (True, False))),
                     '/robot_1/controller')),
    ('/clock', Clock(12.5)),
    ('/fleet/events', FleetEvents(2.0, (('robot_1', 'robot_2'),), ('robot_3',), (), 0.12,
                                  ('robot_4',))),
    ('/fleet/status', FleetStatus(3.0, (('robot_1', 'converged'), ('robot_2', 'nominal')),
                                  False, ('robot_2',), (('robot_2', 'robot_1'),))),
    ('/fleet/markers', MarkerArray(7.25, (
        Marker('boundary', 0, 'line_strip', scale=(0.01, 0.0, 0.0), color=(0.5, 0.25, 1.0, 1.0),
               points=((0.0, 0.1), (0.2, -0.3))),
        Marker('stage', 3, 'text', 0.4, -0.1, 0.0, (0.0, 0.0, 0.06), (0.0, 0.5, 0.0, 1.0),
               text='robot_4: converged')))),
    ('/unicycle_sim/set_pose', PoseReset(5.0, 'robot_2', 0.4, -0.3, 0.5)),
    ('/diagnostics', DiagnosticReport(9.5, (
        DiagnosticRecord(ERROR, '/robot_1/controller: control', 'own odometry stale', 'robot_1',
                         (('qp_status', 'stopped'), ('odometry_age', '0.512'))),
        DiagnosticRecord(OK, '/robot_2/controller: control', 'optimal, stage nominal',
                         'robot_2')))),
]
IDS = [topic for topic, _ in MESSAGES]


def test_every_topic_routes_back_to_its_entry_and_its_robot():
    for spec in topics.TOPICS:
        r = topics.route(spec.name('robot_7'))
        assert r.spec is spec
        assert r.robot == ('robot_7' if spec.per_robot else '')
    assert [spec.name('r') for spec in topics.TOPICS if spec.per_robot] == [
        topics.odom_topic('r'), topics.cmd_vel_topic('r'), topics.cmd_vel_nominal_topic('r'),
        topics.status_topic('r'),
        topics.admission_topic('r'), topics.parameter_topic('r')]
    for bad in ('/robot_1/scan', 'robot_1/odom', '//odom', '/odom', '/clock/x', ''):
        with pytest.raises(ValueError, match='not a topic of the wpfcbf_ros nodes'):
            topics.route(bad)


def test_the_table_covers_every_message_a_node_logic_sends():
    assert {type(message) for _, message in MESSAGES} == {spec.message for spec in topics.TOPICS}
    for topic, message in MESSAGES:
        assert isinstance(message, topics.route(topic).spec.message)


def _rosbags(topic, message, stamped):
    bag = require('wpfcbf_ros.runs.bag')
    r = topics.route(topic)
    msg = r.encoder(bag.ROSBAGS_MESSAGES, stamped)(message)
    data = bytes(bag.STORE.serialize_cdr(msg, r.ros_type(stamped)))
    return data, bag.decode(topic, msg, message.stamp)


@pytest.mark.parametrize('stamped', [False, True])
@pytest.mark.parametrize('topic, message', MESSAGES, ids=IDS)
def test_dds_writes_the_bytes_rosbags_writes_and_reads_them_back(topic, message, stamped):
    require('cyclonedds')
    channels = require('wpfcbf_ros.dds.channels')
    expected, decoded = _rosbags(topic, message, stamped)
    ch = channels.channel(topic, stamped)
    sample = ch.encode(message)
    assert sample.serialize() == expected
    assert ch.decode(type(sample).deserialize(expected), message.stamp) == decoded


@pytest.mark.parametrize('stamped', [False, True])
@pytest.mark.parametrize('topic, message', MESSAGES, ids=IDS)
def test_rclpy_makes_the_message_rosbags_writes_and_reads_it_back(topic, message, stamped):
    # rclpy's CDR leaves its padding bytes unset: its messages are compared field by field
    require_rclpy()
    from rclpy.serialization import deserialize_message  # noqa: PLC0415

    from wpfcbf_ros.ros.conversions import from_ros, message_class, to_ros  # noqa: PLC0415
    expected, decoded = _rosbags(topic, message, stamped)
    ours = to_ros(topic, message, stamped)
    theirs = deserialize_message(expected, message_class(topics.route(topic).ros_type(stamped)))
    assert ours == theirs
    assert from_ros(topic, ours, message.stamp) == from_ros(topic, theirs, message.stamp) == \
        decoded


def test_a_stamped_command_carries_its_robot_frame_and_its_time():
    bag = require('wpfcbf_ros.runs.bag')
    msg = topics.route('/robot_2/cmd_vel').encoder(bag.ROSBAGS_MESSAGES, True)(
        Velocity(1.5, 0.1, 0.2))
    assert msg.header.frame_id == 'robot_2/base_link'
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 500_000_000)
    assert (msg.twist.linear.x, msg.twist.angular.z) == (0.1, 0.2)


def test_poses_commands_and_diagnostic_statuses_are_read_from_their_serialized_bytes():
    assert [spec.pattern for spec in topics.TOPICS if spec.decode_cdr] == [
        '/{robot}/odom', '/fleet/poses', '/{robot}/cmd_vel', '/{robot}/cmd_vel_nominal',
        '/{robot}/fcbf_status', '/{robot}/admission', '/fleet/events', '/fleet/status']
    assert topics.route('/robot_1/odom').cdr_decoder() is topics.ODOM.decode_cdr
    assert topics.route('/robot_1/cmd_vel').cdr_decoder(True) is None


READ = [(topic, message) for topic, message in MESSAGES
        if topics.route(topic).spec.decode_cdr is not None]
READ += [('/robot_1/fcbf_status',
          ControllerStatus(0.5, 'robot_1', 'nominal', 0.0, 0.0, 'solved', 0.0, 0.0, 0.0, 'ü ✓'))]


@pytest.mark.parametrize('topic, message', READ, ids=[t for t, _ in READ])
def test_the_bytes_read_decode_to_what_the_message_decodes_to(topic, message):
    require_rclpy()
    from rclpy.serialization import serialize_message  # noqa: PLC0415

    from wpfcbf_ros.ros.conversions import from_ros, to_ros  # noqa: PLC0415
    msg = to_ros(topic, message)
    assert topics.route(topic).cdr_decoder()(serialize_message(msg), 99.0) == \
        from_ros(topic, msg, 99.0)


WRITTEN = [(topic, message) for topic, message in MESSAGES
           if topics.route(topic).spec.encode_cdr is not None]
WRITTEN += [('/robot_2/cmd_vel', Velocity(1.0, float('nan'), 0.3)),      # sent as zero
            ('/robot_1/odom', Odometry(-1.0, 0.0, 0.0, 3.0, 0.0, 0.0)),    # stamped 0
            ('/robot_1/fcbf_status', ControllerStatus(0.5, 'robot_1', 'nominal', 0.0, 0.0,
                                                      'solved', 0.0, 0.0, 0.0, 'ü ✓')),
            ('/fleet/markers', MarkerArray(0.0, ())),
            ('/fleet/markers', MarkerArray(3.5, (                     # no points, odd lengths
                Marker('robots', 1, 'arrow', 0.1, 0.2, -2.5, (0.1, 0.02, 0.03)),
                Marker('ab', 2, 'sphere', text='ü'),
                Marker('ab', 4, 'cylinder', scale=(0.5, 0.5, 0.01), color=(0.0, 0.5, 1.0, 0.25)),
                Marker('c', 7, 'line_strip', points=((1.0, 2.0),)))))]


def test_poses_commands_statuses_and_the_clock_are_written_as_bytes():
    assert {spec.pattern for spec in topics.TOPICS if spec.encode_cdr} == {
        '/{robot}/odom', '/fleet/poses', '/{robot}/cmd_vel', '/{robot}/fcbf_status',
        '/{robot}/admission', '/clock', '/fleet/events', '/fleet/status', '/fleet/markers'}
    assert topics.route('/robot_1/cmd_vel').cdr_encoder(True) is None


@pytest.mark.parametrize('topic, message', WRITTEN, ids=[t for t, _ in WRITTEN])
def test_the_bytes_written_are_those_rosbags_writes(topic, message):
    expected, _ = _rosbags(topic, message, False)
    assert topics.route(topic).cdr_encoder()(message) == expected


@pytest.mark.parametrize('topic, message', WRITTEN, ids=[t for t, _ in WRITTEN])
def test_rclpy_reads_the_bytes_written_as_the_message_it_makes(topic, message):
    require_rclpy()
    from rclpy.serialization import deserialize_message  # noqa: PLC0415

    from wpfcbf_ros.ros.conversions import message_class, to_ros  # noqa: PLC0415
    r = topics.route(topic)
    assert deserialize_message(r.cdr_encoder()(message), message_class(r.ros_type())) == \
        to_ros(topic, message)
