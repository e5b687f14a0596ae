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
What each node does on a message, a timer tick or a parameter change, without ROS.

A node logic exposes ``subscriptions()`` (topic -> handler) and ``timers()`` (period, handler).
Every handler takes ``(message, now)`` or ``(now)`` and returns the publications it makes, as
``(topic, message)`` pairs: a transport (the in-process bus, the rclpy shells, DDS) only routes
them. Time is the node's clock in seconds.
"""

from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

from wpfcbf_ros.control.controller import FcbfController
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.fleet.algorithm1 import Algorithm1, resolve_mu_safe
from wpfcbf_ros.fleet.launch_plan import controller_fqn
from wpfcbf_ros.fleet.simulator import StepReport, UnicycleFleet
from wpfcbf_ros.nodes.markers import fleet_markers, supervisor_boundary
from wpfcbf_ros.nodes.messages import (Clock, ControllerStatus, FleetEvents, FleetStatus,
                                       Odometry, ParameterChange, Velocity)
from wpfcbf_ros.nodes.topics import (CLOCK_TOPIC, cmd_vel_topic, EVENTS_TOPIC,
                                     FLEET_STATUS_TOPIC, MARKERS_TOPIC, odom_topic,
                                     parameter_topic, status_topic)
from wpfcbf_ros.params.schema import SUPERVISOR
from wpfcbf_ros.params.validate import validate_parameters

__all__ = ['ControllerLogic', 'Publication', 'SetResult', 'SimulatorLogic', 'SupervisorLogic']

Publication = Tuple[str, Any]
Handler = Callable[..., List[Publication]]


def _ignore(text: str) -> None:
    """Drop a log line (no transport attached)."""


@dataclass(frozen=True)
class SetResult:
    """Outcome of a parameter change, as rcl_interfaces/SetParametersResult reports it."""

    successful: bool
    reason: str = ''


class ControllerLogic:
    """
    One robot's controller node: odometry in, ``cmd_vel`` and status out at ``rate_hz``.

    Own odometry older than ``odom_timeout`` (or none yet) gives a zero command with status
    ``stopped``; a neighbour's last known pose is kept (the simulator stops robots that lose
    their commands, so the last pose is where it is). Parameter changes on the parameter topic
    are taken only when addressed to this node (``/<robot>/controller``).
    """

    def __init__(self, params: Mapping[str, Any], strict: bool = False) -> None:
        self.controller = FcbfController(params, strict=strict)
        name = self.controller.params['robot_name']
        if not name:
            raise ParameterError('robot_name', 'expected the name of this robot, got an empty '
                                               'string')
        self.robot = name
        self.fqn = controller_fqn(name)
        self._poses: Dict[str, Tuple[float, float, float]] = {}
        self._own_stamp = -math.inf
        self.last_parameter_result = SetResult(True)
        #: Where the node reports what it rejects; a transport sets its logger here.
        self.log: Callable[[str], None] = _ignore

    @property
    def params(self) -> Dict[str, Any]:
        """Return the controller's current parameters."""
        return self.controller.params

    def subscriptions(self) -> Dict[str, Handler]:
        """Return the own and neighbours' odometry, and the parameter topic."""
        subs: Dict[str, Handler] = {odom_topic(self.robot): self.odom_callback}
        for other in self.params['neighbours']:
            subs[odom_topic(other)] = self._neighbour_callback(other)
        subs[parameter_topic(self.robot)] = self.parameter_callback
        return subs

    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""
        return [cmd_vel_topic(self.robot), status_topic(self.robot)]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the control timer."""
        return [(1.0 / self.params['rate_hz'], self.timer_callback)]

    def odom_callback(self, msg: Odometry, now: float) -> List[Publication]:
        """Store this robot's pose and when it arrived."""
        self._poses[self.robot] = (msg.x, msg.y, msg.phi)
        self._own_stamp = now
        return []

    def _neighbour_callback(self, other: str) -> Handler:
        def callback(msg: Odometry, now: float) -> List[Publication]:
            self._poses[other] = (msg.x, msg.y, msg.phi)
            return []
        return callback

    def parameter_callback(self, msg: ParameterChange, now: float) -> List[Publication]:
        """
        Apply a parameter change from the parameter topic, as a ROS parameter change is applied.

        The types are checked strictly (an integer is not a double, as in ROS 2); a rejected
        change, or one addressed to another node, leaves every parameter as it was and is
        logged.
        """
        if msg.node != self.fqn:
            result = SetResult(False, f'addressed to node {msg.node!r}, not {self.fqn}')
        else:
            result = self.set_parameters(dict(msg.values), strict=True)
        self.last_parameter_result = result
        if not result.successful:
            self.log(f'rejected parameters {dict(msg.values)}: {result.reason}')
        return []

    def set_parameters(self, values: Mapping[str, Any], strict: bool = False) -> SetResult:
        """Validate and apply parameters atomically; on failure keep the old ones."""
        try:
            self.controller.set_parameters(values, strict=strict)
        except ParameterError as exc:
            return SetResult(False, str(exc))
        return SetResult(True)

    def timer_callback(self, now: float) -> List[Publication]:
        """Solve one step and publish the command and the status."""
        pose = self._poses.get(self.robot)
        if pose is None or now - self._own_stamp > self.params['odom_timeout']:
            return self.idle(now, 'no odometry yet' if pose is None else (
                f'odometry stale ({now - self._own_stamp:.3f} s > odom_timeout)'))
        neighbours = [p for name, p in self._poses.items() if name != self.robot]
        res = self.controller.compute(pose, neighbours)
        return self._publish(now, res.v, res.omega, res.status, res.upsilon, res.lie_norm,
                             res.slack, res.solve_time, res.phi_term, res.reason, res.deadlock)

    def idle(self, now: float, reason: str) -> List[Publication]:
        """Publish a zero command and a ``stopped`` status that says why."""
        return self._publish(now, 0.0, 0.0, 'stopped', 0.0, 0.0, 0.0, 0.0, 0.0, reason)

    def waiting(self, now: float) -> List[Publication]:
        """Say, once a second, that simulated time has not started (a zero command)."""
        return self.idle(now, 'waiting for /clock (use_sim_time is true)')

    def _publish(self, now: float, v: float, omega: float, status: str, upsilon: float,
                 lie_norm: float, slack: float, solve_time: float, phi_term: float,
                 reason: str, deadlock: str = 'none') -> List[Publication]:
        report = ControllerStatus(now, self.robot, self.params['stage'], upsilon, lie_norm,
                                  status, slack, solve_time, phi_term, reason, deadlock)
        return [(cmd_vel_topic(self.robot), Velocity(now, v, omega)),
                (status_topic(self.robot), report)]


