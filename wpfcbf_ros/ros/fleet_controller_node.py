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
``ros2 run wpfcbf_ros fleet_controller``: every robot's controller in one process, one step.

The process runs the node ``/fleet_controller``, whose ``robots`` (read-only) names the robots,
and for each robot the node ``/<robot>/controller`` of ``ros2 run wpfcbf_ros controller``: the
same parameters (from the same files, with ``robot_name``, ``neighbours`` = every other robot
and ``use_sim_time`` as the launch file gives them), parameter services, topics, statuses and
logs. The behaviour is :class:`~wpfcbf_ros.nodes.fleet_controller.FleetControllerLogic`: each
robot's odometry is received once, by its own node, and the robots due together are computed by
one batched step. All nodes spin in one executor (``executor`` of ``/fleet_controller``).
"""

from typing import Any, Dict, List, Mapping, Optional, Sequence, Type

from rclpy.executors import Executor
from rclpy.node import Node
from rclpy.parameter import Parameter

from wpfcbf_ros.nodes.controller import ControllerLogic
from wpfcbf_ros.nodes.fleet_controller import FleetControllerLogic
from wpfcbf_ros.nodes.logic import Handler, Publication, SetResult
from wpfcbf_ros.nodes.topics import FLEET_POSES, ODOM, route
from wpfcbf_ros.params.schema import FLEET_CONTROLLER
from wpfcbf_ros.runs.launch_plan import controller_values
from wpfcbf_ros.ros.controller_node import ControllerNode
from wpfcbf_ros.ros.shell import LogicNode, run, StartError

__all__ = ['FleetControllerNode', 'RobotControllerNode', 'main', 'robot_arguments']

#: Remapping rules that name the process's node (``-r __node:=...``, ``-r __ns:=...``, as
#: launch_ros passes ``name`` and ``namespace``): they must not rename the robots' nodes.
_NODE_NAMING = ('__node', '__name', '__ns')


def robot_arguments(argv: Sequence[str]) -> List[str]:
    """
    Return the ROS arguments of ``argv`` for the robots' nodes: all but the node naming ones.

    rcl applies the process's arguments to every node of the process; a robot's node takes
    them without the rules that name ``/fleet_controller`` (its own name and namespace are
    ``/<robot>/controller``), so that parameter files, ``-p`` and topic remapping apply alike.
    """
    out: List[str] = []
    inside = False
    tokens = iter(argv)
    for token in tokens:
        if token == '--ros-args':
            inside = True
            out.append(token)
        elif token == '--':
            inside = False
        elif not inside:
            continue
        elif token in ('-r', '--remap'):
            rule = next(tokens, '')
            if rule.partition(':=')[0] not in _NODE_NAMING:
                out += [token, rule]
        else:
            out.append(token)
    return out


class RobotControllerNode(ControllerNode):
    """
    One robot's controller node inside the fleet process: :class:`ControllerNode`, rewired.

    It subscribes to its own odometry only, for every robot of the fleet that takes it (no
    subscription per neighbour; none with ``pose_source: fleet_poses``, where the fleet's node
    takes ``/fleet/poses`` for every robot), publishes what the fleet's steps give its robot,
    and has no control timer of its own (the fleet's timer steps it).
    """

    def __init__(self, fleet: 'FleetControllerNode', values: Mapping[str, Any], *,
                 ros_args: Sequence[str] = ()) -> None:
        self.fleet = fleet
        super().__init__(ros_args=ros_args, namespace=values['robot_name'],
                         context=fleet.context, cli_args=robot_arguments(ros_args),
                         use_global_arguments=False,
                         parameter_overrides=[Parameter(name, value=value)
                                              for name, value in values.items()])

    def _make_logic(self, values: Dict[str, Any]) -> ControllerLogic:
        logic = super()._make_logic(values)
        self.fleet.logic.add(logic)
        return logic

    def subscribe(self, topic: str, handler: Handler, inlet: Optional[Any] = None) -> None:
        """Subscribe to the robot's own topics; its odometry goes to the fleet."""
        r = route(topic)
        if r.spec is FLEET_POSES:               # the fleet's node takes it, for every robot
            return
        if r.spec is ODOM:
            if r.robot != self.logic.robot:
                return
            handler = self.fleet.logic.odometry_handler(r.robot)
        super().subscribe(topic, handler, inlet)

    def restart_timers(self) -> None:
        """Restart the fleet's timer (its period follows every robot's ``rate_hz``)."""
        if self in self.fleet.robot_nodes:
            self.fleet.restart_timers()

    def wire_diagnostics(self) -> None:
        """Publish no diagnostics: ``/fleet_controller`` reports every robot's, in one array."""

    def send(self, publications: List[Publication]) -> None:
        """Publish what a step gave, on whichever robot's node each topic belongs to."""
        self.fleet.send(publications)

    def deliver(self, publications: List[Publication]) -> None:
        """Publish on this node's own publishers."""
        LogicNode.send(self, publications)

    def apply_parameters(self, values: Dict[str, Any]) -> SetResult:
        """Apply a parameter change as :class:`ControllerNode` does; the fleet takes note."""
        result = super().apply_parameters(values)
        if result.successful:
            self.fleet.logic.refresh(self.logic.robot)
        return result


class FleetControllerNode(LogicNode):
    """
    The fleet controller: ``/fleet_controller`` and a :class:`RobotControllerNode` per robot.

    ``ros_args`` is the command line, whose parameter files are checked for unknown keys;
    ``kwargs`` go to ``rclpy.node.Node`` (e.g. ``parameter_overrides``).
    """

    #: The class of each robot's node.
    robot_node_class: Type[RobotControllerNode] = RobotControllerNode

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        self.robots: List[str] = []
        self.robot_nodes: List[RobotControllerNode] = []
        super().__init__('fleet_controller', FLEET_CONTROLLER, self._make_logic,
                         ros_args=ros_args, **kwargs)
        if not self.robots:
            self.get_logger().fatal('invalid parameters: robots: expected at least one robot '
                                    'to control, got none')
            raise StartError('robots')
        self.robot_nodes = [
            self.robot_node_class(self, controller_values(robot, self.robots, self.use_sim_time),
                                  ros_args=ros_args)
            for robot in self.robots]
        self._owner: Dict[str, RobotControllerNode] = {
            topic: node for node in self.robot_nodes for topic in node.logic.publications()}
        self.wire(outlets={topic: self._outlet(topic) for topic in self._owner})
        self.get_logger().info(
            f'fleet controller: {len(self.robots)} robots in one process, stepped together')

    def _make_logic(self, values: Dict[str, Any]) -> FleetControllerLogic:
        self.robots = list(values['robots'])
        return FleetControllerLogic(params=values)

    def _outlet(self, topic: str):
        node = self._owner[topic]

        def publish(message: Any) -> None:
            node.deliver([(topic, message)])
        return publish

    def subscribe(self, topic: str, handler: Handler, inlet: Optional[Any] = None) -> None:
        """Subscribe to neighbours' odometry that no robot's node here takes, and the poses."""
        r = route(topic)
        if (r.spec is ODOM and r.robot not in self.logic.members) or r.spec is FLEET_POSES:
            super().subscribe(topic, handler, inlet)

    # rclpy types Node.executor as overloaded accessors, which mypy cannot extend.
    @Node.executor.setter  # type: ignore[attr-defined]
    def executor(self, new_executor: Executor) -> None:
        """Join an executor, and bring every robot's node along."""
        Node.executor.fset(self, new_executor)  # type: ignore[attr-defined]
        for node in self.robot_nodes:
            node.executor = new_executor

    def destroy_node(self) -> None:
        """Destroy every robot's node, then this one."""
        for node in self.robot_nodes:
            node.destroy_node()
        super().destroy_node()


def main(args=None) -> None:
    """Run the fleet controller until SIGINT, SIGTERM or shutdown."""
    run(FleetControllerNode, args, name='fleet_controller')


if __name__ == '__main__':
    main()
