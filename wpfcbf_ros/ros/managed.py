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
Managed (lifecycle) nodes: ``controller_managed``, ``fleet_controller_managed`` and the others.

``supervisor_managed``, ``unicycle_sim_managed`` and ``goal_planner_managed`` complete the set.
Each is its unmanaged node (:mod:`~wpfcbf_ros.ros.controller_node` and the others) built in the
steps of the ROS 2 node lifecycle, so that both behave the same once active:

- **constructed** (unconfigured): the rcl node, its lifecycle services
  (``~/change_state``, ``~/get_state``, ...) and its ``executor`` parameter, nothing else.
- **configure**: the unmanaged node's constructor runs over the node. It declares the parameters
  and validates them with the logic; invalid ones make the transition fail, with an error that
  names the parameter, and the node stays unconfigured (the parameters declared so far stay
  declared: ``ros2 param set`` can correct them before the next configure). It creates the
  publishers, as lifecycle publishers that stay silent until the node is active, its services
  (``~/enable``), clients and its own timers (``/diagnostics``, type checks), which wait
  cancelled; the logic's subscriptions and timers wait for activate.
- **activate**: publishers enabled and the node's timers restarted, then the logic's
  subscriptions and timers created, and what the logic publishes at start published.
- **deactivate**: the logic's subscriptions and timers destroyed, the node's other timers
  cancelled, a zero command published for each robot a controller drives (its status says
  why; the goal planner publishes a zero nominal command), then publishers disabled: nothing
  more is published.
- **cleanup**: everything configure created is destroyed and the logic dropped.
  **shutdown**: deactivate and cleanup as the state requires; the process then exits (code 0).
  A transition that raises ends in **on_error**, which does what cleanup does.

