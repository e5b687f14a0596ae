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
The unicycle simulator node, without ROS: commands in; odometry, events and the clock out.

The rclpy executable is :mod:`wpfcbf_ros.ros.unicycle_sim_node`; over DDS it is
``wpfcbf node unicycle_sim``.
"""

import math
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from wpfcbf_ros.fleet.simulator import StepReport, UnicycleFleet
from wpfcbf_ros.nodes.diagnostics import DiagnosticRecord, simulator_record
from wpfcbf_ros.nodes.logic import Handler, NodeLogic, Publication, QUATERNION_TOLERANCE
from wpfcbf_ros.nodes.messages import (Clock, FleetEvents, FleetPoses, Odometry, PoseReset,
                                       Velocity)
from wpfcbf_ros.nodes.topics import (CLOCK_TOPIC, cmd_vel_topic, EVENTS_TOPIC,
                                     FLEET_POSES_TOPIC, odom_topic, RESET_TOPIC)

__all__ = ['SimulatorLogic']


class SimulatorLogic(NodeLogic):
    """
    The unicycle simulator node: commands in; odometry and rule violations out every ``dt``.

    A pose on ``/unicycle_sim/set_pose`` puts a robot there, at rest, and is announced in
    ``/fleet/events`` (``reset``), so that the supervisor restarts Algorithm 1 for it. A reset
    of an unknown robot, with a non-finite value or a zero or non-unit quaternion, outside the
    arena or onto another robot is refused and counted.
    """

    kind = 'simulator'
    #: The node's fully qualified name, as its diagnostics name it.
    fqn = '/unicycle_sim'

    def __init__(self, params: Mapping[str, Any]) -> None:
        super().__init__()
        self.fleet = UnicycleFleet(params)
        self._params = self.fleet.params
        self.last_report: Optional[StepReport] = None
        #: Smallest distance between collision centres over every step so far (m).
        self.min_pair_distance = self.fleet.collisions()[1]
        self._odom_topics = [odom_topic(name) for name in self.fleet.names]
        #: The simulated time of the last diagnostics report (None before the first).
        self._reported_time: Optional[float] = None

    def subscriptions(self) -> Dict[str, Handler]:
        """Return every robot's ``cmd_vel``, and the pose resets."""
        subs: Dict[str, Handler] = {cmd_vel_topic(name): self._command_callback(i)
                                    for i, name in enumerate(self.fleet.names)}
        subs[RESET_TOPIC] = self.reset_callback
        return subs

    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""
        return [FLEET_POSES_TOPIC, *self._odom_topics, EVENTS_TOPIC, CLOCK_TOPIC]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the integration timer."""
        return [(self.fleet.view.dt, self.timer_callback)]

    def _command_callback(self, index: int) -> Handler:
        # Commands are timed on the simulator's own clock, which the timeout is measured on.
        def callback(msg: Velocity, now: float) -> List[Publication]:
            if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
                self.reject(f'non-finite command to {self.fleet.names[index]}')
            self.fleet.set_command(index, msg.v, msg.omega, self.fleet.time)
            return []
        return callback

    def reset_callback(self, msg: PoseReset, now: float) -> List[Publication]:
        """Put a robot at the pose of ``msg``, or refuse and count it; announce a reset."""
        reason = self.invalid_reset(msg)
        if reason:
            self.reject(f'pose reset refused: {reason}')
            return []
        self.fleet.set_pose(self.fleet.names.index(msg.robot), msg.x, msg.y, msg.phi)
        self.info(f'{msg.robot} reset to ({msg.x:.3f}, {msg.y:.3f}, {msg.phi:.3f})')
        f = self.fleet
        return [(EVENTS_TOPIC, FleetEvents(f.time, (), (), (), f.collisions()[1], (msg.robot,)))]

    def invalid_reset(self, msg: PoseReset) -> str:
        """Return why a pose reset cannot be applied, or ''."""
        if msg.robot not in self.fleet.names:
            return f'unknown robot {msg.robot[:40]!r}'
        if not all(math.isfinite(v) for v in (msg.x, msg.y, msg.phi, msg.quaternion_norm)):
            return f'{msg.robot}: a non-finite pose'
        if abs(msg.quaternion_norm * msg.quaternion_norm - 1.0) > QUATERNION_TOLERANCE:
            return f'{msg.robot}: a zero or non-unit quaternion'
        error = self.fleet.placement_error(self.fleet.names.index(msg.robot), msg.x, msg.y,
                                           msg.phi)
        return f'{msg.robot}: {error}' if error else ''

    def start(self) -> List[Publication]:
        """Return what the simulator publishes when it starts: the poses, and time 0."""
        return [*self.odometry(self.fleet.time), (CLOCK_TOPIC, Clock(self.fleet.time))]

    def odometry(self, now: float) -> List[Publication]:
        """Return every robot's current pose: all on ``/fleet/poses``, then each odometry."""
        f = self.fleet
        odometry = []
        for i in range(len(self._odom_topics)):
            x, y, phi = f.pose(i)
            odometry.append(Odometry(now, x, y, phi, float(f.applied[i, 0]),
                                     float(f.applied[i, 1])))
        return [(FLEET_POSES_TOPIC, FleetPoses(now, tuple(odometry))),
                *zip(self._odom_topics, odometry, strict=True)]

    def timer_callback(self, now: float) -> List[Publication]:
        """
        Integrate one step, then publish the poses, any rule violation and the time reached.

        What it publishes is stamped with the simulated time it reached, whatever ``now`` is.
        """
        report = self.fleet.step()
        self.last_report = report
        self.min_pair_distance = min(self.min_pair_distance, report.min_pair_distance)
        now = self.fleet.time
        out = self.odometry(now)
        if report.collisions or report.wall_violations or report.timed_out:
            names = self.fleet.names
            out.append((EVENTS_TOPIC, FleetEvents(
                now, tuple((names[i], names[j]) for i, j in report.collisions),
                tuple(names[i] for i in report.wall_violations),
                tuple(names[i] for i in report.timed_out), report.min_pair_distance)))
        out.append((CLOCK_TOPIC, Clock(now)))
        return out

    def diagnostics(self, now: float) -> List[DiagnosticRecord]:
        """
        Return the simulator's status on ``/diagnostics``.

        Its levels are :func:`~wpfcbf_ros.nodes.diagnostics.simulator_record`'s: whether
        simulated time advanced since the last report, the robots commanded, the last step's
        rule violations and the inputs rejected since the last report.
        """
        f = self.fleet
        advanced = self._reported_time is None or f.time > self._reported_time
        self._reported_time = f.time
        report = self.last_report
        names = f.names
        return [simulator_record(
            self.fqn, sim_time=f.time, clock_advanced=advanced, robots=names,
            commanded=[names[i] for i in np.flatnonzero(np.isfinite(f.command_time))],
            timed_out=[names[i] for i in report.timed_out] if report else [],
            collisions=len(report.collisions) if report else 0,
            wall_violations=len(report.wall_violations) if report else 0,
            min_pair_distance=self.min_pair_distance, fresh_rejections=self.new_rejections(),
            rejected_total=sum(self.rejected.values()))]
