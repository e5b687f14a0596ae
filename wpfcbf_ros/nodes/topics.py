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
The topic table: every topic of the nodes, with its ROS 2 type, QoS and codec.

Every transport reads it: the rclpy shell (:mod:`wpfcbf_ros.ros.shell`), the Cyclone DDS
channels (:mod:`wpfcbf_ros.dds.channels`) and the bags (:mod:`wpfcbf_ros.runs.bag`); the
in-process bus carries the node logic's messages as they are. A topic name is a pattern of the
table, fleet-wide (``/clock``) or per robot (``/<robot>/odom``); :func:`route` finds a name's
entry and the robot it names, and nothing else reads a robot's name out of a topic.

QoS: every publisher offers :data:`PUBLISHED` (RELIABLE, KEEP_LAST 10, VOLATILE: rclpy's
``create_publisher(..., 10)``); each entry says what its subscriptions request (odometry:
the sensor-data profile, BEST_EFFORT, KEEP_LAST 5, which a RELIABLE publisher serves; the
clock: BEST_EFFORT, KEEP_LAST 1, as rclpy's time source). Under rclpy, history, depth and
reliability of each publisher and subscription can be overridden with the
``qos_overrides.<topic>.<publisher|subscription>.<policy>`` parameters;
:func:`markdown_qos_table` is the table of the reference.

Codecs: ``encode(library, message, robot, stamped)`` makes the ROS message of a node logic's
message with a transport's :class:`~wpfcbf_ros.nodes.wire.MessageLibrary`, stamped with the
message's own time; ``decode(msg, now)`` reads it back, and a message without a stamp takes the
receiver's ``now``. A decode that fails raises ValueError. An entry may also have
``decode_cdr(data, now)``, which reads the message straight from its serialized bytes (CDR, as
a raw rclpy subscription delivers them) without building a message object, and
``encode_cdr(message, robot)``, which writes those bytes (:mod:`~wpfcbf_ros.nodes.cdr_writer`):
the rclpy shell subscribes raw to a topic with the first (odometry, which every controller
takes from every robot, the fleet's poses, the commands, which the simulator takes from every
robot, and the diagnostic statuses: the controllers' statuses, which the supervisor takes from
every robot) and publishes bytes on one with the second (odometry, the fleet's poses,
commands, statuses, the clock, the markers).
"""

from dataclasses import dataclass
import functools
from typing import Any, Callable, Dict, Optional, Sequence, Tuple

from wpfcbf_ros.nodes.diagnostics import DiagnosticRecord, DiagnosticReport
from wpfcbf_ros.nodes.messages import (Admission, Clock, ControllerStatus, FleetEvents,
                                       FleetPoses, FleetStatus, MarkerArray, Odometry,
                                       ParameterChange, PoseReset, Velocity)
from wpfcbf_ros.nodes.cdr_writer import (clock_cdr, diagnostic_cdr, fleet_poses_cdr,
                                         marker_array_cdr, odometry_cdr, twist_cdr)
from wpfcbf_ros.nodes.cdr_reader import (read_diagnostic_pairs_cdr, read_fleet_poses_cdr,
                                         read_odometry_cdr, read_twist_cdr)
from wpfcbf_ros.nodes.status_codec import (admission_diagnostic, admission_from_pairs,
                                           Diagnostic, events_diagnostic, events_from_pairs,
                                           fleet_status_diagnostic, fleet_status_from_pairs,
                                           status_diagnostic, status_from_pairs)
from wpfcbf_ros.nodes.wire import (base_frame, fill_marker, fill_odometry,
                                   fill_parameter_value, fill_pose, fill_pose_reset, fill_twist,
                                   MessageLibrary, ODOM_FRAME, read_marker, read_odometry,
                                   read_parameter_value, read_pose, read_pose_reset,
                                   read_velocity, set_stamp, stamp_to_seconds)

__all__ = [
    'ADMISSION',
    'CLOCK',
    'CLOCK_QOS',
    'CLOCK_TOPIC',
    'CMD_VEL',
    'CMD_VEL_NOMINAL',
    'DIAGNOSTICS',
    'DIAGNOSTICS_TOPIC',
    'EVENTS_TOPIC',
    'FLEET_EVENTS',
    'FLEET_POSES',
    'FLEET_POSES_TOPIC',
    'FLEET_STATUS',
    'FLEET_STATUS_TOPIC',
    'MARKERS',
    'MARKERS_TOPIC',
    'ODOM',
    'PARAMETER_REQUESTS',
    'PUBLISHED',
    'RESET_TOPIC',
    'SENSOR_DATA',
    'SET_POSE',
    'STATUS',
    'TOPICS',
    'Qos',
    'Route',
    'TopicSpec',
    'admission_topic',
    'cmd_vel_nominal_topic',
    'cmd_vel_topic',
    'controller_fqn',
    'markdown_qos_table',
    'odom_topic',
    'parameter_topic',
    'route',
    'status_topic',
]


@dataclass(frozen=True)
class Qos:
    """A QoS profile as the nodes use them: reliable or best effort, KEEP_LAST ``depth``."""

    reliable: bool
    depth: int

    def describe(self) -> str:
        """Return the profile as the reference says it (``reliable, keep last 10``)."""
        return f'{"reliable" if self.reliable else "best effort"}, keep last {self.depth}, ' \
               f'volatile'


#: What every publisher of the nodes offers, and what most subscriptions request.
PUBLISHED = Qos(reliable=True, depth=10)
#: ROS 2's sensor-data profile, which odometry subscriptions request.
SENSOR_DATA = Qos(reliable=False, depth=5)
#: What rclpy's time source requests of ``/clock``.
CLOCK_QOS = Qos(reliable=False, depth=1)

_ROBOT = '/{robot}/'


@dataclass(frozen=True)
class TopicSpec:
    """
    One entry of the topic table.

    Attributes
    ----------
    pattern
        The topic, with ``{robot}`` for the robot's name in a per-robot topic.
    ros_type
        Its ROS 2 type (``nav_msgs/msg/Odometry``).
    message
        The node logic's message class it carries.
    qos
        What its subscriptions request (publishers offer :data:`PUBLISHED`).
    encode, decode
        Its codec (see the module's description).
    own_name
        The name a robot's own node gives a per-robot topic, relative to its namespace
        (``odom``; ``~/parameter_requests``, relative to the node), so that ``__ns`` and
        remapping place it; empty: the node uses the full name.
    stamped_type
        The type it takes instead of ``ros_type`` with ``cmd_vel_stamped``.
    decode_cdr, encode_cdr
        The decoder and the encoder of its serialized ``ros_type`` messages (see the module's
        description), or None.
    flow
        Who publishes it and who takes it, as the reference says.

    """

    pattern: str
    ros_type: str
    message: type
    qos: Qos
    encode: Callable[[MessageLibrary, Any, str, bool], Any]
    decode: Callable[[Any, float], Any]
    own_name: str = ''
    stamped_type: str = ''
    decode_cdr: Optional[Callable[[bytes, float], Any]] = None
    encode_cdr: Optional[Callable[[Any, str], bytes]] = None
    flow: str = ''

    @property
    def per_robot(self) -> bool:
        """Return whether the topic is one robot's (its pattern names the robot)."""
        return self.pattern.startswith(_ROBOT)

    def name(self, robot: str = '') -> str:
        """Return the topic of ``robot`` (per-robot topics) or the fleet's."""
        return self.pattern.format(robot=robot) if self.per_robot else self.pattern


@dataclass(frozen=True)
class Route:
    """One topic of the nodes: its name, its entry in the table, the robot it names (or '')."""

    topic: str
    spec: TopicSpec
    robot: str = ''

    def ros_type(self, stamped: bool = False) -> str:
        """Return the topic's ROS 2 type (``stamped``: with ``cmd_vel_stamped``)."""
        return self.spec.stamped_type if stamped and self.spec.stamped_type \
            else self.spec.ros_type

    def encoder(self, library: MessageLibrary, stamped: bool = False) -> Callable[[Any], Any]:
        """Return the encoder of this topic's messages into ``library``'s ROS messages."""
        encode, robot = self.spec.encode, self.robot

        def encoder(message: Any) -> Any:
            return encode(library, message, robot, stamped)
        return encoder

    def decode(self, msg: Any, now: float) -> Any:
        """Return the node logic's message of a ROS message received at ``now``."""
        return self.spec.decode(msg, now)

    def cdr_decoder(self, stamped: bool = False) -> Optional[Callable[[bytes, float], Any]]:
        """Return the decoder of this topic's serialized messages, or None (none for its type)."""
        return None if self.ros_type(stamped) != self.spec.ros_type else self.spec.decode_cdr

    def cdr_encoder(self, stamped: bool = False) -> Optional[Callable[[Any], bytes]]:
        """Return the encoder of this topic's messages into bytes, or None (none for its type)."""
        encode, robot = self.spec.encode_cdr, self.robot
        if encode is None or self.ros_type(stamped) != self.spec.ros_type:
            return None

        def encoder(message: Any) -> bytes:
            return encode(message, robot)
        return encoder


def _odometry(library: MessageLibrary, odom: Odometry, robot: str, stamped: bool) -> Any:
    msg = fill_odometry(library.new(ODOMETRY_TYPE), odom, robot)
    set_stamp(msg.header.stamp, odom.stamp)
    return msg


def _read_odometry(msg: Any, now: float) -> Odometry:
    return read_odometry(msg)


def _read_odometry_cdr(data: bytes, now: float) -> Odometry:
    return read_odometry_cdr(data)


def _fleet_poses(library: MessageLibrary, poses: FleetPoses, robot: str, stamped: bool) -> Any:
    msg = library.new('geometry_msgs/msg/PoseArray')
    set_stamp(msg.header.stamp, poses.stamp)
    msg.header.frame_id = ODOM_FRAME
    msg.poses = [fill_pose(library.new('geometry_msgs/msg/Pose'), p) for p in poses.poses]
    return msg


def _read_fleet_poses(msg: Any, now: float) -> FleetPoses:
    stamp = stamp_to_seconds(msg.header.stamp)
    return FleetPoses(stamp, tuple(read_pose(p, stamp) for p in msg.poses))


def _read_fleet_poses_cdr(data: bytes, now: float) -> FleetPoses:
    return read_fleet_poses_cdr(data)


def _fleet_poses_cdr(poses: FleetPoses, robot: str) -> bytes:
    return fleet_poses_cdr(poses)


def _twist_cdr(cmd: Velocity, robot: str) -> bytes:
    return twist_cdr(cmd)


def _read_twist_cdr(data: bytes, now: float) -> Velocity:
    return Velocity(now, *read_twist_cdr(data))


def _clock_cdr(clock: Clock, robot: str) -> bytes:
    return clock_cdr(clock.stamp)


def _marker_array_cdr(markers: MarkerArray, robot: str) -> bytes:
    return marker_array_cdr(markers)


def _diagnostic_cdr(to_diagnostic: Callable[[Any], Diagnostic]) -> Callable[[Any, str], bytes]:
    def encode(message: Any, robot: str) -> bytes:
        return diagnostic_cdr(to_diagnostic(message))
    return encode


def _pose_reset(library: MessageLibrary, reset: PoseReset, robot: str, stamped: bool) -> Any:
    msg = fill_pose_reset(library.new(ODOMETRY_TYPE), reset)
    set_stamp(msg.header.stamp, reset.stamp)
    return msg


def _read_pose_reset(msg: Any, now: float) -> PoseReset:
    return read_pose_reset(msg)


def _twist(library: MessageLibrary, cmd: Velocity, robot: str, stamped: bool) -> Any:
    if not stamped:
        return fill_twist(library.new('geometry_msgs/msg/Twist'), cmd)
    msg = library.new('geometry_msgs/msg/TwistStamped')
    set_stamp(msg.header.stamp, cmd.stamp)
    msg.header.frame_id = base_frame(robot)
    fill_twist(msg.twist, cmd)
    return msg


def _status_message(library: MessageLibrary, level: int, name: str, message: str,
                    pairs: Sequence[Tuple[str, str]], hardware_id: str = '') -> Any:
    """Return a diagnostic_msgs/DiagnosticStatus with its key-values."""
    msg = library.new(DIAGNOSTIC_TYPE)
    msg.level = library.byte(level)
    msg.name, msg.message, msg.hardware_id = name, message, hardware_id
    values = []
    for key, value in pairs:
        kv = library.new('diagnostic_msgs/msg/KeyValue')
        kv.key, kv.value = key, value
        values.append(kv)
    msg.values = values
    return msg


def _diagnostic(to_diagnostic: Callable[[Any], Diagnostic]) -> Callable[..., Any]:
    def encode(library: MessageLibrary, message: Any, robot: str, stamped: bool) -> Any:
        d = to_diagnostic(message)
        return _status_message(library, d.level, d.name, d.message, d.pairs)
    return encode


def _diagnostic_array(library: MessageLibrary, report: DiagnosticReport, robot: str,
                      stamped: bool) -> Any:
    msg = library.new(DIAGNOSTIC_ARRAY_TYPE)
    set_stamp(msg.header.stamp, report.stamp)
    msg.status = [_status_message(library, r.level, r.name, r.message, r.values, r.hardware_id)
                  for r in report.statuses]
    return msg


def _level(value: Any) -> int:
    """Return a DiagnosticStatus level as an int (rclpy gives ``bytes``, the others an int)."""
    return value[0] if isinstance(value, (bytes, bytearray)) else int(value)


def _read_diagnostic_array(msg: Any, now: float) -> DiagnosticReport:
    return DiagnosticReport(stamp_to_seconds(msg.header.stamp), tuple(
        DiagnosticRecord(_level(s.level), s.name, s.message, s.hardware_id,
                         tuple((kv.key, kv.value) for kv in s.values))
        for s in msg.status))


def _pairs(from_pairs: Callable[[Sequence[Tuple[str, str]], float], Any]
           ) -> Callable[[Any, float], Any]:
    def decode(msg: Any, now: float) -> Any:
        return from_pairs([(kv.key, kv.value) for kv in msg.values], now)
    return decode


def _pairs_cdr(from_pairs: Callable[[Sequence[Tuple[str, str]], float], Any]
               ) -> Callable[[bytes, float], Any]:
    def decode(data: bytes, now: float) -> Any:
        return from_pairs(read_diagnostic_pairs_cdr(data), now)
    return decode


def _clock(library: MessageLibrary, clock: Clock, robot: str, stamped: bool) -> Any:
    msg = library.new('rosgraph_msgs/msg/Clock')
    set_stamp(msg.clock, clock.stamp)
    return msg


def _read_clock(msg: Any, now: float) -> Clock:
    return Clock(stamp_to_seconds(msg.clock))


def _parameter_event(library: MessageLibrary, change: ParameterChange, robot: str,
                     stamped: bool) -> Any:
    """Return a change as rcl_interfaces/ParameterEvent (no node named: ``robot``'s controller)."""
    msg = library.new('rcl_interfaces/msg/ParameterEvent')
    set_stamp(msg.stamp, change.stamp)
    msg.node = change.node or controller_fqn(robot)
    changed = []
    for name, value in change.values:
        parameter = library.new('rcl_interfaces/msg/Parameter')
        parameter.name = name
        fill_parameter_value(parameter.value, value, library)
        changed.append(parameter)
    msg.changed_parameters = changed
    return msg


def _read_parameter_event(msg: Any, now: float) -> ParameterChange:
    parameters = [*msg.new_parameters, *msg.changed_parameters]
    return ParameterChange(stamp_to_seconds(msg.stamp),
                           tuple((p.name, read_parameter_value(p.value)) for p in parameters),
                           msg.node)


def _markers(library: MessageLibrary, markers: MarkerArray, robot: str, stamped: bool) -> Any:
    def point(x: float, y: float) -> Any:
        p = library.new('geometry_msgs/msg/Point')
        p.x, p.y = x, y
        return p
    out = []
    for marker in markers.markers:
        msg = fill_marker(library.new('visualization_msgs/msg/Marker'), marker, point)
        set_stamp(msg.header.stamp, markers.stamp)
        out.append(msg)
    msg = library.new('visualization_msgs/msg/MarkerArray')
    msg.markers = out
    return msg


def _read_markers(msg: Any, now: float) -> MarkerArray:
    stamp = stamp_to_seconds(msg.markers[0].header.stamp) if msg.markers else now
    return MarkerArray(stamp, tuple(read_marker(m) for m in msg.markers))


ODOMETRY_TYPE = 'nav_msgs/msg/Odometry'
DIAGNOSTIC_TYPE = 'diagnostic_msgs/msg/DiagnosticStatus'
DIAGNOSTIC_ARRAY_TYPE = 'diagnostic_msgs/msg/DiagnosticArray'

#: A robot's odometry (frame ``odom``, child ``<robot>/base_link``): simulator -> every node.
ODOM = TopicSpec('/{robot}/odom', ODOMETRY_TYPE, Odometry, SENSOR_DATA, _odometry,
                 _read_odometry, own_name='odom', decode_cdr=_read_odometry_cdr,
                 encode_cdr=odometry_cdr,
                 flow='simulator or robot → controllers, supervisor')
#: Every robot's pose in one message (frame ``odom``, in the order of ``robots``): simulator ->
#: the controllers with ``pose_source: fleet_poses``, RViz (PoseArray).
FLEET_POSES = TopicSpec('/fleet/poses', 'geometry_msgs/msg/PoseArray', FleetPoses, SENSOR_DATA,
                        _fleet_poses, _read_fleet_poses, decode_cdr=_read_fleet_poses_cdr,
                        encode_cdr=_fleet_poses_cdr,
                        flow='simulator → controllers (`pose_source: fleet_poses`), RViz')
#: A robot's velocity command: its controller -> the simulator or the robot.
CMD_VEL = TopicSpec('/{robot}/cmd_vel', 'geometry_msgs/msg/Twist', Velocity, PUBLISHED, _twist,
                    read_velocity, own_name='cmd_vel',
                    stamped_type='geometry_msgs/msg/TwistStamped', decode_cdr=_read_twist_cdr,
                    encode_cdr=_twist_cdr,
                    flow='controller → simulator or robot')
#: A robot's nominal command (``mode: filter``): the user's planner or teleop -> its controller,
#: which publishes on cmd_vel the nearest command its certificates allow. Typed as cmd_vel.
CMD_VEL_NOMINAL = TopicSpec('/{robot}/cmd_vel_nominal', 'geometry_msgs/msg/Twist', Velocity,
                            PUBLISHED, _twist, read_velocity, own_name='cmd_vel_nominal',
                            stamped_type='geometry_msgs/msg/TwistStamped',
                            decode_cdr=_read_twist_cdr,
                            flow='your planner or teleop → controller (mode: filter)')
#: A controller's status: controller -> supervisor.
STATUS = TopicSpec('/{robot}/fcbf_status', DIAGNOSTIC_TYPE, ControllerStatus, PUBLISHED,
                   _diagnostic(status_diagnostic), _pairs(status_from_pairs),
                   decode_cdr=_pairs_cdr(status_from_pairs),
                   own_name='fcbf_status', encode_cdr=_diagnostic_cdr(status_diagnostic),
                   flow='controller → supervisor')
#: The supervisor's admission of a robot into G (coordinated entry): supervisor -> controller.
ADMISSION = TopicSpec('/{robot}/admission', DIAGNOSTIC_TYPE, Admission, PUBLISHED,
                      _diagnostic(admission_diagnostic), _pairs(admission_from_pairs),
                      decode_cdr=_pairs_cdr(admission_from_pairs),
                      own_name='admission', encode_cdr=_diagnostic_cdr(admission_diagnostic),
                      flow='supervisor → controller (coordinated entry)')
#: Parameter changes for a robot's controller (a stage switch in process and over DDS; under ROS
#: 2 the supervisor uses the parameter services, and the rclpy controller takes this topic too).
#: It is not named ``set_parameters``, the parameter service's name.
PARAMETER_REQUESTS = TopicSpec('/{robot}/controller/parameter_requests',
                               'rcl_interfaces/msg/ParameterEvent', ParameterChange, PUBLISHED,
                               _parameter_event, _read_parameter_event,
                               own_name='~/parameter_requests',
                               flow='supervisor over DDS → controller')
#: Simulated time, published by the simulator, for nodes with ``use_sim_time``.
CLOCK = TopicSpec('/clock', 'rosgraph_msgs/msg/Clock', Clock, CLOCK_QOS, _clock, _read_clock,
                  encode_cdr=_clock_cdr, flow='simulator → nodes with `use_sim_time`')
#: Collisions, wall violations, command timeouts and pose resets found by the simulator.
FLEET_EVENTS = TopicSpec('/fleet/events', DIAGNOSTIC_TYPE, FleetEvents, PUBLISHED,
                         _diagnostic(events_diagnostic), _pairs(events_from_pairs),
                         decode_cdr=_pairs_cdr(events_from_pairs),
                         encode_cdr=_diagnostic_cdr(events_diagnostic),
                         flow='simulator → supervisor')
#: The supervisor's stages of every robot.
FLEET_STATUS = TopicSpec('/fleet/status', DIAGNOSTIC_TYPE, FleetStatus, PUBLISHED,
                         _diagnostic(fleet_status_diagnostic), _pairs(fleet_status_from_pairs),
                         decode_cdr=_pairs_cdr(fleet_status_from_pairs),
                         encode_cdr=_diagnostic_cdr(fleet_status_diagnostic),
                         flow='supervisor')
#: The supervisor's markers of G and the robots (frame ``odom``), for RViz and Foxglove.
MARKERS = TopicSpec('/fleet/markers', 'visualization_msgs/msg/MarkerArray', MarkerArray,
                    PUBLISHED, _markers, _read_markers, encode_cdr=_marker_array_cdr,
                    flow='supervisor → RViz, Foxglove')
#: Poses to set in the simulator (child frame ``<robot>/base_link`` names the robot).
SET_POSE = TopicSpec('/unicycle_sim/set_pose', ODOMETRY_TYPE, PoseReset, PUBLISHED, _pose_reset,
                     _read_pose_reset, flow='anyone → simulator')
#: Every node's statuses, once a second (:mod:`~wpfcbf_ros.nodes.diagnostics`).
DIAGNOSTICS = TopicSpec('/diagnostics', DIAGNOSTIC_ARRAY_TYPE, DiagnosticReport, PUBLISHED,
                        _diagnostic_array, _read_diagnostic_array,
                        flow='every node → diagnostic_aggregator, rqt_robot_monitor')

#: Every topic of the nodes.
TOPICS = (ODOM, FLEET_POSES, CMD_VEL, CMD_VEL_NOMINAL, STATUS, ADMISSION, PARAMETER_REQUESTS,
          CLOCK, FLEET_EVENTS, FLEET_STATUS, MARKERS, SET_POSE, DIAGNOSTICS)

_FLEET: Dict[str, TopicSpec] = {spec.pattern: spec for spec in TOPICS if not spec.per_robot}
_PER_ROBOT: Dict[str, TopicSpec] = {spec.pattern[len(_ROBOT):]: spec for spec in TOPICS
                                    if spec.per_robot}

CLOCK_TOPIC = CLOCK.name()
DIAGNOSTICS_TOPIC = DIAGNOSTICS.name()
EVENTS_TOPIC = FLEET_EVENTS.name()
FLEET_POSES_TOPIC = FLEET_POSES.name()
FLEET_STATUS_TOPIC = FLEET_STATUS.name()
MARKERS_TOPIC = MARKERS.name()
RESET_TOPIC = SET_POSE.name()


@functools.cache
def route(topic: str) -> Route:
    """
    Return the entry of a topic of the nodes, and the robot its name carries.

    Raises
    ------
    ValueError
        The topic is none the nodes use (names it).

    """
    spec = _FLEET.get(topic)
    if spec is not None:
        return Route(topic, spec)
    robot, _, rest = topic[1:].partition('/') if topic.startswith('/') else ('', '', '')
    spec = _PER_ROBOT.get(rest)
    if spec is None or not robot:
        raise ValueError(f'topic {topic!r}: not a topic of the wpfcbf_ros nodes')
    return Route(topic, spec, robot)


def controller_fqn(robot: str) -> str:
    """Return the fully qualified name of ``robot``'s controller node."""
    return f'/{robot}/controller'


def odom_topic(robot: str) -> str:
    """Return the odometry topic of ``robot``."""
    return ODOM.name(robot)


def admission_topic(robot: str) -> str:
    """Return the topic on which the supervisor admits ``robot`` into G (or holds it)."""
    return ADMISSION.name(robot)


def cmd_vel_topic(robot: str) -> str:
    """Return the velocity command topic of ``robot``."""
    return CMD_VEL.name(robot)


def cmd_vel_nominal_topic(robot: str) -> str:
    """Return the nominal command topic of ``robot`` (the safety filter's input)."""
    return CMD_VEL_NOMINAL.name(robot)


def status_topic(robot: str) -> str:
    """Return the controller status topic of ``robot``."""
    return STATUS.name(robot)


def parameter_topic(robot: str) -> str:
    """Return the topic on which ``robot``'s controller takes parameter changes."""
    return PARAMETER_REQUESTS.name(robot)


def _short_type(ros_type: str) -> str:
    package, _, name = ros_type.split('/')
    return f'{package}/{name}'


def markdown_qos_table() -> str:
    """
    Return the reference table of every topic: its type, QoS on each side, who talks on it.

    The override parameter names the topic as the node resolves it (``/robot_1/odom``).
    """
    lines = ['| topic | type | publishers offer | subscriptions request | from → to |',
             '| --- | --- | --- | --- | --- |']
    for spec in TOPICS:
        kind = f'`{_short_type(spec.ros_type)}`'
        if spec.stamped_type:
            kind += f', or `{_short_type(spec.stamped_type)}` with `cmd_vel_stamped`'
        topic = spec.pattern.replace('{robot}', '<robot>')
        lines.append(f'| `{topic}` | {kind} | {PUBLISHED.describe()} | {spec.qos.describe()} '
                     f'| {spec.flow} |')
    return '\n'.join(lines)
