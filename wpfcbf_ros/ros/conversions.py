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

"""Conversions between ROS 2 messages and the node logic's messages (SPEC §8)."""

from typing import Sequence, Tuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import TransformStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry as OdometryMsg

from wpfcbf_ros.core.angles import quaternion_from_yaw, yaw_from_quaternion
from wpfcbf_ros.nodes.messages import Odometry, Velocity

__all__ = ['diagnostic', 'odometry_from_msg', 'odometry_msg', 'transform_msg', 'twist_msg',
           'velocity_from_msg']

ODOM_FRAME = 'odom'


def base_frame(robot: str) -> str:
    """Return the body frame of ``robot`` (REP 105 with a robot prefix)."""
    return f'{robot}/base_link'


def odometry_msg(odom: Odometry, robot: str, stamp: Time) -> OdometryMsg:
    """Return nav_msgs/Odometry in frame ``odom``, child ``<robot>/base_link``."""
    msg = OdometryMsg()
    msg.header.stamp = stamp
    msg.header.frame_id = ODOM_FRAME
    msg.child_frame_id = base_frame(robot)
    msg.pose.pose.position.x = odom.x
    msg.pose.pose.position.y = odom.y
    q = quaternion_from_yaw(odom.phi)
    msg.pose.pose.orientation.x, msg.pose.pose.orientation.y = q[0], q[1]
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = q[2], q[3]
    msg.twist.twist.linear.x = odom.v
    msg.twist.twist.angular.z = odom.omega
    return msg


def transform_msg(odom: Odometry, robot: str, stamp: Time) -> TransformStamped:
    """Return the TF odom -> ``<robot>/base_link`` of a pose."""
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = ODOM_FRAME
    t.child_frame_id = base_frame(robot)
    t.transform.translation.x = odom.x
    t.transform.translation.y = odom.y
    q = quaternion_from_yaw(odom.phi)
    t.transform.rotation.x, t.transform.rotation.y = q[0], q[1]
    t.transform.rotation.z, t.transform.rotation.w = q[2], q[3]
    return t


def odometry_from_msg(msg: OdometryMsg, now: float) -> Odometry:
    """Planar pose and velocity of nav_msgs/Odometry; yaw from the quaternion (SPEC §8)."""
    q = msg.pose.pose.orientation
    return Odometry(now, msg.pose.pose.position.x, msg.pose.pose.position.y,
                    yaw_from_quaternion(q.x, q.y, q.z, q.w), msg.twist.twist.linear.x,
                    msg.twist.twist.angular.z)


def twist_msg(cmd: Velocity, stamped: bool, stamp: Time, robot: str):
    """Return geometry_msgs/Twist, or TwistStamped (frame ``<robot>/base_link``)."""
    twist = Twist()
    twist.linear.x = cmd.v
    twist.angular.z = cmd.omega
    if not stamped:
        return twist
    msg = TwistStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = base_frame(robot)
    msg.twist = twist
    return msg


def velocity_from_msg(msg, now: float) -> Velocity:
    """Read Twist or TwistStamped."""
    twist = msg.twist if isinstance(msg, TwistStamped) else msg
    return Velocity(now, twist.linear.x, twist.angular.z)


def diagnostic(name: str, message: str, level: bytes,
               pairs: Sequence[Tuple[str, str]]) -> DiagnosticStatus:
    """Return a diagnostic_msgs/DiagnosticStatus with key/value pairs."""
    msg = DiagnosticStatus()
    msg.level = level
    msg.name = name
    msg.message = message
    msg.values = [KeyValue(key=k, value=v) for k, v in pairs]
    return msg
