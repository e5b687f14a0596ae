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
The node logic's messages in and out of ROS message objects, whichever library made them.

The functions read and fill attributes named as in the ``.msg`` definitions, so the same code
serves rclpy's generated classes (the rclpy shell), the Cyclone DDS mirrors (``wpfcbf_ros.dds``)
and rosbags' Jazzy types (bags). What differs between those libraries is in a
:class:`MessageLibrary`. The topic table (:mod:`~wpfcbf_ros.nodes.topics`) puts these pieces
together into one codec per topic.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Sequence, Tuple

from wpfcbf_ros.core.angles import quaternion_from_yaw, yaw_from_quaternion
from wpfcbf_ros.nodes.messages import Marker, MARKER_KINDS, Odometry, PoseReset, Velocity

__all__ = ['ODOM_FRAME', 'MessageLibrary', 'base_frame', 'fill_marker', 'fill_odometry',
           'fill_parameter_value', 'fill_pose', 'fill_pose_reset', 'fill_twist',
           'planar_odometry', 'read_marker', 'read_odometry', 'read_parameter_value', 'read_pose',
           'read_pose_reset', 'read_velocity', 'seconds_to_stamp', 'set_stamp',
           'stamp_to_seconds']

_KIND_NAMES = {code: name for name, code in MARKER_KINDS.items()}

#: The world frame of odometry (REP 105).
ODOM_FRAME = 'odom'


#: rcl_interfaces/msg/ParameterType codes, fields and element kinds, by Python type (bool first).
_PARAMETER_TYPES = ((bool, 1, 'bool_value', 'bool'), (int, 2, 'integer_value', 'int64'),
                    (float, 3, 'double_value', 'float64'), (str, 4, 'string_value', 'string'))
#: The array field of each array ParameterType code (a scalar's code + 5).
_ARRAY_FIELDS = {6: 'bool_array_value', 7: 'integer_array_value', 8: 'double_array_value',
                 9: 'string_array_value'}


def _as_list(values: Sequence[Any], kind: str) -> Any:
    return list(values)


@dataclass(frozen=True)
class MessageLibrary:
    """
    How one transport makes ROS message objects: rclpy's classes, the DDS mirrors, rosbags'.

    ``new(ros_type)`` returns a message of that type (``nav_msgs/msg/Odometry``) with every
    field at its default; ``byte(value)`` a ROS ``byte`` (rclpy takes ``bytes``, the others an
    int); ``numbers(values, kind)`` a sequence of ROS numbers of ``kind`` (``bool``, ``int64``,
    ``float64``; rosbags takes numpy arrays, the others lists).
    """

    new: Callable[[str], Any]
    byte: Callable[[int], Any] = int
    numbers: Callable[[Sequence[Any], str], Any] = _as_list


def base_frame(robot: str) -> str:
    """Return the body frame of ``robot`` (REP 105 with a robot prefix)."""
    return f'{robot}/base_link'


def seconds_to_stamp(seconds: float) -> Tuple[int, int]:
    """Return builtin_interfaces/Time ``(sec, nanosec)`` of a time in seconds (>= 0)."""
    total = round(seconds * 1e9)
    return total // 1_000_000_000, total % 1_000_000_000


def set_stamp(stamp: Any, seconds: float) -> None:
    """Set a builtin_interfaces/Time to a time in seconds (a negative time is set to 0)."""
    stamp.sec, stamp.nanosec = seconds_to_stamp(max(seconds, 0.0))


def stamp_to_seconds(stamp: Any) -> float:
    """Return the seconds of a builtin_interfaces/Time."""
    return stamp.sec + 1e-9 * stamp.nanosec


def fill_odometry(msg: Any, odom: Odometry, robot: str) -> Any:
    """Fill a nav_msgs/Odometry (frame ``odom``, child ``<robot>/base_link``); return it."""
    msg.header.frame_id = ODOM_FRAME
    msg.child_frame_id = base_frame(robot)
    fill_pose(msg.pose.pose, odom)
    msg.twist.twist.linear.x = odom.v
    msg.twist.twist.angular.z = odom.omega
    return msg


def fill_pose(msg: Any, odom: Odometry) -> Any:
    """Fill a geometry_msgs/Pose with a planar pose; return it."""
    msg.position.x = odom.x
    msg.position.y = odom.y
    q = msg.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(odom.phi)
    return msg


def planar_odometry(stamp: float, x: float, y: float, qx: float, qy: float, qz: float,
                    qw: float, v: float = 0.0, omega: float = 0.0) -> Odometry:
    """
    Return the planar odometry of a position and an orientation quaternion.

    The yaw comes from the quaternion, and the quaternion's length goes with it; a
    non-finite field stays non-finite, and a zero or non-unit quaternion is passed on as it is,
    for the receiver to reject (it never raises).
    """
    return Odometry(stamp, x, y, yaw_from_quaternion(qx, qy, qz, qw), v, omega,
                    math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw))


def read_pose(msg: Any, stamp: float) -> Odometry:
    """Return the planar pose of a geometry_msgs/Pose at ``stamp`` (:func:`planar_odometry`)."""
    q, p = msg.orientation, msg.position
    return planar_odometry(stamp, p.x, p.y, q.x, q.y, q.z, q.w)


