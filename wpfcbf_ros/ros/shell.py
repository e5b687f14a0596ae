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
The generic rclpy shell: a node logic wired from its own declarations and the topic table.

:class:`LogicNode` does for any node logic what each executable would otherwise do by hand:
declare its parameters, build it, create its publishers, subscriptions and timers with the
types, QoS, names and codecs of the topic table (:mod:`wpfcbf_ros.nodes.topics`), tell time,
and route what its handlers return. :func:`run` runs such a node until a signal or shutdown.
"""

from collections import Counter
import dataclasses
import gc
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import (PublisherEventCallbacks, QoSRequestedIncompatibleQoSInfo,
                                 SubscriptionEventCallbacks)
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException
import rclpy.logging
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.qos import QoSCompatibility, QoSPolicyKind, QoSProfile, qos_check_compatible
from rclpy.qos_overriding_options import InvalidQosOverridesError, QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
from rclpy.subscription import Subscription
from rclpy.timer import Timer

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.diagnostics import DIAGNOSTICS_PERIOD, DiagnosticReport
from wpfcbf_ros.nodes.logic import (Handler, NodeLogic, Publication, Service, SetResult,
                                    undecodable)
from wpfcbf_ros.nodes.topics import DIAGNOSTICS_TOPIC, PUBLISHED, Route, route
from wpfcbf_ros.params.qos_overrides import POLICIES, PREFIX
from wpfcbf_ros.params.ros_arguments import check_ros_arguments
from wpfcbf_ros.params.schema import ParamSpec
from wpfcbf_ros.ros import stop
from wpfcbf_ros.ros.conversions import describe_qos, message_class, qos_profile, RCLPY_MESSAGES
from wpfcbf_ros.ros.executor import make_executor
from wpfcbf_ros.ros.parameters import declare_from_schema, validation_callback

__all__ = ['EndpointTypeCheck', 'IncompatibleQos', 'LogicNode', 'StartError', 'build_logic',
           'node_seconds', 'run', 'steady_timer']

#: The longest the spin loop waits before it looks at the stop flag again (s).
SPIN_PERIOD = 0.05
#: While simulated time has not started, how often a node says it waits (s, steady clock).
WAITING_PERIOD = 1.0


class StartError(Exception):
    """A node cannot start (invalid parameters); already logged as fatal. Exit code 1."""


def build_logic(node: Node, schema: Mapping[str, ParamSpec], factory: Callable[[dict], Any],
                ros_args: Sequence[str] = ()) -> Any:
    """
    Declare ``schema`` on ``node`` and build its logic from the values it took.

    The parameter files and ``-p`` overrides of ``ros_args`` are checked first
    (:func:`check_ros_arguments`), then rclpy checks each declared value alone, then the logic
    validates the whole set. Any rejection is logged as fatal, naming the parameter, and raises
    :class:`StartError`.
    """
    try:
        check_ros_arguments(node.get_fully_qualified_name(), schema, ros_args)
        return factory(declare_from_schema(node, schema))
    except ParameterError as exc:
        node.get_logger().fatal(f'invalid parameters: {exc}')
        raise StartError(str(exc)) from None


def node_seconds(node: Node) -> float:
    """Return the node's clock in seconds (simulated time under ``use_sim_time``)."""
    return node.get_clock().now().nanoseconds * 1e-9


def steady_timer(node: Node, period: float, callback: Callable[[], None]) -> Timer:
    """Return a timer on the steady clock, which runs whether or not ``/clock`` does."""
    return node.create_timer(period, callback, clock=Clock(clock_type=ClockType.STEADY_TIME))


class EndpointTypeCheck:
    """
    Log an error, once per type, when the other side of a topic uses another message type.

    DDS does not match a Twist publisher with a TwistStamped subscription, and neither side
    hears of it: a robot then never moves and nothing says why. ``side`` is ``publishers`` (a
    subscriber checks who publishes) or ``subscriptions`` (a publisher checks who subscribes).
    Call it periodically (graph changes are not signalled to Python).
    """

    def __init__(self, node: Node, topic: str, expected: str, side: str, hint: str) -> None:
        self.node = node
        self.topic = topic
        self.expected = expected
        self.side = side
        self.hint = hint
        self.reported: set = set()

    def __call__(self) -> None:
        """Look at the topic's endpoints now; log what does not match."""
        endpoints = (self.node.get_publishers_info_by_topic(self.topic)
                     if self.side == 'publishers'
                     else self.node.get_subscriptions_info_by_topic(self.topic))
        for info in endpoints:
            if info.topic_type != self.expected and info.topic_type not in self.reported:
                self.reported.add(info.topic_type)
                self.node.get_logger().error(
                    f'{self.topic}: {info.node_namespace.rstrip("/")}/{info.node_name} uses '
                    f'{info.topic_type}, this node {self.expected}: they cannot talk '
                    f'({self.hint})')


