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
The topic table with rclpy: its message classes, its QoS profiles, and the TF of a pose.

The codecs are the table's (:mod:`wpfcbf_ros.nodes.topics`); :data:`RCLPY_MESSAGES` gives them
rclpy's generated classes, looked up by their ROS name.
"""

import functools
import importlib
from typing import Any

from geometry_msgs.msg import TransformStamped  # type: ignore[import-untyped]
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from wpfcbf_ros.core.angles import quaternion_from_yaw
from wpfcbf_ros.nodes.messages import Odometry
from wpfcbf_ros.nodes.topics import Qos, route
from wpfcbf_ros.nodes.wire import base_frame, MessageLibrary, ODOM_FRAME, set_stamp

__all__ = ['RCLPY_MESSAGES', 'describe_qos', 'from_ros', 'message_class', 'qos_profile',
           'to_ros', 'transform_msg']


@functools.cache
def message_class(ros_type: str) -> type:
    """Return rclpy's class of a ROS 2 type named as ``nav_msgs/msg/Odometry``."""
    package, kind, name = ros_type.split('/')
    return getattr(importlib.import_module(f'{package}.{kind}'), name)


def _new(ros_type: str) -> Any:
    return message_class(ros_type)()


#: rclpy's message classes as a message library of the topic table's codecs.
RCLPY_MESSAGES = MessageLibrary(new=_new, byte=lambda value: bytes([value]))


def qos_profile(qos: Qos) -> QoSProfile:
    """Return the rclpy QoS profile of one of the table's (KEEP_LAST, VOLATILE)."""
    return QoSProfile(depth=qos.depth, reliability=ReliabilityPolicy.RELIABLE if qos.reliable
                      else ReliabilityPolicy.BEST_EFFORT)


#: A QoS duration this long or longer (ns) is unset: infinite.
_UNSET_DURATION = 10 ** 18


def describe_qos(profile: QoSProfile) -> str:
    """
    Return an rclpy QoS profile as the logs say it: ``best effort, keep last 5, volatile``.

    A deadline, a lifespan or a liveliness lease is named only when it is set (the graph gives
    an unset one as about 2^31 s or more); a policy the graph does not report is left out.
    """
    history = f'keep last {profile.depth}' if profile.history == HistoryPolicy.KEEP_LAST \
        else profile.history.name.lower().replace('_', ' ')
    parts = [name for name in (profile.reliability.name.lower().replace('_', ' '), history,
                               profile.durability.name.lower().replace('_', ' '))
             if name != 'unknown']     # the graph does not report a peer's history
    for name in ('deadline', 'lifespan', 'liveliness_lease_duration'):
        duration = getattr(profile, name)
        if 0 < duration.nanoseconds < _UNSET_DURATION:
            parts.append(f'{name.replace("_", " ")} {duration.nanoseconds * 1e-9:g} s')
    return ', '.join(parts)


def to_ros(topic: str, message: Any, stamped: bool = False) -> Any:
    """Return the rclpy message of a node logic's message on ``topic``."""
    return route(topic).encoder(RCLPY_MESSAGES, stamped)(message)


def from_ros(topic: str, msg: Any, now: float) -> Any:
    """Return the node logic's message of an rclpy message on ``topic``, received at ``now``."""
    return route(topic).decode(msg, now)


def transform_msg(odom: Odometry, robot: str) -> TransformStamped:
    """Return the TF odom -> ``<robot>/base_link`` of a pose, stamped with its time."""
    t = TransformStamped()
    set_stamp(t.header.stamp, odom.stamp)
    t.header.frame_id = ODOM_FRAME
    t.child_frame_id = base_frame(robot)
    t.transform.translation.x = odom.x
    t.transform.translation.y = odom.y
    q = t.transform.rotation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(odom.phi)
    return t
