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
The supervisor node, without ROS: Algorithm 1 over the fleet, the markers and the admissions.

The rclpy executable is :mod:`wpfcbf_ros.ros.supervisor_node`; over DDS it is
``wpfcbf node supervisor``.
"""

import math
from typing import Any, Dict, List, Mapping, Set, Tuple

import numpy as np

from wpfcbf_ros.constants import QP_STATUSES, STAGES, STALL_STATES
from wpfcbf_ros.control.controller import barrier_from_parameters
from wpfcbf_ros.core.analysis import capacity_warning
from wpfcbf_ros.fleet.admission import planner_from_parameters, virtual_points
from wpfcbf_ros.fleet.algorithm1 import Algorithm1, resolve_mu_safe
from wpfcbf_ros.nodes.diagnostics import DiagnosticRecord, supervisor_record
from wpfcbf_ros.nodes.logic import Handler, NodeLogic, Publication
from wpfcbf_ros.nodes.markers import fleet_markers, supervisor_boundary
from wpfcbf_ros.nodes.messages import (Admission, ControllerStatus, FleetEvents, FleetPoses,
                                       FleetStatus, Odometry, ParameterChange)
from wpfcbf_ros.nodes.topics import (admission_topic, controller_fqn, EVENTS_TOPIC,
                                     FLEET_POSES_TOPIC, FLEET_STATUS_TOPIC, MARKERS_TOPIC,
                                     odom_topic, parameter_topic, status_topic)
from wpfcbf_ros.params.schema import SUPERVISOR
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import SupervisorParameters

__all__ = ['SupervisorLogic']


class SupervisorLogic(NodeLogic):
    """
    Algorithm 1 over the fleet: controller statuses in, stage switches and fleet status out.

    With ``markers_hz > 0`` it also takes every robot's odometry and publishes the fleet's
    markers (``/fleet/markers``): the boundary of G, built once, and each robot's virtual
    point, safety disc, headings and stage.

    The fleet status lists, besides the stages, the robots in a stall and the neighbours each
    robot's last status reported stale. A robot the simulator reset (``/fleet/events``) is no
    longer where its stage was decided: Algorithm 1 restarts for it at ``nominal``. So it does
    for a robot that reports a stage this supervisor never sent it (the supervisor restarted).

    With ``deadlock.admission: supervisor`` it takes every robot's odometry too, plans slots
    and gates once every robot has been heard from, and at every tick admits the robots that
    may enter G (:class:`~wpfcbf_ros.fleet.admission.AdmissionPlanner`) and publishes each
    robot's admission on ``/<robot>/admission``. A held robot is not in Algorithm 1 until it is
    admitted: its reports are not acted on.

    With ``pose_source: fleet_poses`` it takes those poses from ``/fleet/poses`` instead, in
    the order of ``robots``: one message a step instead of one per robot.
    """

    kind = 'supervisor'
    #: The node's fully qualified name, as its diagnostics name it.
    fqn = '/supervisor'

    def __init__(self, params: Mapping[str, Any], strict: bool = False) -> None:
        super().__init__()
        self._params = validate_parameters(SUPERVISOR, params, strict=strict)
        #: The parameters, typed (fixed once the node runs).
        self.view = SupervisorParameters.from_values(self._params)
        self.algorithm = Algorithm1(self.view.robots, self.view.mu_large,
                                    resolve_mu_safe(self.view), self.view.deadlock.delta)
        #: Non-empty when the fleet exceeds what G reliably holds (logged at start).
        self.capacity_warning = capacity_warning(
            barrier_from_parameters(self.view.barrier), self.view.safety.distance,
            self.view.nid.l, len(self.view.robots))
        self.switches: List[Any] = []
        #: The last switch sent to each robot and when; resent while the robot reports another.
        self._sent: Dict[str, Tuple[ParameterChange, float]] = {}
        #: Each robot's last reported deadlock state (``none``, ``stalled``, ``detour``).
        self.deadlocks: Dict[str, str] = {name: 'none' for name in self.view.robots}
        #: The neighbours each robot's last status reported stale.
        self.stale: Dict[str, Tuple[str, ...]] = {name: () for name in self.view.robots}
        #: Each robot's last odometry and last reported phi_term (for the markers).
        self.poses: Dict[str, Odometry] = {}
        self.phi_terms: Dict[str, float] = {}
        self.markers_on = self.view.markers_hz > 0.0
        self._boundary = supervisor_boundary(self.view.barrier) if self.markers_on else None
        #: The admission planner (``deadlock.admission: supervisor``), else None.
        self.admission = planner_from_parameters(self.view)
        #: Each robot's last reported Upsilon (whether it is in G, for the admission).
        self.upsilons: Dict[str, float] = {}
        #: The robots whose controller has sent a valid status.
        self.heard: Set[str] = set()

    def subscriptions(self) -> Dict[str, Handler]:
        """Return the statuses, the simulator's events, and the poses (markers or admission on)."""
        subs: Dict[str, Handler] = {status_topic(name): self.status_callback
                                    for name in self.view.robots}
        subs[EVENTS_TOPIC] = self.events_callback
        if not (self.markers_on or self.admission is not None):
            return subs
        if self.view.pose_source == 'fleet_poses':
            subs[FLEET_POSES_TOPIC] = self.fleet_poses_callback
        else:
            subs.update({odom_topic(name): self._odom_callback(name)
                         for name in self.view.robots})
        return subs

    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""
        robots = self.view.robots
        return [*(parameter_topic(name) for name in robots), FLEET_STATUS_TOPIC,
                *([MARKERS_TOPIC] if self.markers_on else []),
                *(admission_topic(name) for name in robots if self.admission is not None)]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the fleet status timer, and the markers timer when markers are on."""
        timers: List[Tuple[float, Handler]] = [(1.0 / self.view.rate_hz,
                                                self.timer_callback)]
        if self.markers_on:
            timers.append((1.0 / self.view.markers_hz, self.markers_callback))
        return timers

    def _odom_callback(self, robot: str) -> Handler:
        def callback(msg: Odometry, now: float) -> List[Publication]:
            self.poses[robot] = msg
            return []
        return callback

    def fleet_poses_callback(self, msg: FleetPoses, now: float) -> List[Publication]:
        """Take every robot's pose from ``/fleet/poses``, in the order of ``robots``."""
        robots = self.view.robots
        if len(msg.poses) != len(robots):
            self.reject(f'{FLEET_POSES_TOPIC} with {len(msg.poses)} poses for the '
                        f'{len(robots)} robots')
            return []
        self.poses.update(zip(robots, msg.poses, strict=True))
        return []

    def status_callback(self, msg: ControllerStatus, now: float) -> List[Publication]:
        """
        Advance the robot's stage machine; publish the switch it causes.

        A controller that still reports another stage ``switch_retry`` s after its last switch
        (the change was lost, or the controller restarted) is sent that switch again; one that
        reports a stage this supervisor never sent it (the supervisor restarted) is restarted
        at ``nominal``.
        """
        invalid = self.invalid_status(msg)
        if invalid:
            self.reject(invalid)
            return []
        self.heard.add(msg.robot)
        self.deadlocks[msg.robot] = msg.deadlock
        self.stale[msg.robot] = tuple(n for n in msg.stale_neighbours if n in self.deadlocks)
        if msg.qp_status != 'stopped':
            self.phi_terms[msg.robot] = msg.phi_term
            self.upsilons[msg.robot] = msg.upsilon
        if not self.is_admitted(msg.robot):
            return []
        if msg.stage != self.algorithm.stage(msg.robot):
            return self._resend(msg.robot, now)
        if msg.qp_status == 'stopped' and msg.reason:
            return []
        switch = self.algorithm.report(msg.robot, msg.stage, msg.upsilon, msg.lie_norm, now)
        return [] if switch is None else self._send(switch, now)

    def events_callback(self, msg: FleetEvents, now: float) -> List[Publication]:
        """Restart Algorithm 1, at ``nominal``, for each robot the simulator reset."""
        out: List[Publication] = []
        for robot in msg.reset:
            if robot not in self.deadlocks:
                self.reject(f'reset of unknown robot {robot[:40]!r}')
                continue
            self.info(f'{robot} was reset: Algorithm 1 restarts at nominal')
            out += self._send(self.algorithm.restart(robot, now), now)
        return out

    def _send(self, switch: Any, now: float) -> List[Publication]:
        self.switches.append(switch)
        change = ParameterChange(now, tuple(switch.parameters().items()),
                                 controller_fqn(switch.robot))
        self._sent[switch.robot] = (change, now)
        return [(parameter_topic(switch.robot), change)]

    def invalid_status(self, msg: ControllerStatus) -> str:
        """Return why a status cannot be used (an unknown robot or name, a NaN), or ''."""
        if msg.robot not in self.deadlocks:
            return f'status of unknown robot {msg.robot[:40]!r}'
        if msg.stage not in STAGES or msg.deadlock not in STALL_STATES or \
                msg.qp_status not in QP_STATUSES:
            return f'status of {msg.robot} with an unknown stage, deadlock or qp_status'
        if not (math.isfinite(msg.upsilon) and math.isfinite(msg.lie_norm)):
            return f'status of {msg.robot} with a non-finite upsilon or lie_norm'
        return ''

    def _resend(self, robot: str, now: float) -> List[Publication]:
        sent = self._sent.get(robot)
        if sent is None:
            self.info(f'{robot} reports a stage this supervisor never sent: Algorithm 1 '
                      f'restarts at nominal')
            return self._send(self.algorithm.restart(robot, now), now)
        if now - sent[1] < self.view.switch_retry:
            return []
        change = ParameterChange(now, sent[0].values, sent[0].node)
        self._sent[robot] = (change, now)
        return [(parameter_topic(robot), change)]

    def is_admitted(self, robot: str) -> bool:
        """Return whether ``robot`` may be in G (always with ``deadlock.admission: off``)."""
        if self.admission is None:
            return True
        return self.admission.started and \
            bool(self.admission.admitted[self.view.robots.index(robot)])

    def timer_callback(self, now: float) -> List[Publication]:
        """Publish every robot's stage; with admission on, admit and publish admissions."""
        stages = tuple((r, self.algorithm.stage(r)) for r in self.view.robots)
        stalled = tuple(r for r, state in self.deadlocks.items()
                        if state in ('stalled', 'detour'))
        stale = tuple((r, n) for r, names in self.stale.items() for n in names)
        out: List[Publication] = [(FLEET_STATUS_TOPIC, FleetStatus(
            now, stages, self.algorithm.all_converged, stalled, stale))]
        if self.admission is not None:
            out.extend(self.admit(now))
        return out

    def admit(self, now: float) -> List[Publication]:
        """
        Plan once every robot has been heard from, admit who may enter, publish every word.

        A robot's pose is its last odometry; one whose odometry is not finite counts as not
        heard from (it is neither admitted by position nor planned for).
        """
        robots = self.view.robots
        planner = self.admission
        if planner is None:
            return []
        poses = np.array([(m.x, m.y, m.phi) if m is not None else (np.nan,) * 3
                          for m in (self.poses.get(r) for r in robots)], dtype=np.float64)
        r = virtual_points(poses, self.view.nid.l)
        if not planner.started:
            if not np.isfinite(r).all():
                return []
            planner.start(r, now)
        in_g = np.array([self.upsilons.get(name, -math.inf) >= 0.0 for name in robots])
        for i in planner.update(r, poses[:, 2], in_g, now):
            self.info(f'admitted {robots[i]} into G (slot at '
                      f'{planner.plan.slot_coordinate[i]:.2f} m along its boundary)')
        gates, senses = planner.plan.gates, planner.plan.sense
        return [(admission_topic(name), Admission(now, name, bool(planner.admitted[i]),
                                                  float(gates[i, 0]), float(gates[i, 1]),
                                                  float(senses[i])))
                for i, name in enumerate(robots)]

    def markers_callback(self, now: float) -> List[Publication]:
        """Publish the markers of G and of every robot heard from (none when markers are off)."""
        if self._boundary is None:
            return []
        stages = {r: self.algorithm.stage(r) for r in self.view.robots}
        return [(MARKERS_TOPIC, fleet_markers(now, self._boundary, self.view.robots,
                                              self.poses, stages, self.phi_terms,
                                              self.view.nid.l,
                                              self.view.safety.distance))]

    @property
    def done(self) -> bool:
        """Return whether every robot has converged."""
        return self.algorithm.all_converged

    @property
    def finished(self) -> bool:
        """Return whether every robot has converged and ``shutdown_on_converged`` is on."""
        return self.view.shutdown_on_converged and self.algorithm.all_converged

    def diagnostics(self, now: float) -> List[DiagnosticRecord]:
        """
        Return the supervisor's status on ``/diagnostics``.

        Its levels are :func:`~wpfcbf_ros.nodes.diagnostics.supervisor_record`'s: the robots
        heard from, their stages, the stalls, the admissions (coordinated entry) and the
        inputs rejected since the last report.
        """
        robots = self.view.robots
        planner = self.admission
        return [supervisor_record(
            self.fqn, robots=robots, heard=[r for r in robots if r in self.heard],
            stages=[(r, self.algorithm.stage(r)) for r in robots],
            all_converged=self.algorithm.all_converged,
            stalled=[r for r, state in self.deadlocks.items() if state in ('stalled', 'detour')],
            admission=None if planner is None else (
                int(np.count_nonzero(planner.admitted)) if planner.started else 0,
                planner.started),
            fresh_rejections=self.new_rejections(), rejected_total=sum(self.rejected.values()))]
