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
The messages the nodes publish most, serialized without message objects.

rclpy publishes bytes as they are (``Publisher.publish`` of a serialized message): writing the
CDR here skips building an rclpy message (Odometry alone has two 36-double covariances) and
rclpy's conversion of it. The bytes are what rclpy serializes (XCDR1, little endian, with the
``CDR_LE`` encapsulation header), padding as zeros: every field in ``.msg`` order, aligned to
its own size (at most 8) from the end of the header; a string is its ``uint32`` length with the
NUL, its UTF-8 bytes and the NUL; a sequence its ``uint32`` count, then its elements.
"""

import math
import struct
from typing import Iterable, List

from wpfcbf_ros.core.angles import quaternion_from_yaw
from wpfcbf_ros.nodes.messages import FleetPoses, MARKER_KINDS, MarkerArray, Odometry, Velocity
from wpfcbf_ros.nodes.status_codec import Diagnostic
from wpfcbf_ros.nodes.wire import base_frame, ODOM_FRAME, seconds_to_stamp

__all__ = ['clock_cdr', 'diagnostic_cdr', 'fleet_poses_cdr', 'marker_array_cdr', 'odometry_cdr',
           'twist_cdr']

#: The encapsulation header of little-endian CDR (XCDR1, a final type).
CDR_LE = b'\x00\x01\x00\x00'
_U32 = struct.Struct('<I')
_STAMP = struct.Struct('<iI')
_TWIST = struct.Struct('<6d')
#: Pose (3 + 4), its covariance (36), twist (3 + 3) and its covariance (36) of an Odometry.
_ODOMETRY_TAIL = struct.Struct('<85d')
_ZEROS = (0.0,) * 36
#: The zeros that align a value to 2, 4 or 8 bytes, by their count.
_PADDING = tuple(bytes(n) for n in range(8))
#: A string's NUL and the zeros that align what follows to 4, by the string's length mod 4.
_NUL_THEN_PADDING = tuple(bytes(1 + (-n) % 4) for n in range(4))
_I32X3 = struct.Struct('<3i')
#: A marker's pose (position, quaternion) and scale.
_POSE_SCALE = struct.Struct('<10d')
#: A marker's colour, its lifetime (0: forever) and ``frame_locked`` (false).
_COLOR_LIFETIME = struct.Struct('<4fiI?')


class _Payload:
    """A little-endian CDR payload being written, each value aligned from the payload's start."""

    def __init__(self) -> None:
        self.chunks: List[bytes] = [CDR_LE]
        self.size = 0

    def put(self, data: bytes, align: int) -> None:
        pad = -self.size % align
        if pad:
            self.chunks.append(_PADDING[pad])
        self.chunks.append(data)
        self.size += pad + len(data)

    def count(self, n: int) -> None:
        """Write a length: a sequence's element count, or a string's bytes."""
        self.put(_U32.pack(n), 4)

    def string(self, text: str) -> None:
        self.strings((text,))

    def strings(self, texts: Iterable[str]) -> None:
        """
        Write strings one after the other: each its length, its bytes and the NUL.

        Each one's NUL comes with the padding that aligns the next length (a status writes
        dozens of strings: this is its hot loop); the last one's without.
        """
        pad = -self.size % 4
        chunks = self.chunks
        if pad:
            chunks.append(_PADDING[pad])
        start = len(chunks)
        add, pack, ends = chunks.append, _U32.pack, _NUL_THEN_PADDING
        for text in texts:
            data = text.encode()
            n = len(data) + 1
            add(pack(n))
            add(data)
            add(ends[n % 4])
        if len(chunks) > start:
            chunks[-1] = b'\x00'
        self.size += pad + sum(map(len, chunks[start:]))

    def data(self) -> bytes:
        return b''.join(self.chunks)


def _stamp(payload: _Payload, seconds: float) -> None:
    payload.put(_STAMP.pack(*seconds_to_stamp(max(seconds, 0.0))), 4)


def _header(payload: _Payload, seconds: float, frame_id: str) -> None:
    """Write a std_msgs/Header: its stamp, then its frame."""
    _stamp(payload, seconds)
    payload.string(frame_id)


