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
Every robot's controller in one node logic, stepped together: the fleet controller, without ROS.

The rclpy executable is :mod:`wpfcbf_ros.ros.fleet_controller_node`. Each robot keeps its own
:class:`~wpfcbf_ros.nodes.controller.ControllerLogic` (its parameters, input checks, stale
odometry, stages, admission and status), so the topics, messages and parameter handling are
those of one controller node per robot. What changes is the step: the robots due together are
computed by one :class:`~wpfcbf_ros.fleet.batch.FleetController` call, and a robot's odometry is
received once, for every robot that avoids it.

When robots are due
    Under ``control.trigger: timer`` at every tick of one timer at the fastest robot's
    ``rate_hz``. Under ``odometry`` a robot is due when its own odometry arrives (at most at
    about ``rate_hz``, as for one controller), and the due robots are stepped once the odometry
    of the same instant has come from every robot that was heard from within
    :data:`AWAIT_PERIODS` control periods (a simulator or a motion-capture system publishes the
    fleet's poses together), or at the next tick if some never comes. The batch then sees every
    neighbour at the same instant as the own pose.

Which robots the batch computes
    A due robot's command is taken from the batch when the batch computes exactly what its own
    controller would: ``qp.solver: exact``, its neighbours are every other robot of the fleet
    with a known pose (at the poses it knows), none is older than its own pose (no reach
    growth), and its step parameters (all but the per-robot ones of :data:`PER_ROBOT`) are
    those of the batch. Robots with the same step parameters share one batch, so a runtime
    change of one robot's gains moves it to a batch of its own. Any other robot is stepped
    alone by its own controller, as one controller node steps it; so is a robot the batch
    stops, so that the status gives the controller's reason, and a robot its controller holds
    back without solving (disabled by ``~/enable``; in ``mode: filter`` without a fresh
    nominal command). In ``mode: filter`` the batch filters each robot's nominal command.

The batch's stall detector counts a step for every robot of the batch, as one controller per
robot counts its own steps when every robot is stepped at every batch (the normal case). A robot
that is not due while the others are stepped (its odometry missed a tick) counts one step more
there; a robot stepped alone uses its own controller's detector.
"""

import math
import time
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple

import numpy as np

from wpfcbf_ros.control.controller import ControlResult
from wpfcbf_ros.control.rows import FAMILIES
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.fleet.batch import FleetController, FleetResult
from wpfcbf_ros.nodes.controller import (ControllerLogic, FleetPoseIntake, Pose, share_odometry,
                                         StepInputs, TRIGGER_SLACK)
from wpfcbf_ros.nodes.diagnostics import DiagnosticRecord
from wpfcbf_ros.nodes.logic import Handler, NodeLogic, odometry_problem, Publication, Service
from wpfcbf_ros.nodes.messages import FleetPoses, Odometry, ParameterChange
from wpfcbf_ros.nodes.topics import (admission_topic, CMD_VEL, cmd_vel_nominal_topic,
                                     FLEET_POSES_TOPIC, odom_topic, parameter_topic, route)

__all__ = ['AWAIT_PERIODS', 'PER_ROBOT', 'FleetControllerLogic']

#: Under the odometry trigger, the due robots wait for the odometry of every robot heard from
#: within this many control periods before the newest due pose.
AWAIT_PERIODS = 1.5

#: Parameters that may differ between the robots of one batch: the batch takes the weights of
#: each robot, and the others are read by each robot's own node logic, not by the step.
PER_ROBOT = frozenset({
    'robot_name', 'neighbours', 'pose_source', 'fleet_order', 'stage', 'barrier.mu1',
    'barrier.mu2', 'control.trigger',
    'odom_timeout', 'neighbour_timeout', 'neighbour_timeout_action', 'cmd_vel_stamped',
    'allow_unsafe_changes', 'use_sim_time', 'executor'})

_Key = Tuple[Tuple[str, Any], ...]


def _step_key(params: Mapping[str, Any]) -> _Key:
    """Return the step parameters of a robot, hashable: what its batch must share."""
    return tuple(sorted((name, tuple(value) if isinstance(value, list) else value)
                        for name, value in params.items() if name not in PER_ROBOT))


class FleetControllerLogic(NodeLogic):
    """
    The controllers of several robots in one node, their steps batched.

    ``members`` are the robots' controller logics, each built from its robot's parameters as
    for one controller node per robot; ``params`` the fleet node's own (``robots``,
    ``use_sim_time``: what a transport reads). A transport that changes a member's parameters
    other than through its parameter topic calls :meth:`refresh` after, so that the batches
    follow.
    """

    kind = 'fleet controller'

    def __init__(self, members: Iterable[ControllerLogic] = (),
                 params: Optional[Mapping[str, Any]] = None) -> None:
        super().__init__()
        self._params = dict(params or {})
        #: The robots' controller logics, by robot.
        self.members: Dict[str, ControllerLogic] = {}
        self._takers: Dict[str, List[ControllerLogic]] = {}
        #: The takers of each robot's odometry but its own controller: those that avoid it.
        self._avoiders: Dict[str, List[ControllerLogic]] = {}
        #: The members on ``pose_source: fleet_poses`` and their places in ``/fleet/poses``, in
        #: that order.
        self._pose_takers: List[Tuple[ControllerLogic, int]] = []
        #: Each member's step parameters, and whether the batch can solve its QP.
        self._keys: Dict[str, _Key] = {}
        self._exact: Dict[str, bool] = {}
        self._batches: Dict[_Key, FleetController] = {}
        #: Every robot whose odometry a member takes, in the order of the batch's arrays.
        self._order: List[str] = []
        self._index: Dict[str, int] = {}
        #: Due robots (odometry trigger), each with the time it became due.
        self._pending: Dict[str, float] = {}
        self._newest = -math.inf
        #: The stamp of the last odometry heard from each robot, taken or not.
        self._heard: Dict[str, float] = {}
        #: Each member's re-enables the batches have taken note of (a fresh stall window).
        self._resumes: Dict[str, int] = {}
        #: Batched steps so far, and steps of a robot by its own controller.
        self.batches = 0
        self.alone = 0
        for member in members:
            self.add(member)

    def add(self, member: ControllerLogic) -> None:
        """Take ``member``'s robot into the fleet."""
        robot = member.robot
        if robot in self.members:
            raise ValueError(f'robot {robot!r} is in the fleet twice')
        order = member.view.fleet_order
        if member.view.pose_source == 'fleet_poses' and any(
                m.view.pose_source == 'fleet_poses' and m.view.fleet_order != order
                for m in self.members.values()):
            raise ParameterError('fleet_order', f'expected the same order for every robot on '
                                                f'/fleet/poses, got {list(order)} for {robot}')
        self.members[robot] = member
        if member.view.pose_source == 'fleet_poses':      # read-only: for good
            self._pose_takers.append((member, order.index(robot)))
            self._pose_takers.sort(key=lambda taker: taker[1])
        for source in (robot, *member.view.neighbours):
            self._takers.setdefault(source, []).append(member)
            if source != robot:
                self._avoiders.setdefault(source, []).append(member)
            if source not in self._index:
                self._index[source] = len(self._order)
                self._order.append(source)
        self.refresh(robot)

    def subscriptions(self) -> Dict[str, Handler]:
        """Return each robot's odometry once, and each member's parameter and admission topics."""
        subs = self.shared_subscriptions()
        for robot in self.members:
            subs.update(self.own_subscriptions(robot))
        return subs

    def own_subscriptions(self, robot: str) -> Dict[str, Handler]:
        """Return the topics of ``robot``'s own node: its odometry, parameters and admission."""
        member = self.members[robot]
        subs: Dict[str, Handler] = {parameter_topic(robot): self.parameter_handler(robot)}
        if member.view.pose_source == 'odometry':
            subs[odom_topic(robot)] = self.odometry_handler(robot)
        if member.view.deadlock.admission == 'supervisor':
            subs[admission_topic(robot)] = member.admission_callback
        if member.view.mode == 'filter':
            subs[cmd_vel_nominal_topic(robot)] = member.nominal_callback
        return subs

    def services(self) -> Dict[str, Service]:
        """Return the members' services: each robot's ``~/enable``."""
        return {name: service for member in self.members.values()
                for name, service in member.services().items()}

    def shared_subscriptions(self) -> Dict[str, Handler]:
        """
        Return the odometry of the neighbours that are not members (no node of their own).

        With members on ``pose_source: fleet_poses``, ``/fleet/poses`` as well: it gives them
        every pose at once.
        """
        subs: Dict[str, Handler] = {
            odom_topic(source): self.odometry_handler(source) for source in self._order
            if source not in self.members}
        if self._pose_takers:
            subs[FLEET_POSES_TOPIC] = self.fleet_poses_callback
        return subs

    def publications(self) -> List[str]:
        """Return every member's command and status topics."""
        return [topic for member in self.members.values() for topic in member.publications()]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the fleet's one timer, at the fastest member's ``rate_hz``."""
        if not self.members:
            return []
        return [(1.0 / max(m.view.rate_hz for m in self.members.values()),
                 self.timer_callback)]

    def odometry_handler(self, source: str) -> Handler:
        """Return the handler of robot ``source``'s odometry: every member that takes it."""
        def callback(msg: Odometry, now: float) -> List[Publication]:
            self._take(source, msg, now)
            return self._step_if_complete(now)
        return callback

    def fleet_poses_callback(self, msg: FleetPoses, now: float) -> List[Publication]:
        """
        Give each pose of ``/fleet/poses`` to the members on ``pose_source: fleet_poses``.

        Every pose is taken as its robot's odometry would be, then the due robots are stepped
        once: the poses are of one instant, so there is nothing to wait for.
        """
        takers = self._pose_takers
        # every taker checks (and counts a rejection); add() made their fleet_order one
        if not takers or not all([m.accept_fleet_poses(msg) for m, _ in takers]):
            return []
        poses = msg.poses
        intake = FleetPoseIntake.of(poses)
        heard = self._heard
        for source, pose in zip(takers[0][0].view.fleet_order, poses, strict=True):
            if math.isfinite(pose.stamp):
                heard[source] = pose.stamp
        for member, own in takers:
            if member.take_fleet_poses(intake, now) and member.triggered(now):
                self._pending.setdefault(member.robot, now)
                self._newest = max(self._newest, poses[own].stamp)
        return self._step_if_complete(now)

    def _take(self, source: str, msg: Odometry, now: float) -> None:
        """Give robot ``source``'s odometry to every member that takes it."""
        if math.isfinite(msg.stamp):
            self._heard[source] = msg.stamp
        checked = odometry_problem(msg) is None
        if checked:
            share_odometry(self._avoiders.get(source, ()), source, msg, now)
        else:                                       # each member counts the rejection
            for member in self._avoiders.get(source, ()):
                member.take_odometry(source, msg, now)
        own = self.members.get(source)
        if own is not None and own.take_odometry(source, msg, now, checked) and \
                own.triggered(now):
            self._pending.setdefault(source, now)
            self._newest = max(self._newest, msg.stamp)

    def _step_if_complete(self, now: float) -> List[Publication]:
        """Step the due robots if every member heard from lately has reported the newest pose."""
        if self._pending and self._complete():
            return self._step(now, list(self._pending))
        return []

    def parameter_handler(self, robot: str) -> Handler:
        """Return the handler of ``robot``'s parameter topic (its controller's, then the batch)."""
        member = self.members[robot]

        def callback(msg: ParameterChange, now: float) -> List[Publication]:
            out = member.parameter_callback(msg, now)
            self.refresh(robot)
            return out
        return callback

    def refresh(self, robot: str) -> None:
        """Take note of a change of ``robot``'s parameters (which batch it joins)."""
        member = self.members[robot]
        key = self._keys[robot] = _step_key(member.params)
        exact = self._exact[robot] = member.view.qp.solver == 'exact'
        if exact and key not in self._batches:     # built now, not in the robot's next step
            self._batches[key] = FleetController(member.params)

    def _complete(self) -> bool:
        """Return whether every member heard from lately has reported the newest instant."""
        newest = self._newest
        for robot, member in self.members.items():
            heard = self._heard.get(robot, -math.inf)
            if heard < newest and robot not in self._pending and \
                    newest - heard <= AWAIT_PERIODS / member.view.rate_hz:
                return False
        return True

    def timer_callback(self, now: float) -> List[Publication]:
        """
        Stop the robots without fresh odometry, and step the due ones.

        Due: under the ``timer`` trigger every robot whose period has passed since its last
        step; under ``odometry`` those that waited half a period for the rest of the fleet.
        """
        out: List[Publication] = []
        due: List[str] = []
        for robot, member in self.members.items():
            stopped = member.watchdog(now)
            v = member.view
            if stopped:
                out.extend(stopped)
                self._pending.pop(robot, None)
            elif v.control.trigger == 'timer':
                if now - member.last_step >= TRIGGER_SLACK / v.rate_hz:
                    due.append(robot)
            elif now - self._pending.get(robot, math.inf) >= 0.5 / v.rate_hz:
                due.append(robot)
        if due:
            out.extend(self._step(now, due))
        return _commands_first(out)

    def _step(self, now: float, due: List[str]) -> List[Publication]:
        """Step the robots ``due`` at ``now``: in batches where exact, the others alone."""
        for robot in due:
            self._pending.pop(robot, None)
        if not self._pending:
            self._newest = -math.inf
        out: List[Publication] = []
        steps: Dict[str, StepInputs] = {}
        for robot in due:
            step = self.members[robot].begin_step(now)
            if step.stop:
                out.extend(self.members[robot].idle(now, step.stop))
            else:
                steps[robot] = step
        poses = self._poses()
        groups: Dict[_Key, List[str]] = {}
        for robot, step in steps.items():
            if self._batchable(robot, step, poses, now):
                groups.setdefault(self._keys[robot], []).append(robot)
        results: Dict[str, ControlResult] = {}
        for key, robots in groups.items():
            results.update(self._batch(key, robots, poses))
        for robot, step in steps.items():
            member = self.members[robot]
            result = results.get(robot)
            if result is None:
                self.alone += 1
                result = member.solve(step, now)
            out.extend(member.publish_result(now, result))
        return _commands_first(out)

    def _poses(self) -> Dict[str, Pose]:
        """Return the last pose of every robot heard from, as its own node (or a taker) took it."""
        poses = {}
        for robot in self._order:
            member = self.members.get(robot) or self._takers[robot][0]
            pose = member.pose_of(robot)
            if pose is not None:
                poses[robot] = pose
        return poses

    def _batchable(self, robot: str, step: StepInputs, poses: Dict[str, Pose],
                   now: float) -> bool:
        """Return whether the batch computes exactly what ``robot``'s own controller would."""
        member = self.members[robot]
        if not self._exact[robot] or len(step.names) != len(poses) - 1 or any(step.growth) \
                or member.held_back(now):
            return False
        return tuple(map(poses.get, step.names)) == step.neighbours

    def _batch(self, key: _Key, robots: List[str], poses: Dict[str, Pose]
               ) -> Dict[str, ControlResult]:
        """Step ``robots`` (one step key) in one call; return the answers it did not stop."""
        start = time.perf_counter()
        fleet = self._batches[key]
        n = len(self._order)
        array = np.full((n, 3), np.nan)
        mu1 = np.full(n, fleet.view.barrier.mu1)
        mu2 = np.full(n, fleet.view.barrier.mu2)
        held = np.zeros(n, dtype=bool)
        gates = np.zeros((n, 2))
        senses = np.ones(n)
        nominal = np.zeros((n, 2))
        for robot, pose in poses.items():
            array[self._index[robot]] = pose
        for robot, member in self.members.items():
            i = self._index[robot]
            barrier = member.view.barrier
            mu1[i], mu2[i] = barrier.mu1, barrier.mu2
            if member.nominal is not None:
                nominal[i] = member.nominal.v, member.nominal.omega
            if member.resumes != self._resumes.get(robot, 0):
                self._resumes[robot] = member.resumes
                for batch in self._batches.values():
                    batch.restart_progress(i)
            own = poses.get(robot)
            target = None if own is None or fleet.entry is None else member.hold_target(own)
            if target is not None:
                held[i], gates[i], senses[i] = True, target[:2], target[2]
        result = fleet.compute(array, mu1, mu2, (held, gates, senses)
                               if fleet.entry is not None else None, nominal)
        self.batches += 1
        per_robot = (time.perf_counter() - start) / len(robots)
        answers = _answers(result, [self._index[robot] for robot in robots], per_robot)
        return {robot: answer for robot, answer in zip(robots, answers, strict=True)
                if answer.status != 'stopped'}

    def diagnostics(self, now: float) -> List[DiagnosticRecord]:
        """Return every member's status on ``/diagnostics`` (one per robot, as its own node)."""
        return [record for member in self.members.values()
                for record in member.diagnostics(now)]