class SimulatorLogic:
    """The unicycle simulator node: commands in; odometry and rule violations out every ``dt``."""

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.fleet = UnicycleFleet(params)
        self.params = self.fleet.params
        self.last_report: Optional[StepReport] = None
        #: Smallest distance between collision centres over every step so far (m).
        self.min_pair_distance = self.fleet.collisions()[1]

    def subscriptions(self) -> Dict[str, Handler]:
        """Return every robot's ``cmd_vel``."""
        return {cmd_vel_topic(name): self._command_callback(i)
                for i, name in enumerate(self.fleet.names)}

    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""
        return [*(odom_topic(name) for name in self.fleet.names), EVENTS_TOPIC, CLOCK_TOPIC]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the integration timer."""
        return [(self.params['dt'], self.timer_callback)]

    def _command_callback(self, index: int) -> Handler:
        # Commands are timed on the simulator's own clock, which the timeout is measured on.
        def callback(msg: Velocity, now: float) -> List[Publication]:
            self.fleet.set_command(index, msg.v, msg.omega, self.fleet.time)
            return []
        return callback

    def start(self) -> List[Publication]:
        """Return what the simulator publishes when it starts: the poses, and time 0."""
        return [*self.odometry(self.fleet.time), (CLOCK_TOPIC, Clock(self.fleet.time))]

    def odometry(self, now: float) -> List[Publication]:
        """Return every robot's current odometry."""
        f = self.fleet
        return [(odom_topic(name), Odometry(now, *f.pose(i), float(f.applied[i, 0]),
                                            float(f.applied[i, 1])))
                for i, name in enumerate(f.names)]

    def timer_callback(self, now: float) -> List[Publication]:
        """
        Integrate one step, then publish odometry, any rule violation and the time reached.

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


class SupervisorLogic:
    """
    Algorithm 1 over the fleet: controller statuses in, stage switches and fleet status out.

    With ``markers_hz > 0`` it also takes every robot's odometry and publishes the fleet's
    markers (``/fleet/markers``): the boundary of G, built once, and each robot's virtual
    point, safety disc, headings and stage.
    """

    def __init__(self, params: Mapping[str, Any], strict: bool = False) -> None:
        self.params = validate_parameters(SUPERVISOR, params, strict=strict)
        self.algorithm = Algorithm1(self.params['robots'], self.params['mu_large'],
                                    resolve_mu_safe(self.params), self.params['deadlock.delta'])
        self.switches: List[Any] = []
        #: The last switch sent to each robot and when; resent while the robot reports another.
        self._sent: Dict[str, Tuple[ParameterChange, float]] = {}
        #: Each robot's last reported deadlock state (``none``, ``stalled``, ``detour``).
        self.deadlocks: Dict[str, str] = {name: 'none' for name in self.params['robots']}
        #: Each robot's last odometry and last reported phi_term (for the markers).
        self.poses: Dict[str, Odometry] = {}
        self.phi_terms: Dict[str, float] = {}
        self.markers_on = self.params['markers_hz'] > 0.0
        self._boundary = supervisor_boundary(self.params) if self.markers_on else None

    def subscriptions(self) -> Dict[str, Handler]:
        """Return every robot's status topic, and its odometry when markers are on."""
        subs: Dict[str, Handler] = {status_topic(name): self.status_callback
                                    for name in self.params['robots']}
        if self.markers_on:
            subs.update({odom_topic(name): self._odom_callback(name)
                         for name in self.params['robots']})
        return subs

    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""
        return [*(parameter_topic(name) for name in self.params['robots']), FLEET_STATUS_TOPIC,
                *([MARKERS_TOPIC] if self.markers_on else [])]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the fleet status timer, and the markers timer when markers are on."""
        timers: List[Tuple[float, Handler]] = [(1.0 / self.params['rate_hz'],
                                                self.timer_callback)]
        if self.markers_on:
            timers.append((1.0 / self.params['markers_hz'], self.markers_callback))
        return timers

    def _odom_callback(self, robot: str) -> Handler:
        def callback(msg: Odometry, now: float) -> List[Publication]:
            self.poses[robot] = msg
            return []
        return callback

    def status_callback(self, msg: ControllerStatus, now: float) -> List[Publication]:
        """
        Advance the robot's stage machine; publish the switch it causes.

        A controller that still reports another stage ``switch_retry`` s after its last switch
        (the change was lost, or the controller restarted) is sent that switch again.
        """
        if msg.robot not in self.deadlocks:
            return []
        self.deadlocks[msg.robot] = msg.deadlock
        if msg.qp_status != 'stopped':
            self.phi_terms[msg.robot] = msg.phi_term
        if msg.stage != self.algorithm.stage(msg.robot):
            return self._resend(msg.robot, now)
        if msg.qp_status == 'stopped' and msg.reason:
            return []
        switch = self.algorithm.report(msg.robot, msg.stage, msg.upsilon, msg.lie_norm, now)
        if switch is None:
            return []
        self.switches.append(switch)
        change = ParameterChange(now, tuple(switch.parameters().items()),
                                 controller_fqn(switch.robot))
        self._sent[switch.robot] = (change, now)
        return [(parameter_topic(switch.robot), change)]

    def _resend(self, robot: str, now: float) -> List[Publication]:
        sent = self._sent.get(robot)
        if sent is None or now - sent[1] < self.params['switch_retry']:
            return []
        change = ParameterChange(now, sent[0].values, sent[0].node)
        self._sent[robot] = (change, now)
        return [(parameter_topic(robot), change)]

    def timer_callback(self, now: float) -> List[Publication]:
        """Publish every robot's stage."""
        stages = tuple((r, self.algorithm.stage(r)) for r in self.params['robots'])
        stalled = tuple(r for r, state in self.deadlocks.items() if state != 'none')
        return [(FLEET_STATUS_TOPIC, FleetStatus(now, stages, self.algorithm.all_converged,
                                                 stalled))]

    def markers_callback(self, now: float) -> List[Publication]:
        """Publish the markers of G and of every robot heard from (none when markers are off)."""
        if self._boundary is None:
            return []
        stages = {r: self.algorithm.stage(r) for r in self.params['robots']}
        return [(MARKERS_TOPIC, fleet_markers(now, self._boundary, self.params['robots'],
                                              self.poses, stages, self.phi_terms,
                                              self.params['nid.l'],
                                              self.params['safety.distance']))]

    @property
    def done(self) -> bool:
        """Return whether every robot has converged."""
        return self.algorithm.all_converged
