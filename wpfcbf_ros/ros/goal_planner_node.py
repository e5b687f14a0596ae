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
``ros2 run wpfcbf_ros goal_planner``: a go-to-goal planner, a thin shell over GoalPlannerLogic.

Subscribes to its robot's ``odom`` (sensor-data QoS) and publishes ``cmd_vel_nominal`` (Twist,
or TwistStamped when ``cmd_vel_stamped``) at ``rate_hz``: the nominal command that a controller
in ``mode: filter`` makes safe. Run it in the robot's namespace (``-r __ns:=/robot_1``).
"""

from typing import Any, Dict, List, Sequence

from rclpy.parameter import Parameter

from wpfcbf_ros.nodes.goal_planner import GoalPlannerLogic
from wpfcbf_ros.params.schema import GOAL_PLANNER
from wpfcbf_ros.ros.shell import LogicNode, run

__all__ = ['GoalPlannerNode', 'main']


class GoalPlannerNode(LogicNode):
    """The goal planner node; ``kwargs`` go to ``rclpy.node.Node``."""

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__('goal_planner', GOAL_PLANNER, self._make_logic, ros_args=ros_args,
                         **kwargs)
        self.add_post_set_parameters_callback(self.post_set_parameters_callback)
        self.wire()
        goal = self.logic.view.goal
        self.get_logger().info(f'goal planner for {self.logic.robot}: goal ({goal[0]:g}, '
                               f'{goal[1]:g}), on cmd_vel_nominal')

    def _make_logic(self, values: Dict[str, Any]) -> GoalPlannerLogic:
        if not values['robot_name']:     # read-only and empty: the namespace names the robot
            values['robot_name'] = self.get_namespace().strip('/').split('/')[-1]
        return GoalPlannerLogic(values, strict=True)

    def post_set_parameters_callback(self, parameters: List[Parameter]) -> None:
        """Restart the timer when ``rate_hz`` changed; log a new goal."""
        names = {p.name for p in parameters}
        if 'rate_hz' in names:
            self.restart_timers()
        if 'goal' in names:
            goal = self.logic.view.goal
            self.get_logger().info(f'new goal ({goal[0]:g}, {goal[1]:g})')


def main(args=None) -> None:
    """Run the goal planner node until SIGINT, SIGTERM or shutdown."""
    run(GoalPlannerNode, args, name='goal_planner')


if __name__ == '__main__':
    main()
