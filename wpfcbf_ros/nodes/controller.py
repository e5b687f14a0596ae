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
One robot's controller node, without ROS: odometry in, ``cmd_vel`` and status out.

The rclpy executable is :mod:`wpfcbf_ros.ros.controller_node`; over DDS it is
``wpfcbf node controller``.
"""

from dataclasses import dataclass, replace
import math
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from wpfcbf_ros.control.controller import ControlResult, FcbfController
from wpfcbf_ros.control.rows import virtual_point_speed
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.diagnostics import controller_record, ControllerStep, DiagnosticRecord
from wpfcbf_ros.fleet.admission import virtual_points
from wpfcbf_ros.nodes.logic import (Handler, NodeLogic, odometry_problem, Publication,
                                    Service, SET_BOOL, SetResult)
from wpfcbf_ros.nodes.messages import (Admission, ControllerStatus, FleetPoses, Odometry,
                                       ParameterChange, SetBoolRequest, SetBoolResponse,
                                       Velocity)
from wpfcbf_ros.nodes.topics import (admission_topic, cmd_vel_nominal_topic, cmd_vel_topic,
                                     controller_fqn, FLEET_POSES_TOPIC, odom_topic,
                                     parameter_topic, status_topic)
from wpfcbf_ros.params.safety import check_request, check_runtime_change
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import ControllerParameters

__all__ = ['DISABLED', 'STALE_PERIODS', 'TRIGGER_SLACK', 'ControllerLogic', 'FleetPoseIntake',
           'Pose', 'StepInputs', 'share_odometry']

#: The stop reason of a disabled controller (``~/enable`` false).
DISABLED = 'disabled (~/enable)'


#: Under the odometry trigger, a compute waits at least this fraction of 1 / rate_hz after the
#: last one (odometry every dt = 0.033 s must not be halved by a 30 Hz rate); a status at
#: ``status.rate_hz`` likewise.
TRIGGER_SLACK = 0.9

#: A neighbour whose pose is more than this many control periods older than the own is listed
#: stale in the status.
STALE_PERIODS = 2.0

#: A pose (x, y, phi) of a robot centre (m, rad).
Pose = Tuple[float, float, float]


@dataclass(frozen=True)
class FleetPoseIntake:
    """
    The poses of one ``/fleet/poses`` message, checked once for every controller that takes it.

    ``checked[i]``: :func:`~wpfcbf_ros.nodes.logic.odometry_problem` finds nothing in
    ``poses[i]``; ``planar[i]`` is its ``(x, y, phi)``. ``stamp`` is the stamp every pose has
    when each is checked (the poses of a message are of its instant), else None.
    """

    poses: Sequence[Odometry]
    checked: Sequence[bool]
    planar: Sequence[Pose]
    stamp: Optional[float]

    @classmethod
    def of(cls, poses: Sequence[Odometry]) -> 'FleetPoseIntake':
        """Return the intake of ``poses``, each checked."""
        checked = [odometry_problem(pose) is None for pose in poses]
        stamps = {pose.stamp for pose in poses}
        stamp = stamps.pop() if len(stamps) == 1 and all(checked) else None
        return cls(poses, checked, [(pose.x, pose.y, pose.phi) for pose in poses], stamp)


@dataclass(frozen=True)
class StepInputs:
    """
    What one robot's control step is computed from, as its controller node knows it.

    ``neighbours`` are the poses of the robots ``names`` (those heard from so far), ``growth``
    how far each may have moved since (m), ``hold`` the gate and sense while the robot is held
    outside G (else None). ``stop`` says why the robot stops instead of computing (a neighbour
    lost), else it is empty.
    """

    pose: Pose
    names: Tuple[str, ...]
    neighbours: Tuple[Pose, ...]
    growth: Tuple[float, ...]
    hold: Optional[Tuple[float, ...]]
    stop: str = ''


class ControllerLogic(NodeLogic):
    """
    One robot's controller node: odometry in, ``cmd_vel`` and status out at ``rate_hz``.

    Own odometry older than ``odom_timeout`` (or none yet) gives a zero command with status
    ``stopped``. A neighbour's pose older than the own pose is avoided by its reachable set
    (its safety distance grown by its reach since its stamp), and past ``neighbour_timeout``
    the robot stops or keeps the growing disc (``neighbour_timeout_action``). Parameter
    changes on the parameter topic are taken only when addressed to this node
    (``/<robot>/controller``), and only for Algorithm 1's parameters; once running, no change
    may weaken safety (:mod:`~wpfcbf_ros.params.safety`). Invalid odometry is rejected,
    counted by reason in ``rejected`` and reported in the status (``rejected_inputs``).

    With ``control.trigger: timer`` the command is computed at every tick of the ``rate_hz``
    timer, from the latest odometry. With ``odometry`` it is computed as the robot's own odometry
    arrives (at most at about ``rate_hz``: a message sooner than ``TRIGGER_SLACK / rate_hz``
    after the last compute waits for the next), and the timer is only a watchdog: stale or
    missing odometry still gives a zero command within ``odom_timeout``.

    With ``mode: filter`` the robot takes a nominal command on ``cmd_vel_nominal`` and publishes
    the nearest command its certificates allow
    (:meth:`~wpfcbf_ros.control.controller.FcbfController.filter`); no nominal yet, or one older
    than ``filter.nominal_timeout`` by the node's clock, gives a zero command with status
    ``stopped`` and a reason. The service ``~/enable`` (std_srvs/SetBool) disables the
    controller (zero commands, status ``stopped``, reason :data:`DISABLED`, ``enabled`` false)
    and enables it again, with a fresh stall-detection window.
    """

    kind = 'controller'

    def __init__(self, params: Mapping[str, Any], strict: bool = False) -> None:
        super().__init__()
        self.controller = FcbfController(params, strict=strict)
        name = self.controller.view.robot_name
        if not name:
            raise ParameterError('robot_name', 'expected the name of this robot, got an empty '
                                               'string')
        self.robot = name
        self.fqn = controller_fqn(name)
        view = self.controller.view
        order = view.fleet_order
        if view.pose_source == 'fleet_poses':
            missing = [n for n in (name, *view.neighbours) if n not in order]
            if missing:
                raise ParameterError('fleet_order', f'expected this robot and every neighbour '
                                                    f'(pose_source: fleet_poses), missing '
                                                    f'{", ".join(missing)}')
        #: The neighbours in ``/fleet/poses`` (``pose_source: fleet_poses``), their indices
        #: there, then this robot's index there.
        self._fleet_names = tuple(n for n in view.neighbours if n in order)
        self._fleet_positions = tuple(order.index(n) for n in self._fleet_names)
        self._own_index = order.index(name) if name in order else -1
        self._cmd_vel_topic = cmd_vel_topic(name)
        self._status_topic = status_topic(name)
        self._poses: Dict[str, Tuple[float, float, float]] = {}
        self._own_stamp = -math.inf
        self._computed = -math.inf
        self.last_parameter_result = SetResult(True)
        #: The stamp of the last odometry accepted from each robot.
        self._stamps: Dict[str, float] = {}
        #: The newest of the neighbours' stamps in :attr:`_stamps`.
        self._newest_neighbour = -math.inf
        #: The neighbours heard from, in the order first heard, and len(_poses) then.
        self._names: Tuple[Tuple[str, ...], int] = ((), 0)
        #: Neighbours whose pose was a control period older than the own pose, last step.
        self.stale: Tuple[str, ...] = ()
        #: The supervisor's last word (``deadlock.admission: supervisor``); None before any.
        self.admission: Optional[Admission] = None
        #: What the last status published said that :meth:`status_due` compares, and its stamp.
        self._status_sent: Tuple[Any, float] = (None, -math.inf)
        #: Whether the controller publishes computed commands (``~/enable``), else zero.
        self.enabled = True
        #: Times the controller was enabled again after being disabled.
        self.resumes = 0
        #: The last nominal command (``mode: filter``), stamped when it arrived; None before any.
        self.nominal: Optional[Velocity] = None

    @property
    def params(self) -> Dict[str, Any]:
        """Return the controller's current parameters."""
        return self.controller.params

    @property
    def view(self) -> ControllerParameters:
        """Return the typed view of the controller's current parameters."""
        return self.controller.view

    def subscriptions(self) -> Dict[str, Handler]:
        """Return the poses (own and neighbours'), and the parameter topic."""
        subs: Dict[str, Handler]
        if self.view.pose_source == 'fleet_poses':
            subs = {FLEET_POSES_TOPIC: self.fleet_poses_callback}
        else:
            subs = {odom_topic(self.robot): self.odom_callback}
            for other in self.view.neighbours:
                subs[odom_topic(other)] = self._neighbour_callback(other)
        subs[parameter_topic(self.robot)] = self.parameter_callback
        if self.view.deadlock.admission == 'supervisor':
            subs[admission_topic(self.robot)] = self.admission_callback
        if self.view.mode == 'filter':
            subs[cmd_vel_nominal_topic(self.robot)] = self.nominal_callback
        return subs

    def services(self) -> Dict[str, Service]:
        """Return ``~/enable`` (std_srvs/SetBool)."""
        return {f'{self.fqn}/enable': Service(SET_BOOL, SetBoolRequest, self.enable_callback)}

    def enable_callback(self, request: SetBoolRequest, now: float
                        ) -> Tuple[SetBoolResponse, List[Publication]]:
        """
        Enable (``data`` true) or disable the controller; a disabled one stops the robot at once.

        Enabling again restarts the stall detector's window (the pause is no lack of progress);
        the nominal command's age is judged as ever, so one older than
        ``filter.nominal_timeout`` still gives a zero command.
        """
        wanted = bool(request.data)
        if wanted == self.enabled:
            return SetBoolResponse(True, f'already {"enabled" if wanted else "disabled"}'), []
        self.enabled = wanted
        if not wanted:
            self.info('disabled: publishing zero commands until enabled again')
            return SetBoolResponse(True, 'disabled'), self.idle(now, DISABLED)
        self.resumes += 1
        self.controller.restart_progress()
        self.info('enabled again')
        return SetBoolResponse(True, 'enabled'), []

    def nominal_callback(self, msg: Velocity, now: float) -> List[Publication]:
        """Store the nominal command, stamped with its arrival (a non-finite one is rejected)."""
        if not (math.isfinite(msg.v) and math.isfinite(msg.omega)):
            self.reject('non-finite nominal command')
            return []
        self.nominal = Velocity(now, msg.v, msg.omega)
        return []

    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""
        return [cmd_vel_topic(self.robot), status_topic(self.robot)]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the control timer."""
        return [(1.0 / self.view.rate_hz, self.timer_callback)]

    def odom_callback(self, msg: Odometry, now: float) -> List[Publication]:
        """Store this robot's pose and when it arrived; compute now under the odometry trigger."""
        if not self.take_odometry(self.robot, msg, now) or not self.triggered(now):
            return []
        return self._compute(now)

    def _neighbour_callback(self, other: str) -> Handler:
        def callback(msg: Odometry, now: float) -> List[Publication]:
            self.take_odometry(other, msg, now)
            return []
        return callback

    def fleet_poses_callback(self, msg: FleetPoses, now: float) -> List[Publication]:
        """
        Take every pose from ``/fleet/poses`` as odometry is taken: the neighbours', then the own.

        The own pose then does what the own odometry does (:meth:`odom_callback`).
        """
        if not self.accept_fleet_poses(msg) or \
                not self.take_fleet_poses(FleetPoseIntake.of(msg.poses), now) or \
                not self.triggered(now):
            return []
        return self._compute(now)

    def take_fleet_poses(self, intake: FleetPoseIntake, now: float) -> bool:
        """
        Take the neighbours' poses of ``/fleet/poses``, then the own; return whether it took that.

        Each pose is taken as :meth:`take_odometry` takes its robot's odometry. When the poses
        share one stamp (:attr:`FleetPoseIntake.stamp`), newer than every neighbour's taken so
        far and at most ``odom_timeout`` ahead of ``now``, each neighbour's passes those checks,
        and all are stored in one go (a fleet controller's members take N poses each a step);
        otherwise pose by pose (:func:`share_odometry`), each refusal counted with its reason.
        """
        stamps, kept = self._stamps, self._poses
        timeout = self.view.odom_timeout
        stamp = intake.stamp
        if stamp is not None and self._newest_neighbour < stamp <= now + timeout:
            names = self._fleet_names
            stamps.update(dict.fromkeys(names, stamp))
            kept.update(zip(names, map(intake.planar.__getitem__, self._fleet_positions),
                            strict=True))
            if names:
                self._newest_neighbour = stamp
        else:
            for other, i in zip(self._fleet_names, self._fleet_positions, strict=True):
                if intake.checked[i]:
                    share_odometry((self,), other, intake.poses[i], now)
                else:
                    self.take_odometry(other, intake.poses[i], now)
        own = self._own_index
        return self.take_odometry(self.robot, intake.poses[own], now, intake.checked[own])

    def accept_fleet_poses(self, msg: FleetPoses) -> bool:
        """Return whether ``msg`` has a pose for each robot of ``fleet_order``; count it if not."""
        order = self.view.fleet_order
        if len(msg.poses) == len(order):
            return True
        self.reject(f'{FLEET_POSES_TOPIC} with {len(msg.poses)} poses for the {len(order)} '
                    f'robots of fleet_order')
        return False

    def take_odometry(self, source: str, msg: Odometry, now: float,
                      checked: bool = False) -> bool:
        """
        Store robot ``source``'s pose if :meth:`accept_odometry` takes it; return whether.

        ``checked``: the caller found no :func:`odometry_problem` in ``msg`` (a fleet controller
        checks a message once for every robot that takes it).
        """
        if not self.accept_odometry(source, msg, now, checked):
            return False
        self._poses[source] = (msg.x, msg.y, msg.phi)
        if source == self.robot:
            self._own_stamp = now
        return True

    def triggered(self, now: float) -> bool:
        """Return whether the own odometry just taken starts a step (the ``odometry`` trigger)."""
        v = self.view
        return v.control.trigger == 'odometry' and \
            now - self._computed >= TRIGGER_SLACK / v.rate_hz

    def pose_of(self, robot: str) -> Optional[Pose]:
        """Return the last pose taken from ``robot`` (this one or a neighbour), or None."""
        return self._poses.get(robot)

    @property
    def last_step(self) -> float:
        """Return when the last control step began (-inf before any)."""
        return self._computed

    def admission_callback(self, msg: Admission, now: float) -> List[Publication]:
        """
        Take the supervisor's admission of this robot (``deadlock.admission: supervisor``).

        Admission is for good: once admitted, a later ``held`` is ignored, so the FCBF's
        finite-time guarantee runs from the admission on. An admission of another robot, with a
        non-finite gate or a sense other than +1 or -1 is rejected and counted.
        """
        if msg.robot != self.robot:
            reason = 'admission of another robot'
        elif not (math.isfinite(msg.gate_x) and math.isfinite(msg.gate_y)) or \
                msg.sense not in (1.0, -1.0):
            reason = 'admission with a non-finite gate or a sense not +1 or -1'
        else:
            if self.admission is None or not self.admission.admitted:
                self.admission = msg
            return []
        self.reject(reason)
        return []

    def hold_target(self, pose: Tuple[float, float, float]) -> Optional[Tuple[float, ...]]:
        """
        Return the gate and sense a held robot circulates to, or None once it may enter G.

        None with ``deadlock.admission: off``. Before the supervisor's first word the robot
        holds where it is on the ring (its own virtual point as the gate).
        """
        if self.view.deadlock.admission != 'supervisor':
            return None
        if self.admission is None:
            r = virtual_points(np.array(pose), self.view.nid.l)[0]
            return float(r[0]), float(r[1]), 1.0
        if self.admission.admitted:
            return None
        return self.admission.gate_x, self.admission.gate_y, self.admission.sense

    def parameter_callback(self, msg: ParameterChange, now: float) -> List[Publication]:
        """
        Apply a parameter change from the parameter topic, as a ROS parameter change is applied.

        The types are checked strictly (an integer is not a double, as in ROS 2). Only
        Algorithm 1's parameters may be requested (``stage``, ``barrier.mu1``,
        ``barrier.mu2``). A rejected change, one addressed to another node, or one with other
        parameters, leaves every parameter as it was, and is counted and logged.
        """
        result = self.screen_request(msg.node, [name for name, _ in msg.values])
        if result.successful:
            result = self.set_parameters(dict(msg.values), strict=True)
        self.last_parameter_result = result
        if not result.successful:
            self.refuse_request(f'rejected parameters {dict(msg.values)}: {result.reason}')
        return []

    def screen_request(self, node: str, names: List[str],
                       me: Optional[str] = None) -> SetResult:
        """
        Return whether a parameter request may be tried.

        It must be addressed to this node (``me``, by default ``/<robot>/controller``) and carry
        only :data:`~wpfcbf_ros.params.safety.REQUESTABLE` parameters.
        """
        me = me or self.fqn
        if node != me:
            return SetResult(False, f'addressed to node {node!r}, not {me}')
        try:
            check_request(names)
        except ParameterError as exc:
            return SetResult(False, str(exc))
        return SetResult(True)

    def refuse_request(self, text: str) -> None:
        """Count a refused parameter request and log ``text``."""
        self.rejected['parameter request'] += 1
        self.log(text)

    def set_parameters(self, values: Mapping[str, Any], strict: bool = False) -> SetResult:
        """
        Validate and apply parameters atomically; on failure keep the old ones.

        The node runs, so a change that weakens a safety constraint is refused
        (:func:`~wpfcbf_ros.params.safety.check_runtime_change`).
        """
        try:
            check_runtime_change(self.params, validate_parameters(
                CONTROLLER, values, current=self.params, strict=strict))
            self.controller.set_parameters(values, strict=strict)
        except ParameterError as exc:
            return SetResult(False, str(exc))
        return SetResult(True)

    def accept_odometry(self, source: str, msg: Odometry, now: float,
                        checked: bool = False) -> bool:
        """
        Return whether odometry from robot ``source`` may be used; count it if not.

        Rejected: what :func:`odometry_problem` finds (not looked for again when ``checked``),
        a stamp more than ``odom_timeout`` ahead of the node's clock, and a stamp not after the
        last one accepted from that robot (out of order, or a duplicate), unless the node's
        clock is itself behind that stamp (time went back: a new simulation).
        """
        reason = None if checked else odometry_problem(msg)
        if reason is None:
            reason = _stamp_problem(msg.stamp, self._stamps.get(source, -math.inf), now,
                                    self.view.odom_timeout)
            if reason is None:
                self._stamps[source] = msg.stamp
                if source != self.robot:
                    self._newest_neighbour = max(self._newest_neighbour, msg.stamp)
                return True
        self.reject(f'{reason} from {source}')
        return False

    def timer_callback(self, now: float) -> List[Publication]:
        """
        Solve one step and publish the command and the status (trigger ``timer``).

        Under the ``odometry`` trigger, only stop the robot when its odometry is stale.
        """
        stopped = self.watchdog(now)
        if stopped or self.view.control.trigger == 'odometry':
            return stopped
        return self._compute(now)

    def watchdog(self, now: float) -> List[Publication]:
        """Return the zero command and ``stopped`` status of a robot without fresh odometry."""
        pose = self._poses.get(self.robot)
        if pose is None or now - self._own_stamp > self.view.odom_timeout:
            reason = 'no odometry yet' if pose is None else \
                f'odometry stale ({now - self._own_stamp:.3f} s > odom_timeout)'
            return self.idle(now, reason if self.enabled else f'{DISABLED}; {reason}')
        return []

    def _compute(self, now: float) -> List[Publication]:
        step = self.begin_step(now)
        if step.stop:
            return self.idle(now, step.stop)
        return self.publish_result(now, self.solve(step, now))

    def held_back(self, now: float) -> str:
        """
        Return why this step gives a zero command without solving, or '' if it solves.

        Disabled; or, in mode ``filter``, no nominal command yet or a stale one.
        """
        if not self.enabled:
            return DISABLED
        if self.view.mode != 'filter':
            return ''
        if self.nominal is None:
            return 'no nominal command yet on cmd_vel_nominal'
        age = now - self.nominal.stamp
        if age > self.view.filter.nominal_timeout:
            return f'nominal command stale ({age:.3f} s > filter.nominal_timeout)'
        return ''

    def solve(self, step: StepInputs, now: float) -> ControlResult:
        """Return this robot's answer of one step (:meth:`begin_step`) by its own controller."""
        reason = self.held_back(now)
        if reason:
            return _stopped(reason)
        if self.view.mode == 'filter':
            assert self.nominal is not None, 'held_back says so'
            return self.controller.filter(step.pose, (self.nominal.v, self.nominal.omega),
                                          step.neighbours, growth=step.growth)
        return self.controller.compute(step.pose, step.neighbours, growth=step.growth,
                                       hold=step.hold)

    def begin_step(self, now: float) -> StepInputs:
        """
        Start a control step at ``now``: return what it is computed from.

        The own pose, the neighbours heard from with their reach (:meth:`neighbour_reach`;
        sets :attr:`stale`) and the holding target; ``stop`` is set when a lost neighbour stops
        the robot (``neighbour_timeout_action: stop``). The caller computes the command (this
        node's controller, or a batched step of the fleet that gives the same answer) and
        passes it to :meth:`publish_result`.
        """
        self._computed = now
        poses = self._poses
        pose = poses[self.robot]
        names, counted = self._names
        if counted != len(poses):           # a robot heard from for the first time
            names = tuple(name for name in poses if name != self.robot)
            self._names = names, len(poses)
        growth, lost = self.neighbour_reach(names)
        if lost and self.view.neighbour_timeout_action == 'stop':
            return StepInputs(pose, names, (), (), None,
                              f'neighbour odometry older than neighbour_timeout: '
                              f'{" ".join(lost)}')
        return StepInputs(pose, names, tuple(map(poses.__getitem__, names)), tuple(growth),
                          self.hold_target(pose))

    def neighbour_reach(self, names: Sequence[str]) -> Tuple[List[float], List[str]]:
        """
        Return how far each neighbour may have moved since its pose, and the lost ones.

        A neighbour's age is the own pose's stamp minus its pose's stamp (the QP acts on the
        own pose at its stamp; the stamps are in one clock, simulated time under
        ``use_sim_time``). In that time its virtual point moves at most ``virtual_point_speed``
        times the age (the actuator limits, shared by the fleet), so its safety distance grows
        by that much. Older than ``neighbour_timeout``, it is lost. Sets :attr:`stale`: the
        neighbours more than :data:`STALE_PERIODS` control periods older, which the status
        lists (one period of lag is normal: under the ``odometry`` trigger the own odometry can
        arrive before a neighbour's of the same step).
        """
        stamps = self._stamps
        own = stamps[self.robot]
        if not names or min(map(stamps.__getitem__, names)) >= own:
            self.stale = ()                     # none older than the own pose: nothing to grow
            return [0.0] * len(names), []
        ages = [max(0.0, own - stamps[n]) for n in names]
        v = self.view
        actuator = v.actuator
        speed = virtual_point_speed(actuator.model, actuator.max_linear_speed,
                                    actuator.base_length, actuator.max_angular_speed, v.nid.l)
        stale, timeout = STALE_PERIODS / v.rate_hz, v.neighbour_timeout
        self.stale = tuple(n for n, age in zip(names, ages, strict=True) if age > stale)
        lost = [n for n, age in zip(names, ages, strict=True) if age > timeout]
        return [speed * age for age in ages], lost

    def idle(self, now: float, reason: str) -> List[Publication]:
        """Publish a zero command and a ``stopped`` status that says why."""
        return self.publish_result(now, _stopped(reason))

    def waiting(self, now: float) -> List[Publication]:
        """Say, once a second, that simulated time has not started (a zero command)."""
        return self.idle(now, 'waiting for /clock (use_sim_time is true)')

    def publish_result(self, now: float, result: ControlResult) -> List[Publication]:
        """
        Return the command and the status of one step's result, stamped ``now``.

        In mode ``filter`` the status has the nominal command the result was computed from
        (zero when it was not: stopped), its age, the correction and the active rows.
        """
        status = ControllerStatus(
            stamp=now, robot=self.robot, stage=self.view.stage, upsilon=result.upsilon,
            lie_norm=result.lie_norm, qp_status=result.status, slack=result.slack,
            solve_time=result.solve_time, phi_term=result.phi_term, reason=result.reason,
            deadlock=result.deadlock, rejected_inputs=sum(self.rejected.values()),
            stale_neighbours=self.stale, mode=self.view.mode, enabled=self.enabled)
        if self.view.mode == 'filter':
            status = replace(status, **self._filter_figures(now, result))
        out: List[Publication] = [(self._cmd_vel_topic, Velocity(now, result.v, result.omega))]
        if self.status_due(status):
            out.append((self._status_topic, status))
        return out

    def _filter_figures(self, now: float, result: ControlResult) -> Dict[str, Any]:
        """Return the safety filter's fields of the status of ``result`` (mode ``filter``)."""
        age = math.inf if self.nominal is None else now - self.nominal.stamp
        used = result.status != 'stopped' and self.nominal is not None
        v_nom = self.nominal.v if used and self.nominal is not None else 0.0
        w_nom = self.nominal.omega if used and self.nominal is not None else 0.0
        dv, dw = result.v - v_nom, result.omega - w_nom
        return {'nominal_v': v_nom, 'nominal_omega': w_nom, 'nominal_age': age,
                'correction_v': dv, 'correction_omega': dw, 'correction': math.hypot(dv, dw),
                'active_rows': result.active}

    def status_due(self, status: ControllerStatus) -> bool:
        """
        Return whether ``status`` is published with its command (``status.rate_hz``).

        With 0, every one is. Otherwise one at most every 1 / ``status.rate_hz`` (less the
        trigger's slack), and every one that differs from the last published in what the
        supervisor acts on: the QP status, the stage, the stall state, the stop reason, the
        stale neighbours, the inputs rejected, whether Upsilon >= 0 and whether |L_g Upsilon|
        < ``deadlock.delta``. So Algorithm 1 switches at the step it would with every status.
        """
        v = self.view
        rate = v.status.rate_hz
        state = (status.qp_status, status.stage, status.deadlock, status.reason,
                 status.stale_neighbours, status.rejected_inputs, status.upsilon >= 0.0,
                 status.lie_norm < v.deadlock.delta, status.enabled)
        last_state, last_stamp = self._status_sent
        if rate > 0.0 and state == last_state and \
                last_stamp <= status.stamp < last_stamp + TRIGGER_SLACK / rate:
            return False
        self._status_sent = (state, status.stamp)
        return True

    def diagnostics(self, now: float) -> List[DiagnosticRecord]:
        """
        Return this robot's status on ``/diagnostics`` at ``now`` (the node's clock).

        Its levels are :func:`~wpfcbf_ros.nodes.diagnostics.controller_record`'s, from the
        last step's status, the age of the own odometry, the neighbours heard from and the
        inputs rejected since the last report.
        """
        state = self._status_sent[0]     # qp_status, stage, deadlock, reason, ... of the last
        own = self._poses.get(self.robot)
        return [controller_record(
            self.fqn, self.robot, odometry_age=None if own is None else now - self._own_stamp,
            odom_timeout=self.view.odom_timeout,
            step=None if state is None else ControllerStep(*state[:4]),
            neighbours=self.view.neighbours,
            heard=[n for n in self.view.neighbours if n in self._poses], stale=self.stale,
            fresh_rejections=self.new_rejections(),
            rejected_total=sum(self.rejected.values()), held=self.held_back(now),
            disabled=not self.enabled)]