def read_odometry(msg: Any) -> Odometry:
    """Return the planar pose and velocity of a nav_msgs/Odometry, stamped by its header."""
    q, p = msg.pose.pose.orientation, msg.pose.pose.position
    return planar_odometry(stamp_to_seconds(msg.header.stamp), p.x, p.y, q.x, q.y, q.z, q.w,
                           msg.twist.twist.linear.x, msg.twist.twist.angular.z)


def fill_pose_reset(msg: Any, reset: PoseReset) -> Any:
    """Fill a nav_msgs/Odometry with a pose to set: child ``<robot>/base_link``, at rest."""
    return fill_odometry(msg, Odometry(reset.stamp, reset.x, reset.y, reset.phi), reset.robot)


def read_pose_reset(msg: Any) -> PoseReset:
    """
    Return the pose to set of a nav_msgs/Odometry on ``/unicycle_sim/set_pose``.

    The robot is named by ``child_frame_id`` (``<robot>/base_link``); any other child frame is
    passed on whole as the robot's name, for the simulator to refuse as unknown. Like
    :func:`read_odometry`, it never raises.
    """
    child = str(msg.child_frame_id)
    suffix = base_frame('')
    robot = child[:-len(suffix)] if child.endswith(suffix) and len(child) > len(suffix) \
        else child
    odom = read_odometry(msg)
    return PoseReset(odom.stamp, robot, odom.x, odom.y, odom.phi, odom.quaternion_norm)


def fill_twist(twist: Any, cmd: Velocity) -> Any:
    """Fill a geometry_msgs/Twist with a command; a non-finite command becomes zero."""
    v, w = cmd.v, cmd.omega
    if not (math.isfinite(v) and math.isfinite(w)):
        v, w = 0.0, 0.0
    twist.linear.x = v
    twist.angular.z = w
    return twist


def read_velocity(msg: Any, now: float) -> Velocity:
    """Return the command of a geometry_msgs/Twist or TwistStamped, received at ``now``."""
    twist = msg.twist if hasattr(msg, 'header') else msg
    return Velocity(now, twist.linear.x, twist.angular.z)


def fill_marker(msg: Any, marker: Marker, point: Callable[[float, float], Any]) -> Any:
    """
    Fill a visualization_msgs/Marker (frame ``odom``, action ADD, no lifetime); return it.

    ``point(x, y)`` makes a geometry_msgs/Point of the message's library; the stamp is left to
    the transport.
    """
    msg.header.frame_id = ODOM_FRAME
    msg.ns = marker.ns
    msg.id = marker.id
    msg.type = MARKER_KINDS[marker.kind]
    msg.action = 0
    msg.pose.position.x = marker.x
    msg.pose.position.y = marker.y
    q = msg.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(marker.yaw)
    msg.scale.x, msg.scale.y, msg.scale.z = marker.scale
    c = msg.color
    c.r, c.g, c.b, c.a = marker.color
    msg.points = [point(x, y) for x, y in marker.points]
    msg.text = marker.text
    return msg


def read_marker(msg: Any) -> Marker:
    """
    Return the planar marker of a visualization_msgs/Marker of one of the kinds we draw.

    Raises
    ------
    ValueError
        A marker type that :data:`MARKER_KINDS` does not name.

    """
    kind = _KIND_NAMES.get(int(msg.type))
    if kind is None:
        raise ValueError(f'marker {msg.ns}/{msg.id}: type {msg.type} is none of '
                         f'{sorted(MARKER_KINDS)}')
    q = msg.pose.orientation
    return Marker(msg.ns, int(msg.id), kind, float(msg.pose.position.x),
                  float(msg.pose.position.y), yaw_from_quaternion(q.x, q.y, q.z, q.w),
                  (float(msg.scale.x), float(msg.scale.y), float(msg.scale.z)),
                  (float(msg.color.r), float(msg.color.g), float(msg.color.b),
                   float(msg.color.a)),
                  tuple((float(p.x), float(p.y)) for p in msg.points), str(msg.text))


def fill_parameter_value(msg: Any, value: Any, library: MessageLibrary) -> Any:
    """
    Fill an rcl_interfaces/ParameterValue with a Python value, typed as rclpy types it; return it.

    Raises
    ------
    TypeError
        A value of no ROS parameter type (names the type).

    """
    for kind, code, field, _ in _PARAMETER_TYPES:
        if isinstance(value, kind):
            msg.type = code
            setattr(msg, field, value)
            return msg
    if isinstance(value, (list, tuple)) and value:
        for kind, code, _, element in _PARAMETER_TYPES:
            if all(isinstance(v, kind) and (kind is bool or not isinstance(v, bool))
                   for v in value):
                msg.type = code + 5
                setattr(msg, _ARRAY_FIELDS[code + 5],
                        list(value) if kind is str else library.numbers(value, element))
                return msg
    raise TypeError(f'no ROS parameter type for {value!r} ({type(value).__name__})')


def read_parameter_value(msg: Any) -> Any:
    """
    Return the Python value of an rcl_interfaces/ParameterValue (an array as a tuple).

    Raises
    ------
    ValueError
        A type that no parameter of the nodes has (unset, or a byte array).

    """
    if msg.type in _ARRAY_FIELDS:
        return tuple(v.item() if hasattr(v, 'item') else v
                     for v in getattr(msg, _ARRAY_FIELDS[msg.type]))
    for _, code, field, _ in _PARAMETER_TYPES:
        if msg.type == code:
            return getattr(msg, field)
    raise ValueError(f'parameter type {msg.type} is not supported')
