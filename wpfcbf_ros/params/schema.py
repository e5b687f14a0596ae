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
The one table of parameters: names, types, defaults, ranges and descriptions.

The ROS declarations, the YAML checks, the CLI's configuration and the README's parameter table
are all derived from these tables, so they cannot drift apart.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, Optional, Tuple

from wpfcbf_ros.constants import STAGES

__all__ = ['CONTROLLER', 'FLEET_CONTROLLER', 'GOAL_PLANNER', 'NODE_SCHEMAS',
           'ROS_BUILTIN', 'SIMULATOR', 'SUPERVISOR', 'ParamSpec']

#: Parameters that rclpy declares on every node: a parameter file may set them for any node.
ROS_BUILTIN = frozenset({'use_sim_time', 'start_type_description_service'})

#: ROS parameter types used here (rcl_interfaces/ParameterType names, lower case).
TYPES = ('bool', 'integer', 'double', 'string', 'double_array', 'string_array')


@dataclass(frozen=True)
class ParamSpec:
    """
    One parameter: its ROS type, default, admissible values and description.

    ``minimum`` / ``maximum`` bound numbers (``exclusive_*`` makes a bound strict), ``choices``
    restricts strings, ``length`` fixes the length of an array, ``nonzero`` rejects 0 and
    ``even`` requires an even integer. ``read_only`` parameters are fixed once a node runs
    (they shape its topics); changing them later is rejected.
    """

    name: str
    type: str
    default: Any
    description: str
    minimum: Optional[float] = None
    maximum: Optional[float] = None
    exclusive_minimum: bool = False
    exclusive_maximum: bool = False
    choices: Optional[Tuple[str, ...]] = None
    length: Optional[int] = None
    nonzero: bool = False
    even: bool = False
    read_only: bool = False

    def rule(self) -> str:
        """Human-readable admissible values, for error messages and the README."""
        parts = []
        if self.minimum is not None:
            parts.append(('> ' if self.exclusive_minimum else '>= ') + f'{self.minimum:g}')
        if self.maximum is not None:
            parts.append(('< ' if self.exclusive_maximum else '<= ') + f'{self.maximum:g}')
        if self.nonzero:
            parts.append('non-zero')
        if self.even:
            parts.append('even')
        if self.choices:
            parts.append('one of ' + '|'.join(self.choices))
        if self.length is not None:
            parts.append(f'{self.length} values')
        return ', '.join(parts)


def _table(*specs: ParamSpec) -> Dict[str, ParamSpec]:
    return {s.name: s for s in specs}


