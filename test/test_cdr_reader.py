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

"""The raw odometry, pose-array and diagnostic decoders against rclpy's serialization."""

import dataclasses
import math
import struct

from hypothesis import given, settings, strategies as st
import pytest

from ros_support import require_rclpy
from wpfcbf_ros.nodes.cdr_reader import (read_diagnostic_pairs_cdr, read_fleet_poses_cdr,
                                         read_odometry_cdr, read_stamp_cdr, read_twist_cdr)
from wpfcbf_ros.nodes.wire import read_odometry, read_pose

require_rclpy()
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue  # noqa: E402
from geometry_msgs.msg import Pose, PoseArray, Twist  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.serialization import serialize_message  # noqa: E402

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
frames = st.text(alphabet=st.characters(min_codepoint=32, max_codepoint=126), max_size=21)


def _message(frame, child, sec, nanosec, values):
    msg = Odometry()
    msg.header.frame_id, msg.child_frame_id = frame, child
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z, q.x, q.y, q.z, q.w, vx, wz = values
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = vx, wz
    msg.twist.twist.linear.y = msg.twist.twist.angular.y = 7.0     # fields around the read ones
    msg.pose.covariance[35] = msg.twist.covariance[0] = 9.0
    return msg


def _same(a, b):
    return all(x == y or (math.isnan(x) and math.isnan(y))
               for x, y in zip(dataclasses.astuple(a), dataclasses.astuple(b), strict=True))


@settings(max_examples=300, deadline=None)
@given(frame=frames, child=frames, sec=st.integers(0, 2 ** 31 - 1),
       nanosec=st.integers(0, 999_999_999), values=st.tuples(*[floats] * 9))
def test_the_decoder_reads_what_rclpy_serializes(frame, child, sec, nanosec, values):
    msg = _message(frame, child, sec, nanosec, values)
    assert _same(read_odometry_cdr(serialize_message(msg)), read_odometry(msg))


@pytest.mark.parametrize('reader', [read_odometry_cdr, read_fleet_poses_cdr, read_stamp_cdr,
                                    read_diagnostic_pairs_cdr, read_twist_cdr])
@given(data=st.binary(max_size=800))
def test_any_bytes_decode_or_raise_value_error(reader, data):
    try:
        reader(data)
    except ValueError:
        pass


@pytest.mark.parametrize('cut', [0, 3, 4, 11, 20, 40, 100, 300, 700])
def test_a_truncated_message_is_refused(cut):
    data = serialize_message(_message('odom', 'robot_1/base_link', 1, 2, (0.1,) * 9))
    with pytest.raises(ValueError):
        read_odometry_cdr(data[:min(cut, len(data) - 1)])


def _pose_array(frame, sec, nanosec, poses):
    msg = PoseArray()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    for values in poses:
        pose = Pose()
        p, q = pose.position, pose.orientation
        p.x, p.y, p.z, q.x, q.y, q.z, q.w = values
        msg.poses.append(pose)
    return msg


@settings(max_examples=200, deadline=None)
@given(frame=frames, sec=st.integers(0, 2 ** 31 - 1), nanosec=st.integers(0, 999_999_999),
       poses=st.lists(st.tuples(*[floats] * 7), max_size=25))
def test_the_pose_array_decoder_reads_what_rclpy_serializes(frame, sec, nanosec, poses):
    msg = _pose_array(frame, sec, nanosec, poses)
    read = read_fleet_poses_cdr(serialize_message(msg))
    stamp = sec + 1e-9 * nanosec
    assert read.stamp == stamp and len(read.poses) == len(poses)
    for got, pose in zip(read.poses, msg.poses, strict=True):
        assert _same(got, read_pose(pose, stamp))


@pytest.mark.parametrize('cut', [0, 3, 4, 11, 20, 40, 100])
def test_a_truncated_pose_array_is_refused(cut):
    data = serialize_message(_pose_array('odom', 1, 2, [(0.1,) * 7] * 2))
    with pytest.raises(ValueError):
        read_fleet_poses_cdr(data[:min(cut, len(data) - 1)])


@settings(max_examples=100, deadline=None)
@given(frame=frames, sec=st.integers(0, 2 ** 31 - 1), nanosec=st.integers(0, 999_999_999))
def test_the_stamp_of_either_message_is_read_alone(frame, sec, nanosec):
    for msg in (_message(frame, 'robot_1/base_link', sec, nanosec, (0.1,) * 9),
                _pose_array(frame, sec, nanosec, [(0.1,) * 7])):
        assert read_stamp_cdr(serialize_message(msg)) == sec + 1e-9 * nanosec


#: Any unicode but NUL, which ends a C string: a status's reason is free text.
texts = st.text(alphabet=st.characters(codec='utf-8', exclude_characters='\x00'), max_size=30)


def _status(level, name, message, hardware_id, pairs):
    msg = DiagnosticStatus(level=bytes((level,)), name=name, message=message,
                           hardware_id=hardware_id)
    msg.values = [KeyValue(key=key, value=value) for key, value in pairs]
    return msg


@settings(max_examples=200, deadline=None)
@given(level=st.integers(0, 3), name=texts, message=texts, hardware_id=texts,
       pairs=st.lists(st.tuples(texts, texts), max_size=20))
def test_the_diagnostic_decoder_reads_the_pairs_rclpy_serializes(level, name, message,
                                                                 hardware_id, pairs):
    msg = _status(level, name, message, hardware_id, pairs)
    assert read_diagnostic_pairs_cdr(serialize_message(msg)) == pairs


def test_a_truncated_diagnostic_status_is_refused():
    data = serialize_message(_status(1, 'robot_1', 'optimal', '', [('stage', 'nominal')] * 3))
    for cut in range(len(data)):
        with pytest.raises(ValueError):
            read_diagnostic_pairs_cdr(data[:cut])


def test_a_string_that_is_not_utf8_is_refused():
    data = bytearray(serialize_message(_status(0, 'n', 'm', '', [('key', 'ab')])))
    data[-3] = 0xff              # the value's first byte
    with pytest.raises(ValueError):
        read_diagnostic_pairs_cdr(bytes(data))


def test_odometry_that_ends_with_its_frame_id_is_refused():
    # the child frame id's length would be read past the end
    data = b'\x00\x01\x00\x00' + struct.pack('<iII', 1, 2, 4) + b'odo\x00'
    with pytest.raises(ValueError):
        read_odometry_cdr(data)


@settings(max_examples=200, deadline=None)
@given(values=st.tuples(*[floats] * 6))
def test_the_twist_decoder_reads_what_rclpy_serializes(values):
    msg = Twist()
    (msg.linear.x, msg.linear.y, msg.linear.z,
     msg.angular.x, msg.angular.y, msg.angular.z) = values
    got = read_twist_cdr(serialize_message(msg))
    assert all(a == b or (math.isnan(a) and math.isnan(b))
               for a, b in zip(got, (values[0], values[5]), strict=True))


def test_a_truncated_twist_is_refused():
    data = serialize_message(Twist())
    for cut in range(len(data)):
        with pytest.raises(ValueError):
            read_twist_cdr(data[:cut])