def odometry_cdr(odom: Odometry, robot: str) -> bytes:
    """
    Return the nav_msgs/Odometry of ``robot``'s pose as the topic table encodes it.

    Frame ``odom``, child ``<robot>/base_link``, stamped with the pose's time; the planar pose
    and velocity, every other value zero.
    """
    payload = _Payload()
    _header(payload, odom.stamp, ODOM_FRAME)
    payload.string(base_frame(robot))
    qx, qy, qz, qw = quaternion_from_yaw(odom.phi)
    payload.put(_ODOMETRY_TAIL.pack(odom.x, odom.y, 0.0, qx, qy, qz, qw, *_ZEROS,
                                    odom.v, 0.0, 0.0, 0.0, 0.0, odom.omega, *_ZEROS), 8)
    return payload.data()


def fleet_poses_cdr(poses: FleetPoses) -> bytes:
    """Return the geometry_msgs/PoseArray of every robot's pose (frame ``odom``)."""
    payload = _Payload()
    _header(payload, poses.stamp, ODOM_FRAME)
    payload.count(len(poses.poses))
    values: List[float] = []
    for pose in poses.poses:
        values.extend((pose.x, pose.y, 0.0, *quaternion_from_yaw(pose.phi)))
    if values:
        payload.put(struct.pack(f'<{len(values)}d', *values), 8)
    return payload.data()


def twist_cdr(cmd: Velocity) -> bytes:
    """Return the geometry_msgs/Twist of a command (a non-finite command becomes zero)."""
    v, w = cmd.v, cmd.omega
    if not (math.isfinite(v) and math.isfinite(w)):
        v, w = 0.0, 0.0
    return CDR_LE + _TWIST.pack(v, 0.0, 0.0, 0.0, 0.0, w)


def clock_cdr(seconds: float) -> bytes:
    """Return the rosgraph_msgs/Clock of a time in seconds."""
    payload = _Payload()
    _stamp(payload, seconds)
    return payload.data()


def diagnostic_cdr(d: Diagnostic) -> bytes:
    """Return the diagnostic_msgs/DiagnosticStatus of a diagnostic (no hardware id)."""
    payload = _Payload()
    payload.put(bytes((d.level,)), 1)
    payload.strings((d.name, d.message, ''))
    payload.count(len(d.pairs))
    payload.strings(text for pair in d.pairs for text in pair)
    return payload.data()


def marker_array_cdr(markers: MarkerArray) -> bytes:
    """
    Return the visualization_msgs/MarkerArray of the supervisor's markers.

    Each marker as :func:`~wpfcbf_ros.nodes.wire.fill_marker` fills it: frame ``odom``, stamped
    with the array's time, action ADD, no lifetime; no per-point colours, texture or mesh.
    """
    payload = _Payload()
    payload.count(len(markers.markers))
    for marker in markers.markers:
        _header(payload, markers.stamp, ODOM_FRAME)
        payload.string(marker.ns)
        payload.put(_I32X3.pack(marker.id, MARKER_KINDS[marker.kind], 0), 4)
        payload.put(_POSE_SCALE.pack(marker.x, marker.y, 0.0, *quaternion_from_yaw(marker.yaw),
                                     *marker.scale), 8)
        payload.put(_COLOR_LIFETIME.pack(*marker.color, 0, 0, False), 4)
        payload.count(len(marker.points))
        if marker.points:
            payload.put(struct.pack(f'<{3 * len(marker.points)}d',
                                    *(v for x, y in marker.points for v in (x, y, 0.0))), 8)
        payload.count(0)                              # colors
        payload.string('')                            # texture_resource
        _header(payload, 0.0, '')                     # texture: header, format, data
        payload.string('')
        payload.count(0)
        payload.count(0)                              # uv_coordinates
        payload.string(marker.text)
        payload.string('')                            # mesh_resource
        payload.string('')                            # mesh_file: filename, data
        payload.count(0)
        payload.put(b'\x00', 1)                       # mesh_use_embedded_materials
    return payload.data()
