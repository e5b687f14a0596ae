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
A go-to-goal planner, without ROS: a robot's odometry in, its nominal command out.

A source of nominal commands for the safety filter (``mode: filter`` of the controller), as a
user's own planner would be: it knows nothing of the other robots, the walls or the actuator
limits, and leaves those to the filter. The rclpy executable is
:mod:`wpfcbf_ros.ros.goal_planner_node` (``ros2 run wpfcbf_ros goal_planner``).
"""

import math
from typing import Any, Dict, List, Mapping, Optional, Tuple

from wpfcbf_ros.core.angles import wrap_angle
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.logic import Handler, NodeLogic, odometry_problem, Publication, SetResult
from wpfcbf_ros.nodes.messages import Odometry, Velocity
from wpfcbf_ros.nodes.topics import cmd_vel_nominal_topic, odom_topic
from wpfcbf_ros.params.schema import GOAL_PLANNER
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import GoalPlannerParameters

__all__ = ['GoalPlannerLogic', 'go_to_goal']


def go_to_goal(pose: Tuple[float, float, float], view: GoalPlannerParameters
               ) -> Tuple[float, float]:
    """
    Return the nominal command ``(v, omega)`` that drives the robot centre at ``pose`` to the goal.

    ``omega = gain.angular e`` and ``v = gain.linear d max(0, cos e)``, each clipped to its
    largest value, with ``d`` the distance to the goal and ``e`` the heading error: the robot
    turns towards the goal, then drives. Zero within ``goal_tolerance``.
    """
    x, y, phi = pose
    dx, dy = view.goal[0] - x, view.goal[1] - y
    distance = math.hypot(dx, dy)
    if distance <= view.goal_tolerance:
        return 0.0, 0.0
    error = float(wrap_angle(math.atan2(dy, dx) - phi))
    v = min(view.max_linear_speed, view.gain.linear * distance * max(0.0, math.cos(error)))
    omega = max(-view.max_angular_speed, min(view.max_angular_speed, view.gain.angular * error))
    return v, omega


class GoalPlannerLogic(NodeLogic):
    """
    The go-to-goal planner node: ``odom`` in, ``cmd_vel_nominal`` out at ``rate_hz``.

    Nothing is published before the first odometry, nor from odometry with a non-finite pose
    (rejected and counted). ``goal`` and the gains may change at runtime.
    """

    kind = 'goal planner'

    def __init__(self, params: Mapping[str, Any], strict: bool = False) -> None:
        super().__init__()
        self._params = validate_parameters(GOAL_PLANNER, params, strict=strict)
        self.view = GoalPlannerParameters.from_values(self._params)
        if not self.view.robot_name:
            raise ParameterError('robot_name', 'expected the name of the robot it drives, got '
                                               'an empty string')
        self.robot = self.view.robot_name
        self.fqn = f'/{self.robot}/goal_planner'
        #: The robot's last pose, None before any.
        self.pose: Optional[Tuple[float, float, float]] = None

    def subscriptions(self) -> Dict[str, Handler]:
        """Return the robot's odometry."""
        return {odom_topic(self.robot): self.odom_callback}

    def publications(self) -> List[str]:
        """Return the robot's nominal command topic."""
        return [cmd_vel_nominal_topic(self.robot)]

    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the command timer."""
        return [(1.0 / self.view.rate_hz, self.timer_callback)]

    def odom_callback(self, msg: Odometry, now: float) -> List[Publication]:
        """Store the robot's pose."""
        problem = odometry_problem(msg)
        if problem:
            self.reject(problem)
            return []
        self.pose = (msg.x, msg.y, msg.phi)
        return []

    def timer_callback(self, now: float) -> List[Publication]:
        """Publish the nominal command towards the goal (nothing before the first odometry)."""
        if self.pose is None:
            return []
        v, omega = go_to_goal(self.pose, self.view)
        return [(cmd_vel_nominal_topic(self.robot), Velocity(now, v, omega))]

    def stop(self, now: float) -> List[Publication]:
        """Return a zero nominal command: the planner stops driving its robot."""
        return [(cmd_vel_nominal_topic(self.robot), Velocity(now, 0.0, 0.0))]

    def set_parameters(self, values: Mapping[str, Any], strict: bool = False) -> SetResult:
        """Validate and apply parameters atomically; on failure keep the old ones."""
        try:
            params = validate_parameters(GOAL_PLANNER, values, current=self._params,
                                         strict=strict)
        except ParameterError as exc:
            return SetResult(False, str(exc))
        self._params = params
        self.view = GoalPlannerParameters.from_values(params)
        return SetResult(True)
