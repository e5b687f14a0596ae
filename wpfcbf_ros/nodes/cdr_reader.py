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
The fields the nodes read of a serialized message, straight from its bytes (no message object).

A node that subscribes to its neighbours' odometry receives every robot's pose at every step;
rclpy would build a full ``Odometry`` (two strings, two 36-double covariances) for each, and a
supervisor a ``DiagnosticStatus`` with a ``KeyValue`` object per field for every status of
every robot. With a raw subscription (``raw=True``) the callback gets the message as the
middleware delivers it, CDR (XCDR1) with its 4-byte encapsulation header, and these functions
read what the node uses out of it: :func:`read_odometry_cdr` the stamp, the planar pose and
velocity of a nav_msgs/Odometry, :func:`read_fleet_poses_cdr` the poses of the
geometry_msgs/PoseArray of ``/fleet/poses``, :func:`read_twist_cdr` the command of a
geometry_msgs/Twist, :func:`read_diagnostic_pairs_cdr` the key/value pairs of a
diagnostic_msgs/DiagnosticStatus.

CDR lays the fields out in ``.msg`` order, each aligned to its own size (at most 8) from the end
of the encapsulation header. A string is a ``uint32`` length (its bytes and the NUL that ends
them), then the bytes; a sequence is a ``uint32`` count, then its elements. Odometry:
``int32 sec, uint32 nanosec``, the frame id, the child frame id, then doubles: position (3),
orientation (4), pose covariance (36), linear (3) and angular (3) velocity, twist covariance
(36). Twist: linear (3) and angular (3) velocity, doubles. DiagnosticStatus: ``byte level``,
the name, the message, the hardware id, then the sequence of ``KeyValue`` (a key and a value,
two strings).
"""

import struct
from typing import List, Tuple

from wpfcbf_ros.nodes.messages import FleetPoses, Odometry
from wpfcbf_ros.nodes.wire import planar_odometry

__all__ = ['read_diagnostic_pairs_cdr', 'read_fleet_poses_cdr', 'read_odometry_cdr',
           'read_stamp_cdr', 'read_twist_cdr']

_HEADER = 4                              # the encapsulation header before the payload
#: Byte order of the encapsulations of a final type in XCDR1: CDR_LE and CDR_BE.
_ORDER = {b'\x00\x01': '<', b'\x00\x00': '>'}
_TWIST_FROM_POSE = (3 + 4 + 36) * 8      # bytes from the position to the linear velocity
_SIZE_AFTER_POSE = (3 + 4 + 36 + 3 + 3 + 36) * 8
_STRUCTS = {order: (struct.Struct(f'{order}iI'), struct.Struct(f'{order}I'),
                    struct.Struct(f'{order}7d'), struct.Struct(f'{order}d'))
            for order in '<>'}
_TWIST = {order: struct.Struct(f'{order}6d') for order in '<>'}


def _string_end(data: bytes, offset: int, length_struct: struct.Struct) -> int:
    """Return the offset after the CDR string that starts at the aligned ``offset``."""
    if offset + 4 > len(data):
        raise ValueError(f'a message of {len(data)} bytes ends before its string at {offset}')
    (length,) = length_struct.unpack_from(data, offset)
    end = offset + 4 + length
    if length == 0 or end > len(data):
        raise ValueError(f'a string of {length} bytes at offset {offset} does not fit a '
                         f'message of {len(data)} bytes')
    return end


def _byte_order(data: bytes) -> str:
    """Return the struct byte order of a serialized message, from its encapsulation."""
    order = _ORDER.get(bytes(data[:2]))
    if order is None:
        raise ValueError(f'not CDR: encapsulation {bytes(data[:2])!r}')
    return order


def _align(offset: int, size: int) -> int:
    """Return ``offset`` (from the start of the message) aligned to ``size`` in the payload."""
    return _HEADER + (offset - _HEADER + size - 1) // size * size


def _read_header(data: bytes, type_name: str) -> Tuple[str, float, int]:
    """Return the byte order, the stamp (s) and the offset past the frame id of a message."""
    order = _byte_order(data)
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


def read_twist_cdr(data: bytes) -> Tuple[float, float]:
    """
    Return the linear x and angular z velocity of a serialized geometry_msgs/Twist (CDR).

    As :func:`wpfcbf_ros.nodes.wire.read_velocity` reads a message object; non-finite values
    are passed on as they are, for the receiver to judge.

    Raises
    ------
    ValueError
        The bytes are not a whole CDR geometry_msgs/Twist.

    """
    order = _byte_order(data)
    twist = _TWIST[order]
    if len(data) < _HEADER + twist.size:
        raise ValueError(f'{len(data)} bytes is too short for geometry_msgs/Twist')
    linear_x, _, _, _, _, angular_z = twist.unpack_from(data, _HEADER)
    return linear_x, angular_z


def read_diagnostic_pairs_cdr(data: bytes) -> List[Tuple[str, str]]:
    """
    Return the key/value pairs of a serialized diagnostic_msgs/DiagnosticStatus (CDR).

    The level, the name, the message and the hardware id are skipped: the nodes read a status
    from its pairs.

    Raises
    ------
    ValueError
        The bytes are not a whole CDR diagnostic_msgs/DiagnosticStatus, or a string is not
        UTF-8.

    """
    order = _byte_order(data)
    length_struct = _STRUCTS[order][1]
    offset = _HEADER + 1                 # past the level
    for _ in range(3):                   # name, message, hardware id
        offset = _string_end(data, _align(offset, 4), length_struct)
    count_at = _align(offset, 4)
    if count_at + 4 > len(data):
        raise ValueError(f'{len(data)} bytes is too short for diagnostic_msgs/DiagnosticStatus')
    (count,) = length_struct.unpack_from(data, count_at)
    # The strings inline (a status has some thirty): the header's 4 bytes keep a 4-aligned
    # offset from the payload's start 4-aligned from the data's.
    unpack, size, end, texts = length_struct.unpack_from, len(data), count_at + 4, []
    for _ in range(2 * count):
        start = (end + 3) & ~3
        if start + 4 > size:
            raise ValueError(f'{size} bytes is too short for {count} key/value pairs')
        (length,) = unpack(data, start)
        end = start + 4 + length
        if length == 0 or end > size:
            raise ValueError(f'a string of {length} bytes at offset {start} does not fit a '
                             f'message of {size} bytes')
        texts.append(str(data[start + 4:end - 1], 'utf-8'))
    return list(zip(texts[::2], texts[1::2], strict=True))
