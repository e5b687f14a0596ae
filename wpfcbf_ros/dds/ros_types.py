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

# The field annotations are Cyclone DDS's IDL type descriptors (t.array[t.float64, 36],
# t.sequence[KeyValue]), which read the CDR layout at run time and which mypy cannot type.
# mypy: disable-error-code="type-arg, valid-type, assignment"

"""
The ROS 2 Jazzy messages the nodes exchange, as Cyclone DDS types.

Each mirrors its ``.msg`` definition exactly: the DDS type name that ``rosidl`` generates
(``<package>::msg::dds_::<Name>_``), fields in definition order (the CDR order), ``@final``
and keyless, so that a ROS 2 node with ``rmw_cyclonedds_cpp`` reads and writes the same bytes.
ROS ``byte`` is IDL ``octet``; ``float64[36]`` is a fixed array.
"""

from dataclasses import dataclass, field
from typing import Any, List

from cyclonedds.idl import IdlStruct
from cyclonedds.idl.annotations import final
import cyclonedds.idl.types as t

__all__ = ['BY_NAME', 'Clock', 'ColorRGBA', 'CompressedImage', 'DiagnosticArray',
           'DiagnosticStatus', 'Duration',
           'Header', 'KeyValue', 'Marker', 'MarkerArray', 'MeshFile', 'Odometry', 'Parameter',
           'ParameterEvent', 'ParameterValue', 'Point', 'Pose', 'PoseArray', 'PoseWithCovariance',
           'Quaternion', 'Time', 'Twist', 'TwistStamped', 'TwistWithCovariance', 'UVCoordinate',
           'Vector3', 'ros_type_name']


def ros_type_name(dds_type: Any) -> str:
    """Return the ROS name (``nav_msgs/msg/Odometry``) of a DDS type defined here."""
    package, _, _, name = dds_type.__idl_typename__.split('::')
    return f'{package}/msg/{name[:-1]}'


def _zeros36() -> List[float]:
    return [0.0] * 36