BARRIER = _table(
    ParamSpec('barrier.kappa', 'double', 1.22,
              'curvature kappa of the bent rectangle; polar centre at (0, -1/kappa)',
              nonzero=True),
    ParamSpec('barrier.sigma1', 'double', 0.7, 'angular scale sigma1 (rad)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('barrier.sigma2', 'double', 0.2, 'radial scale sigma2',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('barrier.sigma3', 'double', math.pi / 20.0, 'heading scale sigma3 (rad)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('barrier.p', 'integer', 4, 'even exponent p of the Lp function', minimum=2,
              maximum=64, even=True),
    ParamSpec('barrier.mu1', 'double', 1.0, 'weight mu1 of the position terms (eq. 16)',
              minimum=0.0),
    ParamSpec('barrier.mu2', 'double', 100.0, 'weight mu2 of the heading term (eq. 16)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('nid.l', 'double', 0.05, 'distance l of the virtual point ahead of the centre (m)',
              minimum=0.0, exclusive_minimum=True),
)

ACTUATOR = _table(
    ParamSpec('actuator.model', 'string', 'wheel',
              'actuator limits: wheel (|v| + b/2 |omega| <= v_max) or box',
              choices=('wheel', 'box')),
    ParamSpec('actuator.max_linear_speed', 'double', 0.2, 'maximum linear (wheel) speed (m/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('actuator.base_length', 'double', 0.11, 'wheel base b (m)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('actuator.max_angular_speed', 'double', 3.64,
              'maximum angular speed for the box model (rad/s)',
              minimum=0.0, exclusive_minimum=True),
)

ARENA = _table(
    ParamSpec('arena.enabled', 'bool', True, 'keep the robots inside the arena walls'),
    ParamSpec('arena.bounds', 'double_array', (-1.6, 1.6, -1.0, 1.0),
              'arena box xmin, xmax, ymin, ymax (m)', length=4),
    ParamSpec('arena.margin', 'double', 0.1, 'distance kept from the walls (m)', minimum=0.0),
    ParamSpec('arena.gamma', 'double', 2.0, 'class-K gain of the wall certificates (1/s)',
              minimum=0.0, exclusive_minimum=True),
)

#: Coordinated entry, shared by the controller and the supervisor.
ADMISSION_MODE = ParamSpec('deadlock.admission', 'string', 'off',
                           'coordinated entry: off, or supervisor (robots hold on a ring '
                           'outside G until the supervisor admits them)',
                           choices=('off', 'supervisor'), read_only=True)
HOLD_DISTANCE = ParamSpec('admission.hold_distance', 'double', 0.25,
                          'how far outside G the holding ring lies: G with sigma1 and sigma2 '
                          'grown by this (m)', minimum=0.0, exclusive_minimum=True,
                          read_only=True)

#: ROS 2's own parameter, declared by rclpy; the DDS transport honours it too.
USE_SIM_TIME = ParamSpec('use_sim_time', 'bool', False,
                         'run on simulated time from /clock (rosgraph_msgs/Clock), published by '
                         'unicycle_sim')

#: How an rclpy node spins (wpfcbf_ros.ros.executor); the in-process and DDS loops ignore it.
EXECUTOR = ParamSpec('executor', 'string', 'events',
                     'rclpy executor: events (rclpy.experimental.EventsExecutor; an rclpy older '
                     'than 7.1.4 falls back to single_threaded, with a warning) or '
                     'single_threaded; other transports ignore it',
                     choices=('events', 'single_threaded'), read_only=True)

#: The safety-filter mode: the certificates on a nominal command instead of the FCBF's goal.
FILTER = _table(
    ParamSpec('mode', 'string', 'fcbf',
              'fcbf (drive into G by the FCBF) or filter (publish the command nearest to the '
              'nominal one on cmd_vel_nominal that the safety, wall and actuator rows allow)',
              choices=('fcbf', 'filter'), read_only=True),
    ParamSpec('filter.keep_fcbf', 'bool', False,
              'in mode filter, keep the FCBF row among the rows (the nominal command may then '
              'not lead away from G faster than the FCBF allows)'),
    ParamSpec('filter.nominal_timeout', 'double', 0.5,
              'in mode filter, a nominal command older than this (by the node\'s clock) gives a '
              'zero command (s); 0.5 s, as odom_timeout and the simulator\'s cmd_timeout: a '
              'nominal source that stops stops the robot as soon as a base would',
              minimum=0.0, exclusive_minimum=True),
)

#: Where a node takes the robots' poses: one odometry topic per robot, or ``/fleet/poses``.
POSE_SOURCES = ('odometry', 'fleet_poses')

CONTROLLER = _table(
    ParamSpec('robot_name', 'string', '', 'this robot (empty: the node namespace)',
              read_only=True),
    ParamSpec('neighbours', 'string_array', (), 'robots whose odometry is avoided',
              read_only=True),
    ParamSpec('pose_source', 'string', 'odometry',
              'where the poses come from: odometry (the own odom and each neighbour\'s '
              '/<name>/odom) or fleet_poses (the own and the neighbours\' from /fleet/poses, '
              'every robot\'s pose in one message, which the simulator publishes, in the order '
              'of fleet_order): one message a step instead of one per robot',
              choices=POSE_SOURCES, read_only=True),
    ParamSpec('fleet_order', 'string_array', (),
              'the robots of /fleet/poses, in its order (pose_source: fleet_poses; the '
              'launch files set it to robots)', read_only=True),
    ParamSpec('rate_hz', 'double', 30.0, 'control rate (Hz)', minimum=0.0,
              exclusive_minimum=True),
    ParamSpec('control.trigger', 'string', 'odometry',
              'when to compute: odometry (on each own odometry, at most at about rate_hz; the '
              'timer then only stops a robot whose odometry is stale) or timer (every '
              '1/rate_hz, from the latest odometry)',
              choices=('timer', 'odometry')),
    ParamSpec('status.rate_hz', 'double', 0.0,
              'fcbf_status rate (Hz): 0 publishes a status with every command; above 0, at '
              'most this often, and also at every step where the QP status, stage, stall '
              'state, stop reason, stale neighbours or rejected inputs change, or Upsilon '
              'changes sign, or |L_g Upsilon| crosses deadlock.delta (what the supervisor '
              'acts on); a trajectory recorded from the statuses then has fewer rows',
              minimum=0.0),
    *BARRIER.values(),
    ParamSpec('fcbf.gamma', 'double', 1.0, 'gain gamma of the FCBF condition (eq. 5)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('fcbf.rho', 'double', 0.5, 'exponent rho of the FCBF condition, in [0, 1)',
              minimum=0.0, maximum=1.0, exclusive_maximum=True),
    ParamSpec('heading.mode', 'string', 'gradient',
              'target heading: gradient (outward normal of Omega) or fixed',
              choices=('gradient', 'fixed')),
    ParamSpec('heading.phi_term', 'double', 0.0, 'target heading in mode fixed (rad)',
              minimum=-math.pi, maximum=math.pi),
    ParamSpec('safety.distance', 'double', 0.2, 'safety distance between virtual points (m)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('safety.gamma', 'double', 2.0, 'class-K gain of the pairwise certificates (1/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('safety.neighbour_radius', 'double', 1.0,
              'neighbours farther than this are not constrained (m)',
              minimum=0.0, exclusive_minimum=True),
    *ARENA.values(),
    *ACTUATOR.values(),
    ParamSpec('stage', 'string', 'nominal', 'Algorithm 1 stage, set by the supervisor',
              choices=STAGES),
    ParamSpec('deadlock.delta', 'double', 1e-3, 'singular-set threshold on |L_g Upsilon|',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('deadlock.resolution', 'bool', True,
              'resolve multi-robot stalls by a detour along the level set (false: the paper)'),
    ParamSpec('deadlock.window', 'double', 3.0,
              'a stall: no improvement of Upsilon by deadlock.progress for this long (s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('deadlock.progress', 'double', 0.05,
              'improvement of Upsilon that counts as progress', minimum=0.0),
    ParamSpec('deadlock.activation', 'double', 0.05,
              'a neighbour within safety.distance + this blocks the robot (m)', minimum=0.0),
    ParamSpec('deadlock.detour_time', 'double', 6.0, 'duration of a detour (s)', minimum=0.0,
              exclusive_minimum=True),
    ParamSpec('deadlock.outward', 'double', 0.5,
              'outward part of the detour direction (0: along the level set)', minimum=0.0),
    ParamSpec('deadlock.detour_speed', 'double', 0.15,
              'speed of the virtual point along the level set during a detour (m/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('deadlock.detour_weight', 'double', 0.1,
              'weight of the squared distance to the FCBF half-plane during a detour',
              minimum=0.0, exclusive_minimum=True),
    ADMISSION_MODE,
    HOLD_DISTANCE,
    ParamSpec('admission.hold_speed', 'double', 0.15,
              'speed of a held virtual point round the holding ring (m/s)', minimum=0.0,
              exclusive_minimum=True),
    ParamSpec('qp.solver', 'string', 'exact',
              'QP solver: exact (active-set enumeration in the two unknowns), or osqp',
              choices=('osqp', 'exact')),
    ParamSpec('odom_timeout', 'double', 0.5, 'own odometry older than this stops the robot (s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('neighbour_timeout', 'double', 1.0,
              "a neighbour's pose this much older than the own pose (by their stamps) is lost "
              '(s); until then its safety distance grows by its reach in that time',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('neighbour_timeout_action', 'string', 'stop',
              'past neighbour_timeout: stop the robot, or keep avoiding the growing disc',
              choices=('stop', 'keep')),
    *FILTER.values(),
    ParamSpec('cmd_vel_stamped', 'bool', False, 'publish geometry_msgs/TwistStamped',
              read_only=True),
    ParamSpec('allow_unsafe_changes', 'bool', False,
              'let runtime changes weaken safety.*, arena.*, actuator.*, nid.l and odom_timeout '
              '(false: each may only tighten, see Security)', read_only=True),
    USE_SIM_TIME,
    EXECUTOR,
)

SIMULATOR = _table(
    ParamSpec('robots', 'string_array', (), 'simulated robots (namespaces)', read_only=True),
    ParamSpec('initial_poses', 'double_array', (), 'x, y, phi of each robot, flat (m, rad)',
              read_only=True),
    ParamSpec('dt', 'double', 0.033, 'integration step (s)', minimum=0.0,
              exclusive_minimum=True, read_only=True),
    ParamSpec('real_time_factor', 'double', 1.0, 'simulated seconds per wall-clock second',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('cmd_timeout', 'double', 0.5, 'a robot whose last command is older stops (s)',
              minimum=0.0, exclusive_minimum=True),
    *ACTUATOR.values(),
    *ARENA.values(),
    ParamSpec('collision.distance', 'double', 0.135,
              'collision when collision centres are closer than this (m)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('collision.offset', 'double', 0.025,
              'collision centre ahead of the robot centre (m)', minimum=0.0),
    ParamSpec('cmd_vel_stamped', 'bool', False, 'subscribe to geometry_msgs/TwistStamped',
              read_only=True),
    EXECUTOR,
)

SUPERVISOR = _table(
    ParamSpec('robots', 'string_array', (), 'robots run through Algorithm 1', read_only=True),
    ParamSpec('rate_hz', 'double', 10.0, 'supervision rate (Hz)', minimum=0.0,
              exclusive_minimum=True),
    ParamSpec('mu_large', 'double', 100.0, 'heading weight mu_large of nominal and stage 2',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('mu_safe', 'double', 0.0, 'stage-1 heading weight; <= 0 computes it from eq. 14'),
    ParamSpec('eps1', 'double', 3.0, 'outer width of the domain D (Theorem 1)', minimum=0.0,
              exclusive_minimum=True),
    ParamSpec('eps2', 'double', 0.5, 'inner width of the domain D, in (0, |kappa|)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('beta', 'double', 2.0, 'margin beta > 1 of Lemma 3', minimum=1.0,
              exclusive_minimum=True),
    ParamSpec('deadlock.delta', 'double', 1e-3, 'singular-set threshold on |L_g Upsilon|',
              minimum=0.0, exclusive_minimum=True),
    ADMISSION_MODE,
    HOLD_DISTANCE,
    ParamSpec('admission.tolerance', 'double', 0.05,
              'a held robot within this ring distance of its gate may be admitted (m)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('admission.heading_tolerance', 'double', 0.2,
              'a held robot may be admitted with its heading this close to its target (rad)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('admission.separation', 'double', 0.6,
              'least distance along the boundary of G between the slots of robots entering at '
              'once (m)', minimum=0.0),
    ParamSpec('admission.timeout', 'double', 30.0,
              'with no admission for this long one is forced; a robot entering for longer '
              'no longer reserves its stretch (s)', minimum=0.0, exclusive_minimum=True),
    ParamSpec('switch_retry', 'double', 1.0, 'resend a stage switch to a controller still '
              'reporting another stage after this long (s)', minimum=0.0, exclusive_minimum=True),
    ParamSpec('switch_transport', 'string', 'service', 'how the rclpy supervisor sends stage '
              'switches: the parameter services, or the parameter_requests topic (DDS '
              'controllers); in process and over DDS always the topic',
              choices=('service', 'topic'), read_only=True),
    ParamSpec('shutdown_on_converged', 'bool', False, 'exit once every robot has converged'),
    ParamSpec('markers_hz', 'double', 2.0, 'rate of the markers on /fleet/markers (Hz); 0 '
              'publishes none', minimum=0.0, read_only=True),
    ParamSpec('pose_source', 'string', 'odometry',
              'where the robots\' poses come from, for the markers and the admission: odometry '
              '(each robot\'s /<name>/odom) or fleet_poses (/fleet/poses, every robot\'s pose '
              'in one message, in the order of robots, as the simulator publishes it)',
              choices=POSE_SOURCES, read_only=True),
    ParamSpec('safety.distance', 'double', 0.2, 'the controllers\' safety distance: the '
              'diameter of the safety discs on /fleet/markers, and the spacing in the warning '
              'when the fleet exceeds what G holds (m)', minimum=0.0, exclusive_minimum=True),
    USE_SIM_TIME,
    EXECUTOR,
    *BARRIER.values(),
)

#: A simple go-to-goal planner: a nominal command source for the safety filter.
GOAL_PLANNER = _table(
    ParamSpec('robot_name', 'string', '', 'the robot it drives (empty: the node namespace)',
              read_only=True),
    ParamSpec('goal', 'double_array', (0.0, 0.0), 'goal x, y of the robot centre (m)',
              length=2),
    ParamSpec('rate_hz', 'double', 10.0, 'rate of the nominal commands (Hz)', minimum=0.0,
              exclusive_minimum=True),
    ParamSpec('gain.linear', 'double', 1.0,
              'linear speed per metre to the goal, times the cosine of the heading error (1/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('gain.angular', 'double', 2.0, 'turn rate per radian of heading error (1/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('max_linear_speed', 'double', 0.15, 'largest nominal linear speed (m/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('max_angular_speed', 'double', 2.0, 'largest nominal turn rate (rad/s)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('goal_tolerance', 'double', 0.03,
              'within this distance of the goal the nominal command is zero (m)',
              minimum=0.0, exclusive_minimum=True),
    ParamSpec('cmd_vel_stamped', 'bool', False,
              'publish geometry_msgs/TwistStamped (as the controller\'s cmd_vel_stamped)',
              read_only=True),
    USE_SIM_TIME,
    EXECUTOR,
)

#: The fleet controller's own node; each robot's controller node in it takes CONTROLLER.
FLEET_CONTROLLER = _table(
    ParamSpec('robots', 'string_array', (), 'robots controlled by this process, each by a node '
              '/<robot>/controller', read_only=True),
    USE_SIM_TIME,
    EXECUTOR,
)

#: Node name -> its parameter table.
NODE_SCHEMAS: Dict[str, Dict[str, ParamSpec]] = {
    'controller': CONTROLLER,
    'fleet_controller': FLEET_CONTROLLER,
    'unicycle_sim': SIMULATOR,
    'supervisor': SUPERVISOR,
    'goal_planner': GOAL_PLANNER,
}
