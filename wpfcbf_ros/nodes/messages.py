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
Transport-neutral messages of the node logic.

They carry what the ROS messages carry, in SI units and radians. A transport adapter
converts them to and from nav_msgs/Odometry, geometry_msgs/Twist and the status topics.
"""

from dataclasses import dataclass, field
from typing import Any, Tuple

__all__ = [
    'MARKER_KINDS',
    'Admission',
    'Clock',
    'ControllerStatus',
    'FleetEvents',
    'FleetPoses',
    'FleetStatus',
    'Marker',
    'MarkerArray',
    'Odometry',
    'ParameterChange',
    'PoseReset',
    'SetBoolRequest',
    'SetBoolResponse',
    'Velocity',
]

#: Marker kinds, named after visualization_msgs/Marker's types (their values there).
MARKER_KINDS = {'arrow': 0, 'cylinder': 3, 'sphere': 2, 'line_strip': 4, 'text': 9}


@dataclass(frozen=True)
class Odometry:
    """
    A robot's planar pose and velocity at ``stamp`` (s).

    ``quaternion_norm`` is the length of the orientation quaternion ``phi`` was read from (1
    for a pose made here); the controller rejects a pose read from a zero or non-unit one. It
    describes the reading, not the pose, so it takes no part in comparisons.
    """

    stamp: float
    x: float
    y: float
    phi: float
    v: float = 0.0
    omega: float = 0.0
    quaternion_norm: float = field(default=1.0, compare=False)


@dataclass(frozen=True)
class FleetPoses:
    """
    Every robot's planar pose at ``stamp`` (s), in the order of the fleet's ``robots``.

    Each pose is an :class:`Odometry` of that stamp, its velocity zero (a pose array carries
    none).
    """

    stamp: float
    poses: Tuple[Odometry, ...]


@dataclass(frozen=True)
class Velocity:
    """A velocity command (m/s, rad/s)."""

    stamp: float
    v: float
    omega: float


@dataclass(frozen=True)
class ControllerStatus:
    """What a controller reports each step: the barrier, the stage and the QP's answer."""

    stamp: float
    robot: str
    stage: str
    upsilon: float
    lie_norm: float
    qp_status: str
    slack: float
    solve_time: float
    phi_term: float
    reason: str = ''
    deadlock: str = 'none'
    #: Inputs the controller has rejected so far (invalid odometry, requests), all reasons.
    rejected_inputs: int = 0
    #: Neighbours whose pose was a control period older than the own pose (grown discs).
    stale_neighbours: Tuple[str, ...] = ()
    #: ``fcbf`` or ``filter`` (the safety filter of a nominal command).
    mode: str = 'fcbf'
    #: False while the controller is disabled (``~/enable``): the command is then zero.
    enabled: bool = True
    #: Safety filter: the nominal command the command was computed from (0 when none was).
    nominal_v: float = 0.0
    nominal_omega: float = 0.0
    #: Safety filter: the age of the last nominal command (s; inf before any).
    nominal_age: float = 0.0
    #: Safety filter: how far the command was moved from the nominal, ``u - u_nom``, and the
    #: length of that in the QP's metric, ``sqrt(dv^2 + domega^2)``.
    correction_v: float = 0.0
    correction_omega: float = 0.0
    correction: float = 0.0
    #: Safety filter: rows active at the command, by family: ``(('safety', 1), ...)``.
    active_rows: Tuple[Tuple[str, int], ...] = ()


@dataclass(frozen=True)
class FleetEvents:
    """Rule violations the simulator found in one step (robot names)."""

    stamp: float
    collisions: Tuple[Tuple[str, str], ...]
    wall_violations: Tuple[str, ...]
    timed_out: Tuple[str, ...]
    min_pair_distance: float
    #: Robots the simulator has just set to a new pose (a reset on ``/unicycle_sim/set_pose``).
    reset: Tuple[str, ...] = ()


@dataclass(frozen=True)
class FleetStatus:
    """The supervisor's view: every robot's stage, and the robots in a multi-robot stall."""

    stamp: float
    stages: Tuple[Tuple[str, str], ...]
    all_converged: bool
    stalled: Tuple[str, ...] = ()
    #: (robot, neighbour) pairs: the neighbours each robot's last status reported stale.
    stale_neighbours: Tuple[Tuple[str, str], ...] = ()


@dataclass(frozen=True)
class SetBoolRequest:
    """A std_srvs/SetBool request: switch something on (``data`` true) or off."""

    data: bool


@dataclass(frozen=True)
class SetBoolResponse:
    """A std_srvs/SetBool response: whether the switch was made, and what it did."""

    success: bool
    message: str = ''


@dataclass(frozen=True)
class PoseReset:
    """
    Set ``robot``'s pose in the simulator (m, rad), at rest.

    ``quaternion_norm`` is as in :class:`Odometry`: the simulator refuses a pose read from a
    zero or non-unit quaternion.
    """

    stamp: float
    robot: str
    x: float
    y: float
    phi: float
    quaternion_norm: float = field(default=1.0, compare=False)


@dataclass(frozen=True)
class Admission:
    """
    The supervisor's word to one robot (``deadlock.admission: supervisor``).

    ``admitted``: the robot may enter G under the FCBF; until then it holds on the ring,
    circulating in ``sense`` (+1: growing ring coordinate) to its gate ``(gate_x, gate_y)``.
    """

    stamp: float
    robot: str
    admitted: bool
    gate_x: float
    gate_y: float
    sense: float


@dataclass(frozen=True)
class ParameterChange:
    """
    Parameters to set on the node ``node`` (its fully qualified name), as (name, value) pairs.

    The receiver validates them, and refuses a change addressed to another node.
    """

    stamp: float
    values: Tuple[Tuple[str, Any], ...]
    node: str = ''


@dataclass(frozen=True)
class Clock:
    """Simulated time (s), as the simulator publishes it on ``/clock``."""

    stamp: float


@dataclass(frozen=True)
class Marker:
    """
    One visualization_msgs/Marker in frame ``odom``, planar.

    ``kind`` is a key of :data:`MARKER_KINDS`; ``(x, y, yaw)`` its pose (an arrow points along
    ``yaw``); ``scale`` as the Marker's (m: an arrow's length, shaft and head diameters; a
    line's width in x; a text's height in z); ``color`` is (r, g, b, a) in [0, 1]; ``points``
    the vertices of a line strip.
    """

    ns: str
    id: int
    kind: str
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    scale: Tuple[float, float, float] = (1.0, 1.0, 1.0)
    color: Tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    points: Tuple[Tuple[float, float], ...] = ()
    text: str = ''


@dataclass(frozen=True)
class MarkerArray:
    """The supervisor's view of the fleet for RViz and Foxglove: a MarkerArray."""

    stamp: float
    markers: Tuple[Marker, ...]