@final
@dataclass
class Time(IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    """builtin_interfaces/msg/Time."""

    sec: t.int32 = 0
    nanosec: t.uint32 = 0


@final
@dataclass
class Header(IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    """std_msgs/msg/Header."""

    stamp: Time = field(default_factory=Time)
    frame_id: str = ''


@final
@dataclass
class Point(IdlStruct, typename='geometry_msgs::msg::dds_::Point_'):
    """geometry_msgs/msg/Point."""

    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0


@final
@dataclass
class Quaternion(IdlStruct, typename='geometry_msgs::msg::dds_::Quaternion_'):
    """geometry_msgs/msg/Quaternion (ROS default: the identity)."""

    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0
    w: t.float64 = 1.0


@final
@dataclass
class Pose(IdlStruct, typename='geometry_msgs::msg::dds_::Pose_'):
    """geometry_msgs/msg/Pose."""

    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


@final
@dataclass
class PoseArray(IdlStruct, typename='geometry_msgs::msg::dds_::PoseArray_'):
    """geometry_msgs/msg/PoseArray."""

    header: Header = field(default_factory=Header)
    poses: t.sequence[Pose] = field(default_factory=list)


@final
@dataclass
class PoseWithCovariance(IdlStruct, typename='geometry_msgs::msg::dds_::PoseWithCovariance_'):
    """geometry_msgs/msg/PoseWithCovariance."""

    pose: Pose = field(default_factory=Pose)
    covariance: t.array[t.float64, 36] = field(default_factory=_zeros36)


@final
@dataclass
class Vector3(IdlStruct, typename='geometry_msgs::msg::dds_::Vector3_'):
    """geometry_msgs/msg/Vector3."""

    x: t.float64 = 0.0
    y: t.float64 = 0.0
    z: t.float64 = 0.0


@final
@dataclass
class Twist(IdlStruct, typename='geometry_msgs::msg::dds_::Twist_'):
    """geometry_msgs/msg/Twist."""

    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@final
@dataclass
class TwistStamped(IdlStruct, typename='geometry_msgs::msg::dds_::TwistStamped_'):
    """geometry_msgs/msg/TwistStamped."""

    header: Header = field(default_factory=Header)
    twist: Twist = field(default_factory=Twist)


@final
@dataclass
class TwistWithCovariance(IdlStruct,
                          typename='geometry_msgs::msg::dds_::TwistWithCovariance_'):
    """geometry_msgs/msg/TwistWithCovariance."""

    twist: Twist = field(default_factory=Twist)
    covariance: t.array[t.float64, 36] = field(default_factory=_zeros36)


@final
@dataclass
class Odometry(IdlStruct, typename='nav_msgs::msg::dds_::Odometry_'):
    """nav_msgs/msg/Odometry."""

    header: Header = field(default_factory=Header)
    child_frame_id: str = ''
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@final
@dataclass
class KeyValue(IdlStruct, typename='diagnostic_msgs::msg::dds_::KeyValue_'):
    """diagnostic_msgs/msg/KeyValue."""

    key: str = ''
    value: str = ''


@final
@dataclass
class DiagnosticStatus(IdlStruct, typename='diagnostic_msgs::msg::dds_::DiagnosticStatus_'):
    """diagnostic_msgs/msg/DiagnosticStatus (``level``: 0 OK, 1 WARN, 2 ERROR, 3 STALE)."""

    level: t.byte = 0
    name: str = ''
    message: str = ''
    hardware_id: str = ''
    values: t.sequence[KeyValue] = field(default_factory=list)


@final
@dataclass
class DiagnosticArray(IdlStruct, typename='diagnostic_msgs::msg::dds_::DiagnosticArray_'):
    """diagnostic_msgs/msg/DiagnosticArray."""

    header: Header = field(default_factory=Header)
    status: t.sequence[DiagnosticStatus] = field(default_factory=list)


@final
@dataclass
class ParameterValue(IdlStruct, typename='rcl_interfaces::msg::dds_::ParameterValue_'):
    """rcl_interfaces/msg/ParameterValue; ``type`` is a ParameterType constant."""

    type: t.uint8 = 0
    bool_value: bool = False
    integer_value: t.int64 = 0
    double_value: t.float64 = 0.0
    string_value: str = ''
    byte_array_value: t.sequence[t.byte] = field(default_factory=list)
    bool_array_value: t.sequence[bool] = field(default_factory=list)
    integer_array_value: t.sequence[t.int64] = field(default_factory=list)
    double_array_value: t.sequence[t.float64] = field(default_factory=list)
    string_array_value: t.sequence[str] = field(default_factory=list)


@final
@dataclass
class Parameter(IdlStruct, typename='rcl_interfaces::msg::dds_::Parameter_'):
    """rcl_interfaces/msg/Parameter."""

    name: str = ''
    value: ParameterValue = field(default_factory=ParameterValue)


@final
@dataclass
class ParameterEvent(IdlStruct, typename='rcl_interfaces::msg::dds_::ParameterEvent_'):
    """rcl_interfaces/msg/ParameterEvent."""

    stamp: Time = field(default_factory=Time)
    node: str = ''
    new_parameters: t.sequence[Parameter] = field(default_factory=list)
    changed_parameters: t.sequence[Parameter] = field(default_factory=list)
    deleted_parameters: t.sequence[Parameter] = field(default_factory=list)


@final
@dataclass
class Clock(IdlStruct, typename='rosgraph_msgs::msg::dds_::Clock_'):
    """rosgraph_msgs/msg/Clock: simulated time, published on ``/clock``."""

    clock: Time = field(default_factory=Time)


@final
@dataclass
class Duration(IdlStruct, typename='builtin_interfaces::msg::dds_::Duration_'):
    """builtin_interfaces/msg/Duration."""

    sec: t.int32 = 0
    nanosec: t.uint32 = 0


@final
@dataclass
class ColorRGBA(IdlStruct, typename='std_msgs::msg::dds_::ColorRGBA_'):
    """std_msgs/msg/ColorRGBA."""

    r: t.float32 = 0.0
    g: t.float32 = 0.0
    b: t.float32 = 0.0
    a: t.float32 = 0.0


@final
@dataclass
class CompressedImage(IdlStruct, typename='sensor_msgs::msg::dds_::CompressedImage_'):
    """sensor_msgs/msg/CompressedImage (a Marker's texture)."""

    header: Header = field(default_factory=Header)
    format: str = ''
    data: t.sequence[t.uint8] = field(default_factory=list)


@final
@dataclass
class UVCoordinate(IdlStruct, typename='visualization_msgs::msg::dds_::UVCoordinate_'):
    """visualization_msgs/msg/UVCoordinate."""

    u: t.float32 = 0.0
    v: t.float32 = 0.0


@final
@dataclass
class MeshFile(IdlStruct, typename='visualization_msgs::msg::dds_::MeshFile_'):
    """visualization_msgs/msg/MeshFile."""

    filename: str = ''
    data: t.sequence[t.uint8] = field(default_factory=list)


@final
@dataclass
class Marker(IdlStruct, typename='visualization_msgs::msg::dds_::Marker_'):
    """visualization_msgs/msg/Marker (Jazzy: with texture, UV coordinates and mesh file)."""

    header: Header = field(default_factory=Header)
    ns: str = ''
    id: t.int32 = 0
    type: t.int32 = 0
    action: t.int32 = 0
    pose: Pose = field(default_factory=Pose)
    scale: Vector3 = field(default_factory=Vector3)
    color: ColorRGBA = field(default_factory=ColorRGBA)
    lifetime: Duration = field(default_factory=Duration)
    frame_locked: bool = False
    points: t.sequence[Point] = field(default_factory=list)
    colors: t.sequence[ColorRGBA] = field(default_factory=list)
    texture_resource: str = ''
    texture: CompressedImage = field(default_factory=CompressedImage)
    uv_coordinates: t.sequence[UVCoordinate] = field(default_factory=list)
    text: str = ''
    mesh_resource: str = ''
    mesh_file: MeshFile = field(default_factory=MeshFile)
    mesh_use_embedded_materials: bool = False


@final
@dataclass
class MarkerArray(IdlStruct, typename='visualization_msgs::msg::dds_::MarkerArray_'):
    """visualization_msgs/msg/MarkerArray."""

    markers: t.sequence[Marker] = field(default_factory=list)


#: Every type defined here, by its ROS name.
BY_NAME = {ros_type_name(cls): cls for cls in (
    Time, Header, Point, Quaternion, Pose, PoseArray, PoseWithCovariance, Vector3, Twist,
    TwistStamped,
    TwistWithCovariance, Odometry, KeyValue, DiagnosticStatus, DiagnosticArray, ParameterValue,
    Parameter,
    ParameterEvent, Clock, Duration, ColorRGBA, CompressedImage, UVCoordinate, MeshFile, Marker,
    MarkerArray)}