def _node_fqn(namespace: str, name: str) -> str:
    return f'{namespace.rstrip("/")}/{name}'


class IncompatibleQos:
    """
    Log an error when a peer of one of the node's endpoints cannot match its QoS.

    DDS connects a publisher and a subscription only if the publisher offers at least what the
    subscription requests (a best-effort publisher cannot serve a reliable subscription; an
    offered deadline must be no longer than the requested one). Otherwise no message passes,
    and only the middleware's incompatible-QoS event says so: this is its callback, for the
    endpoint of ``side`` (``publisher`` or ``subscription``) on ``topic`` (resolved). The line
    names the topic, the policy the middleware reports, each peer whose profile does not match
    (its node and profile, from the graph) and, for a policy the node takes overrides of, the
    parameter that sets this side's.
    """

    def __init__(self, node: Node, topic: str, side: str) -> None:
        self.node = node
        self.topic = topic
        self.side = side
        #: The endpoint, once created (its QoS is the one used, overrides applied).
        self.endpoint: Optional[Any] = None

    def own_profile(self) -> Optional[QoSProfile]:
        """
        Return this endpoint's QoS as the graph reports it, or as it was created.

        The graph's profiles are compared with each other: it reports an unset deadline or
        lease differently from a profile made in Python.
        """
        me = _node_fqn(self.node.get_namespace(), self.node.get_name())
        mine = self.node.get_publishers_info_by_topic(self.topic) if self.side == 'publisher' \
            else self.node.get_subscriptions_info_by_topic(self.topic)
        for info in mine:
            if _node_fqn(info.node_namespace, info.node_name) == me:
                return info.qos_profile
        return self.endpoint.qos_profile if self.endpoint is not None else None

    def peers(self, own: QoSProfile) -> List[str]:
        """Return the peer endpoints whose QoS does not match ``own``: node (profile: why)."""
        if self.side == 'publisher':
            infos = self.node.get_subscriptions_info_by_topic(self.topic)
        else:
            infos = self.node.get_publishers_info_by_topic(self.topic)
        out = []
        for info in infos:
            pair = (own, info.qos_profile) if self.side == 'publisher' \
                else (info.qos_profile, own)
            compatibility, reason = qos_check_compatible(*pair)
            if compatibility == QoSCompatibility.ERROR:
                why = '; '.join(part.strip().removeprefix('ERROR:').strip()
                                for part in reason.split(';') if part.strip())
                out.append(f'{_node_fqn(info.node_namespace, info.node_name)} '
                           f'({describe_qos(info.qos_profile)}: {why})')
        return out

    def __call__(self, event: QoSRequestedIncompatibleQoSInfo) -> None:
        """Log the incompatibility the middleware reports."""
        policy = QoSPolicyKind(event.last_policy_kind).name.lower()
        own = self.own_profile()
        other = 'subscription' if self.side == 'publisher' else 'publisher'
        peers = ', '.join(self.peers(own)) if own is not None else ''
        created = self.endpoint.qos_profile if self.endpoint is not None else own
        mine = f' ({describe_qos(created)})' if created is not None else ''
        hint = f'; {PREFIX}.{self.topic}.{self.side}.{policy} sets this side\'s' \
            if policy in POLICIES else ''
        self.node.get_logger().error(
            f'{self.topic}: incompatible QoS, policy {policy}: this {self.side}{mine} and the '
            f'{other} of {peers or "a peer not in the graph yet"}: no message passes between '
            f'them{hint}')