def share_odometry(members: Iterable['ControllerLogic'], source: str, msg: Odometry,
                   now: float) -> None:
    """
    Give robot ``source``'s odometry to ``members`` that avoid it, as their own nodes would.

    What each one's :meth:`~ControllerLogic.take_odometry` does with ``checked`` true, in one
    loop: a fleet controller gives every robot's odometry to every other robot, twenty
    times twenty messages a tick at twenty robots (and a controller on ``/fleet/poses`` whose
    poses are not of one instant takes them one by one so). ``msg`` has no
    :func:`odometry_problem`, and ``source`` is no member's own robot.
    """
    stamp, pose, problem = msg.stamp, (msg.x, msg.y, msg.phi), _stamp_problem
    for member in members:
        stamps = member._stamps
        reason = problem(stamp, stamps.get(source, -math.inf), now,
                         member.controller.view.odom_timeout)
        if reason is None:
            stamps[source] = stamp
            member._poses[source] = pose
            member._newest_neighbour = max(member._newest_neighbour, stamp)
        else:
            member.reject(f'{reason} from {source}')


def _stamp_problem(stamp: float, last: float, now: float, timeout: float) -> Optional[str]:
    """
    Return why odometry stamped ``stamp`` is refused by the controller, or None.

    ``last`` is the stamp of the last accepted from that robot, ``now`` the node's clock and
    ``timeout`` its ``odom_timeout``: see :meth:`ControllerLogic.accept_odometry`.
    """
    if stamp > now + timeout:
        return 'odometry stamped in the future'
    if stamp <= last <= now:
        return 'duplicate odometry' if stamp == last else 'odometry out of order'
    return None


def _stopped(reason: str) -> ControlResult:
    """Return a zero command with status ``stopped`` and ``reason``."""
    return ControlResult(v=0.0, omega=0.0, status='stopped', upsilon=0.0, lie_norm=0.0,
                         slack=0.0, phi_term=0.0, reason=reason)
