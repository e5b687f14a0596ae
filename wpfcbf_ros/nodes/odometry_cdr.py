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
The few fields of a serialized nav_msgs/Odometry that a controller reads, without a message object.

A node that subscribes to its neighbours' odometry receives every robot's pose at every step;
rclpy would build a full ``Odometry`` (two strings, two 36-double covariances) for each. With a
raw subscription (``raw=True``) the callback gets the message as the middleware delivers it,
CDR (XCDR1) with its 4-byte encapsulation header, and :func:`read_odometry_cdr` reads the
stamp, the planar pose and velocity straight out of it.

CDR lays the fields out in ``.msg`` order, each aligned to its own size (at most 8) from the end
of the encapsulation header: ``int32 sec, uint32 nanosec``, the frame id (``uint32`` length with
its NUL, then the bytes), the child frame id, then doubles: position (3), orientation (4),
pose covariance (36), linear (3) and angular (3) velocity, twist covariance (36).
:func:`read_fleet_poses_cdr` reads the geometry_msgs/PoseArray of ``/fleet/poses`` likewise.
"""

import struct
from typing import Tuple

from wpfcbf_ros.nodes.messages import FleetPoses, Odometry
from wpfcbf_ros.nodes.wire import planar_odometry

__all__ = ['read_fleet_poses_cdr', 'read_odometry_cdr', 'read_stamp_cdr']

_HEADER = 4                              # the encapsulation header before the payload
#: Byte order of the encapsulations of a final type in XCDR1: CDR_LE and CDR_BE.
_ORDER = {b'\x00\x01': '<', b'\x00\x00': '>'}
_TWIST_FROM_POSE = (3 + 4 + 36) * 8      # bytes from the position to the linear velocity
_SIZE_AFTER_POSE = (3 + 4 + 36 + 3 + 3 + 36) * 8
_STRUCTS = {order: (struct.Struct(f'{order}iI'), struct.Struct(f'{order}I'),
                    struct.Struct(f'{order}7d'), struct.Struct(f'{order}d'))
            for order in '<>'}


def _string_end(data: bytes, offset: int, length_struct: struct.Struct) -> int:
    """Return the offset after the CDR string that starts at the aligned ``offset``."""
    (length,) = length_struct.unpack_from(data, offset)
    end = offset + 4 + length
    if length == 0 or end > len(data):
        raise ValueError(f'a string of {length} bytes at offset {offset} does not fit a '
                         f'message of {len(data)} bytes')
    return end


def _align(offset: int, size: int) -> int:
    """Return ``offset`` (from the start of the message) aligned to ``size`` in the payload."""
    return _HEADER + (offset - _HEADER + size - 1) // size * size


def _read_header(data: bytes, type_name: str) -> Tuple[str, float, int]:
    """Return the byte order, the stamp (s) and the offset past the frame id of a message."""
    order = _ORDER.get(bytes(data[:2]))
    if order is None:
        raise ValueError(f'not CDR: encapsulation {bytes(data[:2])!r}')
    if len(data) < _HEADER + 16:
        raise ValueError(f'{len(data)} bytes is too short for {type_name}')
    stamp_struct, length_struct = _STRUCTS[order][:2]
    sec, nanosec = stamp_struct.unpack_from(data, _HEADER)
    return order, sec + 1e-9 * nanosec, _string_end(data, _HEADER + 8, length_struct)


def read_stamp_cdr(data: bytes) -> float:
    """
    Return the header stamp (s) of a serialized message that begins with a std_msgs/Header.

    Raises
    ------
    ValueError
        The bytes are not CDR, or too short for a header.

    """
    return _read_header(data, 'a message with a header')[1]


def read_odometry_cdr(data: bytes) -> Odometry:
    """
    Return the planar odometry of a serialized nav_msgs/Odometry (CDR, with its header).

    As :func:`wpfcbf_ros.nodes.wire.read_odometry` reads a message object: stamp, x, y, the yaw
    of the quaternion and its length, the linear and angular velocity; non-finite values are
    passed on as they are, for the receiver to reject.

    Raises
    ------
    ValueError
        The bytes are not a whole CDR nav_msgs/Odometry (unknown encapsulation, too short, a
        string that runs past the end).

    """
    order, stamp, offset = _read_header(data, 'nav_msgs/Odometry')
    _, length_struct, pose_struct, double_struct = _STRUCTS[order]
    offset = _string_end(data, _align(offset, 4), length_struct)
    pose = _align(offset, 8)
    if pose + _SIZE_AFTER_POSE > len(data):
        raise ValueError(f'{len(data)} bytes is too short for nav_msgs/Odometry')
    x, y, _, qx, qy, qz, qw = pose_struct.unpack_from(data, pose)
    (v,) = double_struct.unpack_from(data, pose + _TWIST_FROM_POSE)
    (omega,) = double_struct.unpack_from(data, pose + _TWIST_FROM_POSE + 40)
    return planar_odometry(stamp, x, y, qx, qy, qz, qw, v, omega)


def read_fleet_poses_cdr(data: bytes) -> FleetPoses:
    """
    Return the poses of a serialized geometry_msgs/PoseArray (CDR, with its header).

    The header (stamp, frame id), the number of poses, then 7 doubles a pose (position,
    orientation), aligned to 8. Each pose is read as :func:`read_odometry_cdr` reads one.

    Raises
    ------
    ValueError
        The bytes are not a whole CDR geometry_msgs/PoseArray.

    """
    order, stamp, offset = _read_header(data, 'geometry_msgs/PoseArray')
    length_struct = _STRUCTS[order][1]
    count_at = _align(offset, 4)
    if count_at + 4 > len(data):
        raise ValueError(f'{len(data)} bytes is too short for geometry_msgs/PoseArray')
    (count,) = length_struct.unpack_from(data, count_at)
    start = _align(count_at + 4, 8) if count else count_at + 4
    if start + 56 * count > len(data):
        raise ValueError(f'{len(data)} bytes is too short for {count} poses')
    values = struct.unpack_from(f'{order}{7 * count}d', data, start)
    poses = []
    for i in range(0, 7 * count, 7):
        x, y, _, qx, qy, qz, qw = values[i:i + 7]
        poses.append(planar_odometry(stamp, x, y, qx, qy, qz, qw))
    return FleetPoses(stamp, tuple(poses))