class LogicNode(Node):
    """
    A node logic as an rclpy node.

    The constructor declares the parameters of ``schema``, builds the logic from their values
    (:func:`build_logic`), sets its loggers (``log``: warnings, ``info``: information) and routes
    parameter changes through the logic's ``set_parameters``. :meth:`wire` then creates a
    publisher per topic of ``publications()``, a service per entry of ``services()`` and the
    ``/diagnostics`` publisher and timer (:meth:`wire_outputs`), then a subscription per topic
    of ``subscriptions()`` and a timer per entry of ``timers()`` (:meth:`wire_inputs`), in that
    order, and publishes what ``start()`` returns.

    A robot's own topics are named relative to its node (``odom``, ``~/parameter_requests``:
    the table's ``own_name``), so that ``__ns`` and remapping place them; the others in full. A
    publisher sends the serialized bytes of the table's ``encode_cdr`` where it has one. A
    subscription hands the logic the decoded message and :meth:`now` (from the bytes of a raw
    subscription where the table has ``decode_cdr``); a message that does not decode is dropped
    and counted in :attr:`decode_errors`. Under ``use_sim_time``, until
    ``/clock`` has started, messages are left unused (the clock cannot judge their stamps yet)
    and a logic with ``waiting(now)`` publishes what that returns once a second.
    """

    def __init__(self, node_name: str, schema: Mapping[str, ParamSpec],
                 make_logic: Callable[[dict], NodeLogic], *, ros_args: Sequence[str] = (),
                 **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.logic: Any = build_logic(self, schema, make_logic, ros_args)
        logger = self.get_logger()
        self.logic.log = logger.warning
        self.logic.info = logger.info
        self.add_on_set_parameters_callback(validation_callback(self.apply_parameters))
        params = self.logic.params
        self.stamped = bool(params.get('cmd_vel_stamped', False))
        self.use_sim_time = bool(params.get('use_sim_time', False))
        #: Messages that did not decode, by topic.
        self.decode_errors: Counter = Counter()
        #: The rclpy publisher or subscription of each topic of the logic.
        self.endpoints: Dict[str, Any] = {}
        self._outlets: Dict[str, Callable[[Any], None]] = {}
        self._logic_timers: List[Timer] = []
        self._timer_clock: Optional[Clock] = None
        self._rate_scale = 1.0
        self.wait_timer: Optional[Timer] = None
        #: Checks of the message types on the other side of topics (:meth:`check_types`).
        self.type_checks: List[EndpointTypeCheck] = []
        #: The timer of ``/diagnostics`` (None: the logic reports none).
        self.diagnostics_timer: Optional[Timer] = None

    def wire(self, inlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
             outlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
             steady: bool = False, rate_scale: float = 1.0) -> None:
        """
        Create the logic's outputs, then its inputs (see the class); publish its ``start()``.

        ``inlets`` take a topic's rclpy messages instead of the logic's handler, ``outlets``
        take the logic's messages on a topic instead of a publisher (none is created). Timers
        run on the node's clock, or with ``steady`` on the steady clock, ``rate_scale`` times
        faster than their periods.
        """
        self.wire_outputs(outlets)
        self.wire_inputs(inlets, steady, rate_scale)

    def wire_outputs(self, outlets: Optional[Mapping[str, Callable[[Any], None]]] = None) -> None:
        """Create the publishers, services and diagnostics of :meth:`wire` (managed: configure)."""
        outlets = outlets or {}
        for topic in self.logic.publications():
            self._outlets[topic] = outlets.get(topic) or self.publisher(topic)
        for name, service in self.logic.services().items():
            self.serve(name, service)
        self.wire_diagnostics()

    def wire_inputs(self, inlets: Optional[Mapping[str, Callable[[Any], None]]] = None,
                    steady: bool = False, rate_scale: float = 1.0) -> None:
        """Create the subscriptions and timers of :meth:`wire`; publish ``start()``."""
        inlets = inlets or {}
        for topic, handler in self.logic.subscriptions().items():
            self.subscribe(topic, handler, inlets.get(topic))
        if steady:
            self._timer_clock = Clock(clock_type=ClockType.STEADY_TIME)
        self._rate_scale = rate_scale
        self.restart_timers()
        if self.use_sim_time and hasattr(self.logic, 'waiting'):
            self.wait_timer = steady_timer(self, WAITING_PERIOD, self.wait_callback)
        self.send(self.logic.start())

    def wire_diagnostics(self) -> None:
        """
        Publish the logic's ``diagnostics(now)`` on ``/diagnostics``, if it has that method.

        One DiagnosticArray every :data:`~wpfcbf_ros.nodes.diagnostics.DIAGNOSTICS_PERIOD` s of
        the steady clock: the statuses keep coming when ``/clock`` stops or has not started,
        which is when they matter, and at the rate diagnostic_aggregator expects whatever the
        simulation's real-time factor. The array and the rules are stamped and judged with the
        node's clock (:meth:`now`), the clock the node's messages are stamped in.
        """
        report = getattr(self.logic, 'diagnostics', None)
        if report is None:
            return
        publish = self.publisher(DIAGNOSTICS_TOPIC)

        def callback() -> None:
            now = self.now()
            publish(DiagnosticReport(now, tuple(report(now))))
        self.diagnostics_timer = steady_timer(self, DIAGNOSTICS_PERIOD, callback)

    def check_types(self) -> None:
        """Run the node's :class:`EndpointTypeCheck` s (:attr:`type_checks`) once."""
        for check in self.type_checks:
            check()

    def ros_name(self, r: Route) -> str:
        """Return the name this node gives a topic: relative for its robot's own topics."""
        own = r.spec.own_name and r.robot and r.robot == getattr(self.logic, 'robot', None)
        return r.spec.own_name if own else r.topic

    def publisher(self, topic: str) -> Callable[[Any], None]:
        """Create the publisher of ``topic``; return what publishes a logic message on it."""
        r = route(topic)
        publisher = self.create_endpoint(Publisher, message_class(r.ros_type(self.stamped)),
                                         self.ros_name(r), qos_profile(PUBLISHED))
        self.endpoints[topic] = publisher
        # bytes where the table writes them (rclpy publishes them as they are), else a message
        encode = r.cdr_encoder(self.stamped) or r.encoder(RCLPY_MESSAGES, self.stamped)

        def publish(message: Any) -> None:
            publisher.publish(encode(message))
        return publish

    def subscribe(self, topic: str, handler: Handler,
                  inlet: Optional[Callable[[Any], None]] = None) -> None:
        """
        Subscribe to ``topic``: its messages to ``inlet``, or decoded to ``handler``.

        A topic whose table entry reads serialized messages (``decode_cdr``) is subscribed to
        raw, and the handler is given what that decoder reads from the bytes: no message
        object is built. Bytes it cannot read are dropped and counted as any message that does
        not decode.
        """
        r = route(topic)
        raw_decode = None if inlet is not None else r.cdr_decoder(self.stamped)
        decode = raw_decode or r.spec.decode

        def callback(msg: Any) -> None:
            now = self.now()            # one clock read; 0 until /clock starts (use_sim_time)
            if self.use_sim_time and now <= 0.0:
                return
            try:
                message = decode(msg, now)
            except ValueError as exc:
                undecodable(self.logic, self.decode_errors, topic, exc,
                            self.get_logger().warning)
                return
            self.send(handler(message, now))
        self.endpoints[topic] = self.create_endpoint(
            Subscription, message_class(r.ros_type(self.stamped)), self.ros_name(r),
            qos_profile(r.spec.qos), callback=inlet or callback, raw=raw_decode is not None)

    def create_endpoint(self, kind: type, msg_type: type, name: str, qos: QoSProfile,
                        **kwargs: Any) -> Any:
        """
        Create a publisher or a subscription (``kind``), its QoS overridable, its events logged.

        The history, depth and reliability of ``qos`` can be overridden by the read-only
        parameters ``qos_overrides.<topic>.<publisher|subscription>.<policy>`` that rclpy
        declares here (``QoSOverridingOptions.with_default_policies()``); an incompatible
        peer is logged as an error (:class:`IncompatibleQos`). An override rclpy refuses is
        logged as fatal and raises :class:`StartError`. ``kwargs`` go to
        ``create_subscription`` (``callback``, ``raw``).
        """
        side = 'publisher' if kind is Publisher else 'subscription'
        log = IncompatibleQos(self, self.resolve_topic_name(name), side)
        options = QoSOverridingOptions.with_default_policies()
        endpoint: Any
        try:
            if kind is Publisher:
                endpoint = self.create_publisher(
                    msg_type, name, qos, qos_overriding_options=options,
                    event_callbacks=PublisherEventCallbacks(incompatible_qos=log))
            else:
                endpoint = self.create_subscription(
                    msg_type, name, kwargs.pop('callback'), qos, qos_overriding_options=options,
                    event_callbacks=SubscriptionEventCallbacks(incompatible_qos=log), **kwargs)
        except (ParameterException, InvalidQosOverridesError, RuntimeError) as exc:
            self.get_logger().fatal(f'invalid parameters: {PREFIX}.{log.topic}.{side}: {exc}')
            raise StartError(str(exc)) from None
        log.endpoint = endpoint
        return endpoint

    def serve(self, name: str, service: Service) -> None:
        """
        Offer the logic's service ``name``; relative to this node (``~/enable``) when it is its.

        The request is copied into the logic's request dataclass field by field, the response
        back likewise, and what the call publishes is sent.
        """
        own = getattr(self.logic, 'fqn', None)
        ros_name = f'~/{name[len(own) + 1:]}' if own and name.startswith(f'{own}/') else name
        names = [f.name for f in dataclasses.fields(service.request)]

        def callback(request: Any, response: Any) -> Any:
            reply, publications = service.handler(
                service.request(**{n: getattr(request, n) for n in names}), self.now())
            for field in dataclasses.fields(reply):
                setattr(response, field.name, getattr(reply, field.name))
            self.send(publications)
            return response
        self.endpoints[name] = self.create_service(message_class(service.ros_type), ros_name,
                                                   callback)

    def restart_timers(self) -> None:
        """(Re)create the logic's timers, from what its ``timers()`` says now."""
        for timer in self._logic_timers:
            self.destroy_timer(timer)
        self._logic_timers = [
            self.create_timer(period / self._rate_scale, self._tick(handler),
                              clock=self._timer_clock)
            for period, handler in self.logic.timers()]

    def _tick(self, handler: Handler) -> Callable[[], None]:
        def callback() -> None:
            self.send(handler(self.now()))
        return callback

    def now(self) -> float:
        """
        Return the time the logic is given: the node's clock in seconds.

        Without ``use_sim_time`` the node's clock (ROS time, not overridden) is the system
        clock, read here directly: every message's callback reads it, and rclpy's
        ``Clock.now`` takes about 5 us to build its ``Time``.
        """
        if self.use_sim_time:
            return node_seconds(self)
        return time.time_ns() * 1e-9

    def clock_started(self) -> bool:
        """Return whether the node's clock runs (always, unless waiting for ``/clock``)."""
        return not self.use_sim_time or self.get_clock().now().nanoseconds > 0

    def wait_callback(self) -> None:
        """Until ``/clock`` starts, say so and publish what the logic's ``waiting`` returns."""
        if self.clock_started():
            if self.wait_timer is not None:
                self.wait_timer.cancel()
            return
        self.get_logger().warning('use_sim_time is true and /clock has not started yet',
                                  throttle_duration_sec=10.0)
        self.send(self.logic.waiting(self.now()))

    def send(self, publications: List[Publication]) -> None:
        """Publish what a handler of the logic returned, each on its topic."""
        for topic, message in publications:
            self._outlets[topic](message)

    def apply_parameters(self, values: Dict[str, Any]) -> SetResult:
        """Validate and apply a parameter change in the logic (atomic; rejected: unchanged)."""
        result = self.logic.set_parameters(values, strict=True)
        if not result.successful:
            self.get_logger().warning(f'rejected parameters: {result.reason}')
        elif 'use_sim_time' in values:
            self.use_sim_time = bool(values['use_sim_time'])
        return result


def _settle_heap() -> None:
    """
    Move what start-up allocated out of the garbage collector's reach (``gc.freeze``).

    The node's modules, message types, parameters and logic are kept until it ends; left in
    the collected generations, every full collection, rare but unforeseeable, walks them
    again: 15 to 30 ms in a fleet controller of 20 robots, every robot's command that late.
    Frozen, a full collection walks only what the node allocated since.
    """
    gc.collect()
    gc.freeze()


def run(make_node: Callable[..., Node], args: Optional[Sequence[str]] = None,
        finished: Optional[Callable[[Any], bool]] = None, name: str = 'wpfcbf_ros') -> None:
    """
    Run a node until SIGINT, SIGTERM, shutdown or ``finished(node)``; exit code 0.

    SIGINT and SIGTERM unwind the start-up at once, and once the node spins they only request a
    stop (:mod:`wpfcbf_ros.ros.stop`): the loop ends between two waits, the node is destroyed,
    and rclpy is shut down last, so no callback runs on a context that is gone.
    ``make_node(ros_args=...)`` receives the command line. A node whose parameters are invalid,
    or a command line that rcl cannot read, exits with code 1 and a fatal log, without a
    traceback.
    """
    stop.install()
    argv = list(sys.argv if args is None else args)
    executor: Optional[Executor] = None
    node = None
    failed = False
    try:
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
        node = make_node(ros_args=argv)
        executor = make_executor(node)
        executor.add_node(node)
        _settle_heap()
        stop.running()
        while not stop.requested() and rclpy.ok() and not (finished and finished(node)):
            executor.spin_once(timeout_sec=SPIN_PERIOD)
    except StartError:
        failed = True
    except RuntimeError as exc:     # rcl's RCLError from init: e.g. a file rcl cannot read
        if node is not None:
            raise
        rclpy.logging.get_logger(name).fatal(f'cannot start: {exc}')
        failed = True
    except (KeyboardInterrupt, ExternalShutdownException, stop.StopRequested):
        pass
    finally:
        stop.running()
        with stop.teardown():
            if executor is not None:
                executor.shutdown()
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
    if failed:
        raise SystemExit(1)