def _answers(result: FleetResult, robots: List[int], solve_time: float) -> List[ControlResult]:
    """Return the answers of ``robots`` (indices) of a batched step as their controllers would."""
    def values(array: np.ndarray) -> List[Any]:
        return array[robots].tolist()        # Python numbers, as float() and int() give them
    families = [kind.name.lower() for kind in FAMILIES]
    actives = [()] * len(robots) if result.active is None else \
        [tuple(zip(families, counts, strict=True)) for counts in values(result.active)]
    statuses, deadlocks = result.status_names(), result.deadlock_names()
    return [ControlResult(v=v, omega=omega, status=statuses[i], upsilon=upsilon,
                          lie_norm=lie_norm, slack=slack, phi_term=phi_term,
                          neighbours_used=neighbours, solve_time=solve_time,
                          deadlock=deadlocks[i], active=active)
            for i, v, omega, upsilon, lie_norm, slack, phi_term, neighbours, active
            in zip(robots, values(result.v), values(result.omega), values(result.upsilon),
                   values(result.lie_norm), values(result.slack), values(result.phi_term),
                   values(result.neighbours), actives, strict=True)]


def _commands_first(publications: Iterable[Publication]) -> List[Publication]:
    """Return the publications with the commands before the statuses (a command waits less)."""
    out = list(publications)
    return [p for p in out if route(p[0]).spec is CMD_VEL] + \
        [p for p in out if route(p[0]).spec is not CMD_VEL]