SIGINT and SIGTERM end a managed node as they end an unmanaged one, in any state.
"""

from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Set, Tuple, Type

from rclpy.lifecycle import (LifecycleNodeMixin, LifecyclePublisher, LifecycleState,
                             TransitionCallbackReturn)
from rclpy.node import Node

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.logic import Publication
from wpfcbf_ros.params.schema import CONTROLLER, FLEET_CONTROLLER, GOAL_PLANNER, ParamSpec, \
    SIMULATOR, SUPERVISOR
from wpfcbf_ros.ros.controller_node import ControllerNode
from wpfcbf_ros.ros.fleet_controller_node import FleetControllerNode, RobotControllerNode
from wpfcbf_ros.ros.goal_planner_node import GoalPlannerNode
from wpfcbf_ros.ros.parameters import declare_from_schema
from wpfcbf_ros.ros.shell import LogicNode, run, StartError
from wpfcbf_ros.ros.supervisor_node import SupervisorNode
from wpfcbf_ros.ros.unicycle_sim_node import UnicycleSimNode

__all__ = ['ManagedControllerNode', 'ManagedFleetControllerNode', 'ManagedGoalPlannerNode',
           'ManagedNode', 'ManagedSupervisorNode', 'ManagedUnicycleSimNode', 'controller',
           'fleet_controller', 'goal_planner', 'supervisor', 'unicycle_sim']

#: What a deactivated controller's status gives as the reason of its zero command.
INACTIVE_REASON = 'inactive (lifecycle): the node was deactivated'

#: The kinds of entity an rclpy node holds, as its properties name them.
_KINDS = ('publishers', 'subscriptions', 'timers', 'services', 'clients')

Entities = Dict[str, Set[Any]]
Inputs = Tuple[Optional[Mapping[str, Callable[[Any], None]]], bool, float]


def entities(node: Node) -> Entities:
    """Return the publishers, subscriptions, timers, services and clients ``node`` holds."""
    return {kind: set(getattr(node, kind)) for kind in _KINDS}


def created_since(node: Node, before: Entities) -> Entities:
    """Return the entities ``node`` holds that it did not hold in ``before``."""
    return {kind: now - before[kind] for kind, now in entities(node).items()}


def destroy(node: Node, held: Entities) -> None:
    """Destroy the entities ``held`` of ``node`` (a destroyed one again is a no-op)."""
    for publisher in held.get('publishers', ()):
        if isinstance(publisher, LifecyclePublisher) and isinstance(node, LifecycleNodeMixin):
            node.destroy_lifecycle_publisher(publisher)
        else:
            node.destroy_publisher(publisher)
    for subscription in held.get('subscriptions', ()):
        node.destroy_subscription(subscription)
    for timer in held.get('timers', ()):
        node.destroy_timer(timer)
    for service in held.get('services', ()):
        node.destroy_service(service)
    for client in held.get('clients', ()):
        node.destroy_client(client)


class DeferredInputs:
    """
    What a node's ``wire`` would start at once, kept for activate: subscriptions and timers.

    ``wire`` creates the publishers and services at once (:meth:`LogicNode.wire_outputs`) and
    leaves the rest here; :meth:`start` creates them (:meth:`LogicNode.wire_inputs`), and
    :meth:`stop` destroys every subscription and timer the node created since (a ``rate_hz``
    change restarts the logic's timers).
    """

    def __init__(self, node: LogicNode) -> None:
        self.node = node
        self.inputs: Optional[Inputs] = None
        self._before: Optional[Entities] = None

    def start(self) -> None:
        """Create the subscriptions and timers, and publish what the logic starts with."""
        if self.inputs is not None:
            self._before = entities(self.node)
            self.node.wire_inputs(*self.inputs)

    def stop(self) -> None:
        """Destroy the subscriptions and timers created since :meth:`start`."""
        if self._before is not None:
            created = created_since(self.node, self._before)
            destroy(self.node, {'subscriptions': created['subscriptions'],
                                'timers': created['timers']})
            self._before = None


class _LifecycleNode(LifecycleNodeMixin, Node):
    """rclpy's lifecycle node, created once: its constructor does nothing the second time."""

    def __init__(self, node_name: str, **kwargs: Any) -> None:
        if not getattr(self, '_node_created', False):
            Node.__init__(self, node_name, **kwargs)
            LifecycleNodeMixin.__init__(self)
            self._node_created = True


class ManagedNode(LogicNode, _LifecycleNode):
    """
    A lifecycle node over an unmanaged :class:`LogicNode` class (``unmanaged``).

    A managed node class lists this first, then the unmanaged class: :class:`_LifecycleNode`
    then comes between :class:`LogicNode` and rclpy's Node, and keeps the unmanaged
    constructor, run at configure, from creating a second rcl node. ``default_name`` and
    ``schema`` are the unmanaged node's.
    """

    unmanaged: Type[LogicNode]
    default_name: str
    schema: Mapping[str, ParamSpec]

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        self._construction: Tuple[Sequence[str], Dict[str, Any]] = (ros_args, kwargs)
        #: Whether rclpy has built the node: what is created from then on is the node's own.
        self._built = False
        self._parameter_callbacks: List[Tuple[Callable, Callable]] = []
        self._configured: Entities = {}
        self._finalized = False
        self.active = False
        self.logic: Any = None
        _LifecycleNode.__init__(self, self.default_name, **kwargs)
        self._built = True
        self.deferred = DeferredInputs(self)
        try:        # the executor is chosen before the node spins, so before configure
            declare_from_schema(self, {'executor': self.schema['executor']})
        except ParameterError as exc:
            self.get_logger().fatal(f'invalid parameters: {exc}')
            raise StartError(str(exc)) from None
        self._constructed = entities(self)

    def create_publisher(self, *args: Any, **kwargs: Any) -> Any:
        """Create a lifecycle publisher (rclpy's own, made while the node is built, excepted)."""
        if not self._built:
            return Node.create_publisher(self, *args, **kwargs)
        return self.create_lifecycle_publisher(*args, **kwargs)

    def add_on_set_parameters_callback(self, callback: Callable) -> None:
        """Add a parameter validation callback; cleanup removes it (rclpy's own excepted)."""
        if self._built:
            self._parameter_callbacks.append((callback, Node.remove_on_set_parameters_callback))
        Node.add_on_set_parameters_callback(self, callback)

    def add_post_set_parameters_callback(self, callback: Callable) -> None:
        """Add a callback run after parameters are set; cleanup removes it."""
        if self._built:
            self._parameter_callbacks.append((callback,
                                              Node.remove_post_set_parameters_callback))
        Node.add_post_set_parameters_callback(self, callback)

    def wire(self, inlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
             outlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
             steady: bool = False, rate_scale: float = 1.0) -> None:
        """Create the publishers now; keep the subscriptions and timers for activate."""
        self.wire_outputs(outlets)
        self.deferred.inputs = (inlets, steady, rate_scale)

    def restart_timers(self) -> None:
        """Restart the logic's timers while active (inactive, it has none)."""
        if self.active:
            super().restart_timers()

    def halt(self, now: float) -> List[Publication]:
        """Return what the node publishes when deactivated (a controller's zero commands)."""
        return []

    def ended(self) -> bool:
        """Return whether the process may end: the node was shut down (finalized)."""
        return self._finalized

    def configure_node(self) -> None:
        """Run the unmanaged node's constructor over this node."""
        ros_args, kwargs = self._construction
        self.unmanaged.__init__(self, ros_args=ros_args, **kwargs)

    def on_configure(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Declare and validate the parameters, build the logic, create the publishers."""
        before = entities(self)
        try:
            self.configure_node()
        except StartError:
            self.unconfigure(created_since(self, before))
            self.get_logger().error('configure failed: the node stays unconfigured')
            return TransitionCallbackReturn.FAILURE
        self._configured = created_since(self, before)
        for timer in self._configured['timers']:     # inactive: activate starts them
            timer.cancel()
        self.get_logger().info('configured (inactive)')
        return super().on_configure(state)

    def on_activate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Enable the publishers, then start the subscriptions and timers."""
        result = super().on_activate(state)
        self.active = True
        for timer in self._configured.get('timers', ()):
            timer.reset()
        self.start_inputs()
        self.get_logger().info('active')
        return result

    def on_deactivate(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Stop the inputs and timers, publish the zero commands, disable the publishers."""
        self.stop_inputs()
        for timer in self._configured.get('timers', ()):
            timer.cancel()
        self.send(self.halt(self.now()))
        self.active = False
        self.get_logger().info('inactive: stopped')
        return super().on_deactivate(state)

    def on_cleanup(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Destroy what configure created; drop the logic."""
        self.unconfigure(self._configured)
        self.get_logger().info('cleaned up (unconfigured)')
        return super().on_cleanup(state)

    def on_shutdown(self, state: LifecycleState) -> TransitionCallbackReturn:
        """Deactivate and clean up as ``state`` (the state shut down from) requires."""
        if state.label == 'active':
            self.on_deactivate(state)
        if state.label in ('active', 'inactive'):
            self.unconfigure(self._configured)
        self._finalized = True
        self.get_logger().info('shut down (finalized): exiting')
        return super().on_shutdown(state)

    def on_error(self, state: LifecycleState) -> TransitionCallbackReturn:
        """After a transition raised: destroy all it and configure made; unconfigured again."""
        self.get_logger().error(f'an error in a transition from {state.label}: the node is '
                                'unconfigured again')
        self.active = False
        self.unconfigure(created_since(self, self._constructed))
        return super().on_error(state)

    def start_inputs(self) -> None:
        """Create the logic's subscriptions and timers."""
        self.deferred.start()

    def stop_inputs(self) -> None:
        """Destroy the logic's subscriptions and timers."""
        self.deferred.stop()

    def unconfigure(self, created: Entities) -> None:
        """Destroy ``created`` and the parameter callbacks; the node is unconfigured again."""
        destroy(self, created)
        for callback, remove in self._parameter_callbacks:
            remove(self, callback)
        self._parameter_callbacks = []
        self._configured = {}
        self.deferred = DeferredInputs(self)
        self.logic = None


class ManagedControllerNode(ManagedNode, ControllerNode):
    """``controller_managed``: :class:`ControllerNode` as a lifecycle node."""

    unmanaged = ControllerNode
    default_name = 'controller'
    schema = CONTROLLER

    def halt(self, now: float) -> List[Publication]:
        """Return a zero command and a ``stopped`` status saying the node is inactive."""
        return self.logic.idle(now, INACTIVE_REASON)


class ManagedRobotControllerNode(RobotControllerNode):
    """
    A robot's node in a managed fleet controller: its inputs follow the fleet's state.

    Not a lifecycle node itself (``/fleet_controller`` is): its publishers exist from configure,
    its subscriptions from activate, and it publishes only while the fleet is active.
    """

    def __init__(self, fleet: 'ManagedFleetControllerNode', values: Mapping[str, Any], *,
                 ros_args: Sequence[str] = ()) -> None:
        self.deferred = DeferredInputs(self)
        self.managed_fleet = fleet
        try:
            super().__init__(fleet, values, ros_args=ros_args)
        except StartError:
            self.destroy_node()
            raise
        fleet.robots_created.append(self)

    def wire(self, inlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
             outlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
             steady: bool = False, rate_scale: float = 1.0) -> None:
        """Create the publishers now; keep the subscriptions for the fleet's activate."""
        self.wire_outputs(outlets)
        self.deferred.inputs = (inlets, steady, rate_scale)

    def deliver(self, publications: List[Publication]) -> None:
        """Publish on this node's publishers while the fleet is active."""
        if self.managed_fleet.active:
            super().deliver(publications)


class ManagedFleetControllerNode(ManagedNode, FleetControllerNode):
    """``fleet_controller_managed``: :class:`FleetControllerNode` as a lifecycle node."""

    unmanaged = FleetControllerNode
    default_name = 'fleet_controller'
    schema = FLEET_CONTROLLER
    robot_node_class = ManagedRobotControllerNode

    def __init__(self, *, ros_args: Sequence[str] = (), **kwargs: Any) -> None:
        self.robot_nodes: List[RobotControllerNode] = []
        self.robots_created: List[ManagedRobotControllerNode] = []
        super().__init__(ros_args=ros_args, **kwargs)

    def configure_node(self) -> None:
        """Build the fleet and its robots' nodes, and let them join this node's executor."""
        self.robots_created = []
        super().configure_node()
        executor = self.executor
        if executor is not None:
            for node in self.robot_nodes:
                executor.add_node(node)

    def halt(self, now: float) -> List[Publication]:
        """Return a zero command and a ``stopped`` status for each robot."""
        return [p for member in self.logic.members.values()
                for p in member.idle(now, INACTIVE_REASON)]

    def start_inputs(self) -> None:
        """Start the fleet's timer and every robot's subscriptions."""
        super().start_inputs()
        for node in self.robots_created:
            node.deferred.start()

    def stop_inputs(self) -> None:
        """Stop every robot's subscriptions and the fleet's timer."""
        for node in self.robots_created:
            node.deferred.stop()
        super().stop_inputs()

    def unconfigure(self, created: Entities) -> None:
        """Destroy the robots' nodes, then what configure created here."""
        executor = self.executor
        for node in self.robots_created:
            if executor is not None:
                executor.remove_node(node)
            node.destroy_node()
        self.robots_created = []
        self.robot_nodes = []
        super().unconfigure(created)


class ManagedSupervisorNode(ManagedNode, SupervisorNode):
    """``supervisor_managed``: :class:`SupervisorNode` as a lifecycle node."""

    unmanaged = SupervisorNode
    default_name = 'supervisor'
    schema = SUPERVISOR

    def ended(self) -> bool:
        """Return whether the node was shut down, or every robot converged (as unmanaged)."""
        return super().ended() or (self.logic is not None and self.finished)


class ManagedUnicycleSimNode(ManagedNode, UnicycleSimNode):
    """``unicycle_sim_managed``: :class:`UnicycleSimNode` as a lifecycle node."""

    unmanaged = UnicycleSimNode
    default_name = 'unicycle_sim'
    schema = SIMULATOR


class ManagedGoalPlannerNode(ManagedNode, GoalPlannerNode):
    """``goal_planner_managed``: :class:`GoalPlannerNode` as a lifecycle node."""

    unmanaged = GoalPlannerNode
    default_name = 'goal_planner'
    schema = GOAL_PLANNER

    def halt(self, now: float) -> List[Publication]:
        """Return a zero nominal command: the filtering controller stops the robot at once."""
        return self.logic.stop(now)


def _run(node_class: Type[ManagedNode]) -> None:
    run(node_class, finished=lambda node: node.ended(), name=node_class.default_name)


def controller() -> None:
    """Run ``controller_managed`` until SIGINT, SIGTERM or its shutdown transition."""
    _run(ManagedControllerNode)


def fleet_controller() -> None:
    """Run ``fleet_controller_managed`` until SIGINT, SIGTERM or its shutdown transition."""
    _run(ManagedFleetControllerNode)


def supervisor() -> None:
    """Run ``supervisor_managed`` until SIGINT, SIGTERM, shutdown or convergence."""
    _run(ManagedSupervisorNode)


def unicycle_sim() -> None:
    """Run ``unicycle_sim_managed`` until SIGINT, SIGTERM or its shutdown transition."""
    _run(ManagedUnicycleSimNode)


def goal_planner() -> None:
    """Run ``goal_planner_managed`` until SIGINT, SIGTERM or its shutdown transition."""
    _run(ManagedGoalPlannerNode)
