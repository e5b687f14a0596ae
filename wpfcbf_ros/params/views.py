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
Typed, frozen views of each node's parameters (generated: do not edit).

Written by ``python -m wpfcbf_ros.params.generate_views`` from the parameter tables of
:mod:`wpfcbf_ros.params.schema`. ``ControllerParameters.from_values(values)`` takes a node's
validated values (names as in the parameter files) and returns its view: ``view.rate_hz``,
``view.barrier.kappa``, ``view.arena.bounds`` (a tuple).
"""

from dataclasses import dataclass
from typing import Any, Mapping, Tuple


__all__ = [
    'Actuator',
    'Arena',
    'Barrier',
    'Collision',
    'Control',
    'ControllerAdmission',
    'ControllerDeadlock',
    'ControllerParameters',
    'ControllerSafety',
    'Fcbf',
    'Filter',
    'FleetControllerParameters',
    'Gain',
    'GoalPlannerParameters',
    'Heading',
    'Nid',
    'Qp',
    'SimulatorParameters',
    'Status',
    'SupervisorAdmission',
    'SupervisorDeadlock',
    'SupervisorParameters',
    'SupervisorSafety',
]


@dataclass(frozen=True)
class Control:
    """The ``control.*`` parameters."""

    #: when to compute: odometry (on each own odometry, at most at about rate_hz; the timer then
    #: only stops a robot whose odometry is stale) or timer (every 1/rate_hz, from the latest
    #: odometry)
    trigger: str

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Control':
        """Return the view of validated values (every parameter present)."""
        return cls(
            trigger=str(values['control.trigger']),
        )


@dataclass(frozen=True)
class Status:
    """The ``status.*`` parameters."""

    #: fcbf_status rate (Hz): 0 publishes a status with every command; above 0, at most this often,
    #: and also at every step where the QP status, stage, stall state, stop reason, stale
    #: neighbours or rejected inputs change, or Upsilon changes sign, or |L_g Upsilon| crosses
    #: deadlock.delta (what the supervisor acts on); a trajectory recorded from the statuses then
    #: has fewer rows
    rate_hz: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Status':
        """Return the view of validated values (every parameter present)."""
        return cls(
            rate_hz=float(values['status.rate_hz']),
        )


@dataclass(frozen=True)
class Barrier:
    """The ``barrier.*`` parameters."""

    #: curvature kappa of the bent rectangle; polar centre at (0, -1/kappa)
    kappa: float
    #: angular scale sigma1 (rad)
    sigma1: float
    #: radial scale sigma2
    sigma2: float
    #: heading scale sigma3 (rad)
    sigma3: float
    #: even exponent p of the Lp function
    p: int
    #: weight mu1 of the position terms (eq. 16)
    mu1: float
    #: weight mu2 of the heading term (eq. 16)
    mu2: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Barrier':
        """Return the view of validated values (every parameter present)."""
        return cls(
            kappa=float(values['barrier.kappa']),
            sigma1=float(values['barrier.sigma1']),
            sigma2=float(values['barrier.sigma2']),
            sigma3=float(values['barrier.sigma3']),
            p=int(values['barrier.p']),
            mu1=float(values['barrier.mu1']),
            mu2=float(values['barrier.mu2']),
        )


@dataclass(frozen=True)
class Nid:
    """The ``nid.*`` parameters."""

    #: distance l of the virtual point ahead of the centre (m)
    l: float  # noqa: E741

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Nid':
        """Return the view of validated values (every parameter present)."""
        return cls(
            l=float(values['nid.l']),
        )


@dataclass(frozen=True)
class Fcbf:
    """The ``fcbf.*`` parameters."""

    #: gain gamma of the FCBF condition (eq. 5)
    gamma: float
    #: exponent rho of the FCBF condition, in [0, 1)
    rho: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Fcbf':
        """Return the view of validated values (every parameter present)."""
        return cls(
            gamma=float(values['fcbf.gamma']),
            rho=float(values['fcbf.rho']),
        )


@dataclass(frozen=True)
class Heading:
    """The ``heading.*`` parameters."""

    #: target heading: gradient (outward normal of Omega) or fixed
    mode: str
    #: target heading in mode fixed (rad)
    phi_term: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Heading':
        """Return the view of validated values (every parameter present)."""
        return cls(
            mode=str(values['heading.mode']),
            phi_term=float(values['heading.phi_term']),
        )


@dataclass(frozen=True)
class ControllerSafety:
    """The ``safety.*`` parameters."""

    #: safety distance between virtual points (m)
    distance: float
    #: class-K gain of the pairwise certificates (1/s)
    gamma: float
    #: neighbours farther than this are not constrained (m)
    neighbour_radius: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'ControllerSafety':
        """Return the view of validated values (every parameter present)."""
        return cls(
            distance=float(values['safety.distance']),
            gamma=float(values['safety.gamma']),
            neighbour_radius=float(values['safety.neighbour_radius']),
        )


@dataclass(frozen=True)
class Arena:
    """The ``arena.*`` parameters."""

    #: keep the robots inside the arena walls
    enabled: bool
    #: arena box xmin, xmax, ymin, ymax (m)
    bounds: Tuple[float, ...]
    #: distance kept from the walls (m)
    margin: float
    #: class-K gain of the wall certificates (1/s)
    gamma: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Arena':
        """Return the view of validated values (every parameter present)."""
        return cls(
            enabled=bool(values['arena.enabled']),
            bounds=tuple(float(x) for x in values['arena.bounds']),
            margin=float(values['arena.margin']),
            gamma=float(values['arena.gamma']),
        )


@dataclass(frozen=True)
class Actuator:
    """The ``actuator.*`` parameters."""

    #: actuator limits: wheel (|v| + b/2 |omega| <= v_max) or box
    model: str
    #: maximum linear (wheel) speed (m/s)
    max_linear_speed: float
    #: wheel base b (m)
    base_length: float
    #: maximum angular speed for the box model (rad/s)
    max_angular_speed: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Actuator':
        """Return the view of validated values (every parameter present)."""
        return cls(
            model=str(values['actuator.model']),
            max_linear_speed=float(values['actuator.max_linear_speed']),
            base_length=float(values['actuator.base_length']),
            max_angular_speed=float(values['actuator.max_angular_speed']),
        )


@dataclass(frozen=True)
class ControllerDeadlock:
    """The ``deadlock.*`` parameters."""

    #: singular-set threshold on |L_g Upsilon|
    delta: float
    #: resolve multi-robot stalls by a detour along the level set (false: the paper)
    resolution: bool
    #: a stall: no improvement of Upsilon by deadlock.progress for this long (s)
    window: float
    #: improvement of Upsilon that counts as progress
    progress: float
    #: a neighbour within safety.distance + this blocks the robot (m)
    activation: float
    #: duration of a detour (s)
    detour_time: float
    #: outward part of the detour direction (0: along the level set)
    outward: float
    #: speed of the virtual point along the level set during a detour (m/s)
    detour_speed: float
    #: weight of the squared distance to the FCBF half-plane during a detour
    detour_weight: float
    #: coordinated entry: off, or supervisor (robots hold on a ring outside G until the supervisor
    #: admits them)
    admission: str

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'ControllerDeadlock':
        """Return the view of validated values (every parameter present)."""
        return cls(
            delta=float(values['deadlock.delta']),
            resolution=bool(values['deadlock.resolution']),
            window=float(values['deadlock.window']),
            progress=float(values['deadlock.progress']),
            activation=float(values['deadlock.activation']),
            detour_time=float(values['deadlock.detour_time']),
            outward=float(values['deadlock.outward']),
            detour_speed=float(values['deadlock.detour_speed']),
            detour_weight=float(values['deadlock.detour_weight']),
            admission=str(values['deadlock.admission']),
        )


@dataclass(frozen=True)
class ControllerAdmission:
    """The ``admission.*`` parameters."""

    #: how far outside G the holding ring lies: G with sigma1 and sigma2 grown by this (m)
    hold_distance: float
    #: speed of a held virtual point round the holding ring (m/s)
    hold_speed: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'ControllerAdmission':
        """Return the view of validated values (every parameter present)."""
        return cls(
            hold_distance=float(values['admission.hold_distance']),
            hold_speed=float(values['admission.hold_speed']),
        )


@dataclass(frozen=True)
class Qp:
    """The ``qp.*`` parameters."""

    #: QP solver: exact (active-set enumeration in the two unknowns), or osqp
    solver: str

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Qp':
        """Return the view of validated values (every parameter present)."""
        return cls(
            solver=str(values['qp.solver']),
        )


@dataclass(frozen=True)
class Filter:
    """The ``filter.*`` parameters."""

    #: in mode filter, keep the FCBF row among the rows (the nominal command may then not lead away
    #: from G faster than the FCBF allows)
    keep_fcbf: bool
    #: in mode filter, a nominal command older than this (by the node's clock) gives a zero command
    #: (s); 0.5 s, as odom_timeout and the simulator's cmd_timeout: a nominal source that stops
    #: stops the robot as soon as a base would
    nominal_timeout: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Filter':
        """Return the view of validated values (every parameter present)."""
        return cls(
            keep_fcbf=bool(values['filter.keep_fcbf']),
            nominal_timeout=float(values['filter.nominal_timeout']),
        )


@dataclass(frozen=True)
class Collision:
    """The ``collision.*`` parameters."""

    #: collision when collision centres are closer than this (m)
    distance: float
    #: collision centre ahead of the robot centre (m)
    offset: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Collision':
        """Return the view of validated values (every parameter present)."""
        return cls(
            distance=float(values['collision.distance']),
            offset=float(values['collision.offset']),
        )


@dataclass(frozen=True)
class SupervisorDeadlock:
    """The ``deadlock.*`` parameters."""

    #: singular-set threshold on |L_g Upsilon|
    delta: float
    #: coordinated entry: off, or supervisor (robots hold on a ring outside G until the supervisor
    #: admits them)
    admission: str

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'SupervisorDeadlock':
        """Return the view of validated values (every parameter present)."""
        return cls(
            delta=float(values['deadlock.delta']),
            admission=str(values['deadlock.admission']),
        )


@dataclass(frozen=True)
class SupervisorAdmission:
    """The ``admission.*`` parameters."""

    #: how far outside G the holding ring lies: G with sigma1 and sigma2 grown by this (m)
    hold_distance: float
    #: a held robot within this ring distance of its gate may be admitted (m)
    tolerance: float
    #: a held robot may be admitted with its heading this close to its target (rad)
    heading_tolerance: float
    #: least distance along the boundary of G between the slots of robots entering at once (m)
    separation: float
    #: with no admission for this long one is forced; a robot entering for longer no longer
    #: reserves its stretch (s)
    timeout: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'SupervisorAdmission':
        """Return the view of validated values (every parameter present)."""
        return cls(
            hold_distance=float(values['admission.hold_distance']),
            tolerance=float(values['admission.tolerance']),
            heading_tolerance=float(values['admission.heading_tolerance']),
            separation=float(values['admission.separation']),
            timeout=float(values['admission.timeout']),
        )


@dataclass(frozen=True)
class SupervisorSafety:
    """The ``safety.*`` parameters."""

    #: the controllers' safety distance: the diameter of the safety discs on /fleet/markers, and
    #: the spacing in the warning when the fleet exceeds what G holds (m)
    distance: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'SupervisorSafety':
        """Return the view of validated values (every parameter present)."""
        return cls(
            distance=float(values['safety.distance']),
        )


@dataclass(frozen=True)
class Gain:
    """The ``gain.*`` parameters."""

    #: linear speed per metre to the goal, times the cosine of the heading error (1/s)
    linear: float
    #: turn rate per radian of heading error (1/s)
    angular: float

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'Gain':
        """Return the view of validated values (every parameter present)."""
        return cls(
            linear=float(values['gain.linear']),
            angular=float(values['gain.angular']),
        )


@dataclass(frozen=True)
class ControllerParameters:
    """The parameters of the ``controller`` node."""

    #: this robot (empty: the node namespace)
    robot_name: str
    #: robots whose odometry is avoided
    neighbours: Tuple[str, ...]
    #: where the poses come from: odometry (the own odom and each neighbour's /<name>/odom) or
    #: fleet_poses (the own and the neighbours' from /fleet/poses, every robot's pose in one
    #: message, which the simulator publishes, in the order of fleet_order): one message a step
    #: instead of one per robot
    pose_source: str
    #: the robots of /fleet/poses, in its order (pose_source: fleet_poses; the launch files set it
    #: to robots)
    fleet_order: Tuple[str, ...]
    #: control rate (Hz)
    rate_hz: float
    #: Algorithm 1 stage, set by the supervisor
    stage: str
    #: own odometry older than this stops the robot (s)
    odom_timeout: float
    #: a neighbour's pose this much older than the own pose (by their stamps) is lost (s); until
    #: then its safety distance grows by its reach in that time
    neighbour_timeout: float
    #: past neighbour_timeout: stop the robot, or keep avoiding the growing disc
    neighbour_timeout_action: str
    #: fcbf (drive into G by the FCBF) or filter (publish the command nearest to the nominal one on
    #: cmd_vel_nominal that the safety, wall and actuator rows allow)
    mode: str
    #: publish geometry_msgs/TwistStamped
    cmd_vel_stamped: bool
    #: let runtime changes weaken safety.*, arena.*, actuator.*, nid.l and odom_timeout (false:
    #: each may only tighten, see Security)
    allow_unsafe_changes: bool
    #: run on simulated time from /clock (rosgraph_msgs/Clock), published by unicycle_sim
    use_sim_time: bool
    #: rclpy executor: events (rclpy.experimental.EventsExecutor; an rclpy older than 7.1.4 falls
    #: back to single_threaded, with a warning) or single_threaded; other transports ignore it
    executor: str
    #: The ``control.*`` parameters.
    control: Control
    #: The ``status.*`` parameters.
    status: Status
    #: The ``barrier.*`` parameters.
    barrier: Barrier
    #: The ``nid.*`` parameters.
    nid: Nid
    #: The ``fcbf.*`` parameters.
    fcbf: Fcbf
    #: The ``heading.*`` parameters.
    heading: Heading
    #: The ``safety.*`` parameters.
    safety: ControllerSafety
    #: The ``arena.*`` parameters.
    arena: Arena
    #: The ``actuator.*`` parameters.
    actuator: Actuator
    #: The ``deadlock.*`` parameters.
    deadlock: ControllerDeadlock
    #: The ``admission.*`` parameters.
    admission: ControllerAdmission
    #: The ``qp.*`` parameters.
    qp: Qp
    #: The ``filter.*`` parameters.
    filter: Filter

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'ControllerParameters':
        """Return the view of validated values (every parameter present)."""
        return cls(
            robot_name=str(values['robot_name']),
            neighbours=tuple(str(x) for x in values['neighbours']),
            pose_source=str(values['pose_source']),
            fleet_order=tuple(str(x) for x in values['fleet_order']),
            rate_hz=float(values['rate_hz']),
            stage=str(values['stage']),
            odom_timeout=float(values['odom_timeout']),
            neighbour_timeout=float(values['neighbour_timeout']),
            neighbour_timeout_action=str(values['neighbour_timeout_action']),
            mode=str(values['mode']),
            cmd_vel_stamped=bool(values['cmd_vel_stamped']),
            allow_unsafe_changes=bool(values['allow_unsafe_changes']),
            use_sim_time=bool(values['use_sim_time']),
            executor=str(values['executor']),
            control=Control.from_values(values),
            status=Status.from_values(values),
            barrier=Barrier.from_values(values),
            nid=Nid.from_values(values),
            fcbf=Fcbf.from_values(values),
            heading=Heading.from_values(values),
            safety=ControllerSafety.from_values(values),
            arena=Arena.from_values(values),
            actuator=Actuator.from_values(values),
            deadlock=ControllerDeadlock.from_values(values),
            admission=ControllerAdmission.from_values(values),
            qp=Qp.from_values(values),
            filter=Filter.from_values(values),
        )


@dataclass(frozen=True)
class FleetControllerParameters:
    """The parameters of the ``fleet_controller`` node."""

    #: robots controlled by this process, each by a node /<robot>/controller
    robots: Tuple[str, ...]
    #: run on simulated time from /clock (rosgraph_msgs/Clock), published by unicycle_sim
    use_sim_time: bool
    #: rclpy executor: events (rclpy.experimental.EventsExecutor; an rclpy older than 7.1.4 falls
    #: back to single_threaded, with a warning) or single_threaded; other transports ignore it
    executor: str

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'FleetControllerParameters':
        """Return the view of validated values (every parameter present)."""
        return cls(
            robots=tuple(str(x) for x in values['robots']),
            use_sim_time=bool(values['use_sim_time']),
            executor=str(values['executor']),
        )


@dataclass(frozen=True)
class SimulatorParameters:
    """The parameters of the ``unicycle_sim`` node."""

    #: simulated robots (namespaces)
    robots: Tuple[str, ...]
    #: x, y, phi of each robot, flat (m, rad)
    initial_poses: Tuple[float, ...]
    #: integration step (s)
    dt: float
    #: simulated seconds per wall-clock second
    real_time_factor: float
    #: a robot whose last command is older stops (s)
    cmd_timeout: float
    #: subscribe to geometry_msgs/TwistStamped
    cmd_vel_stamped: bool
    #: rclpy executor: events (rclpy.experimental.EventsExecutor; an rclpy older than 7.1.4 falls
    #: back to single_threaded, with a warning) or single_threaded; other transports ignore it
    executor: str
    #: The ``actuator.*`` parameters.
    actuator: Actuator
    #: The ``arena.*`` parameters.
    arena: Arena
    #: The ``collision.*`` parameters.
    collision: Collision

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'SimulatorParameters':
        """Return the view of validated values (every parameter present)."""
        return cls(
            robots=tuple(str(x) for x in values['robots']),
            initial_poses=tuple(float(x) for x in values['initial_poses']),
            dt=float(values['dt']),
            real_time_factor=float(values['real_time_factor']),
            cmd_timeout=float(values['cmd_timeout']),
            cmd_vel_stamped=bool(values['cmd_vel_stamped']),
            executor=str(values['executor']),
            actuator=Actuator.from_values(values),
            arena=Arena.from_values(values),
            collision=Collision.from_values(values),
        )


@dataclass(frozen=True)
class SupervisorParameters:
    """The parameters of the ``supervisor`` node."""

    #: robots run through Algorithm 1
    robots: Tuple[str, ...]
    #: supervision rate (Hz)
    rate_hz: float
    #: heading weight mu_large of nominal and stage 2
    mu_large: float
    #: stage-1 heading weight; <= 0 computes it from eq. 14
    mu_safe: float
    #: outer width of the domain D (Theorem 1)
    eps1: float
    #: inner width of the domain D, in (0, |kappa|)
    eps2: float
    #: margin beta > 1 of Lemma 3
    beta: float
    #: resend a stage switch to a controller still reporting another stage after this long (s)
    switch_retry: float
    #: how the rclpy supervisor sends stage switches: the parameter services, or the
    #: parameter_requests topic (DDS controllers); in process and over DDS always the topic
    switch_transport: str
    #: exit once every robot has converged
    shutdown_on_converged: bool
    #: rate of the markers on /fleet/markers (Hz); 0 publishes none
    markers_hz: float
    #: where the robots' poses come from, for the markers and the admission: odometry (each robot's
    #: /<name>/odom) or fleet_poses (/fleet/poses, every robot's pose in one message, in the order
    #: of robots, as the simulator publishes it)
    pose_source: str
    #: run on simulated time from /clock (rosgraph_msgs/Clock), published by unicycle_sim
    use_sim_time: bool
    #: rclpy executor: events (rclpy.experimental.EventsExecutor; an rclpy older than 7.1.4 falls
    #: back to single_threaded, with a warning) or single_threaded; other transports ignore it
    executor: str
    #: The ``deadlock.*`` parameters.
    deadlock: SupervisorDeadlock
    #: The ``admission.*`` parameters.
    admission: SupervisorAdmission
    #: The ``safety.*`` parameters.
    safety: SupervisorSafety
    #: The ``barrier.*`` parameters.
    barrier: Barrier
    #: The ``nid.*`` parameters.
    nid: Nid

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'SupervisorParameters':
        """Return the view of validated values (every parameter present)."""
        return cls(
            robots=tuple(str(x) for x in values['robots']),
            rate_hz=float(values['rate_hz']),
            mu_large=float(values['mu_large']),
            mu_safe=float(values['mu_safe']),
            eps1=float(values['eps1']),
            eps2=float(values['eps2']),
            beta=float(values['beta']),
            switch_retry=float(values['switch_retry']),
            switch_transport=str(values['switch_transport']),
            shutdown_on_converged=bool(values['shutdown_on_converged']),
            markers_hz=float(values['markers_hz']),
            pose_source=str(values['pose_source']),
            use_sim_time=bool(values['use_sim_time']),
            executor=str(values['executor']),
            deadlock=SupervisorDeadlock.from_values(values),
            admission=SupervisorAdmission.from_values(values),
            safety=SupervisorSafety.from_values(values),
            barrier=Barrier.from_values(values),
            nid=Nid.from_values(values),
        )


@dataclass(frozen=True)
class GoalPlannerParameters:
    """The parameters of the ``goal_planner`` node."""

    #: the robot it drives (empty: the node namespace)
    robot_name: str
    #: goal x, y of the robot centre (m)
    goal: Tuple[float, ...]
    #: rate of the nominal commands (Hz)
    rate_hz: float
    #: largest nominal linear speed (m/s)
    max_linear_speed: float
    #: largest nominal turn rate (rad/s)
    max_angular_speed: float
    #: within this distance of the goal the nominal command is zero (m)
    goal_tolerance: float
    #: publish geometry_msgs/TwistStamped (as the controller's cmd_vel_stamped)
    cmd_vel_stamped: bool
    #: run on simulated time from /clock (rosgraph_msgs/Clock), published by unicycle_sim
    use_sim_time: bool
    #: rclpy executor: events (rclpy.experimental.EventsExecutor; an rclpy older than 7.1.4 falls
    #: back to single_threaded, with a warning) or single_threaded; other transports ignore it
    executor: str
    #: The ``gain.*`` parameters.
    gain: Gain

    @classmethod
    def from_values(cls, values: Mapping[str, Any]) -> 'GoalPlannerParameters':
        """Return the view of validated values (every parameter present)."""
        return cls(
            robot_name=str(values['robot_name']),
            goal=tuple(float(x) for x in values['goal']),
            rate_hz=float(values['rate_hz']),
            max_linear_speed=float(values['max_linear_speed']),
            max_angular_speed=float(values['max_angular_speed']),
            goal_tolerance=float(values['goal_tolerance']),
            cmd_vel_stamped=bool(values['cmd_vel_stamped']),
            use_sim_time=bool(values['use_sim_time']),
            executor=str(values['executor']),
            gain=Gain.from_values(values),
        )
