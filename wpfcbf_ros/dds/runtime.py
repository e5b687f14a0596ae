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
Run one node logic over DDS: its subscriptions as readers, its publications as writers, its timers.

A :class:`DdsNode` is what an rclpy node is to the ROS shells, with nothing but a participant:
samples are taken as they arrive and handed to the logic with the node's clock, timers fire on
that clock at multiples of their period (a late tick fires once, and the next stays on the
grid), and what a handler returns is written at once or, under an injected delay, later. An
injected fault on the receiving side (``in:``) drops a sample or hands it over later.

The clock is the system's (seconds since the node started, monotonic), or with
``use_sim_time`` the latest ``/clock`` (rosgraph_msgs/Clock), as in ROS 2. Until ``/clock``
has started, no timer fires, no sample but ``/clock``'s reaches the logic, and a logic that has
``waiting(now)`` publishes what it returns once a second (the controller: a zero command and a
status saying it waits).

A logic with ``diagnostics(now)`` also publishes its statuses on ``/diagnostics`` every
:data:`~wpfcbf_ros.nodes.diagnostics.DIAGNOSTICS_PERIOD` s of the node's clock (under
``use_sim_time`` they pause with ``/clock``; the rclpy shell's run on the steady clock).
"""

from collections import Counter
import heapq
import itertools
import math
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Tuple

from cyclonedds.core import InstanceState, ReadCondition, SampleState, ViewState, WaitSet
from cyclonedds.domain import DomainParticipant
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from wpfcbf_ros.dds.channels import Channel, channel, dds_qos, dds_topic_name
from wpfcbf_ros.dds.faults import FaultPlan
from wpfcbf_ros.nodes.diagnostics import DIAGNOSTICS_PERIOD, DiagnosticReport
from wpfcbf_ros.nodes.logic import undecodable
from wpfcbf_ros.nodes.topics import CLOCK_TOPIC, DIAGNOSTICS_TOPIC, PUBLISHED

__all__ = ['DdsNode', 'stderr_logger']

#: The longest a spin waits, so that a stop request is seen promptly (s).
MAX_WAIT = 0.1
#: Samples taken from one reader per wake-up.
TAKE = 64
#: While simulated time has not started, how often a node says it waits (s, system clock).
WAITING_PERIOD = 1.0


def stderr_logger(name: str) -> Callable[[str], None]:
    """Return a logger that writes ``[name] text`` lines to stderr."""
    def log(text: str) -> None:
        sys.stderr.write(f'[{name}] {text}\n')
        sys.stderr.flush()
    return log


class DdsNode:
    """
    One node logic on a DDS participant.

    Parameters
    ----------
    logic
        A node logic: ``subscriptions()``, ``timers()`` and, if it publishes, ``publications()``.
    participant
        Where its readers and writers live.
    cmd_vel_stamped
        ``cmd_vel`` is geometry_msgs/TwistStamped rather than Twist.
    faults
        Drops and delays injected into its publications and subscriptions; each rule must
        name a topic the node has on that side (ValueError otherwise).
    reader_qos
        QoS of every reader instead of each topic's own (a recorder asks for every sample).
    rate_scale
        Timers fire this many times faster than their period says (the simulator's
        ``real_time_factor``).
    log
        Where a message that does not decode is reported (it is then dropped and counted in
        ``decode_errors``, by topic: :func:`~wpfcbf_ros.nodes.logic.undecodable`).
    use_sim_time
        The node's clock is the latest ``/clock``, not the system's.

    """

    def __init__(self, logic: Any, participant: DomainParticipant, *,
                 cmd_vel_stamped: bool = False, faults: Optional[FaultPlan] = None,
                 reader_qos: Optional[Any] = None, rate_scale: float = 1.0,
                 log: Optional[Callable[[str], None]] = None,
                 clock: Callable[[], float] = time.monotonic,
                 use_sim_time: bool = False) -> None:
        self.logic = logic
        self.log = log or stderr_logger(type(logic).__name__)
        self.participant = participant
        self.faults = faults or FaultPlan()
        self._clock = clock
        self._start = clock()
        self._stop = False
        self._topics: Dict[str, Topic] = {}
        self._waitset = WaitSet(participant)
        self._readers: List[Tuple[str, DataReader, ReadCondition, Channel, Callable]] = []
        mask = SampleState.NotRead | ViewState.Any | InstanceState.Any
        #: Simulated time of the latest /clock, None before the first (use_sim_time only).
        self.sim_time: Optional[float] = None
        self._use_sim_time = use_sim_time
        self._waited = -math.inf
        subscriptions = dict(logic.subscriptions())
        if use_sim_time:
            subscriptions[CLOCK_TOPIC] = self._clock_callback
        for topic, handler in subscriptions.items():
            ch = channel(topic, cmd_vel_stamped)
            reader = DataReader(participant, self._topic(topic, ch), qos=reader_qos or
                                ch.reader_qos)
            condition = ReadCondition(reader, mask)
            self._waitset.attach(condition)
            self._readers.append((topic, reader, condition, ch, handler))
        self._writers: Dict[str, Tuple[DataWriter, Channel]] = {}
        report = getattr(logic, 'diagnostics', None)
        published = list(getattr(logic, 'publications', list)())
        for topic in published + ([DIAGNOSTICS_TOPIC] if report is not None else []):
            ch = channel(topic, cmd_vel_stamped)
            self._writers[topic] = (DataWriter(participant, self._topic(topic, ch),
                                               qos=dds_qos(PUBLISHED)), ch)
        self._timers = [[period / rate_scale, period / rate_scale, handler]
                        for period, handler in logic.timers()]
        if report is not None:
            self._timers.append([DIAGNOSTICS_PERIOD, DIAGNOSTICS_PERIOD,
                                 lambda now: [(DIAGNOSTICS_TOPIC,
                                               DiagnosticReport(now, tuple(report(now))))]])
        self.faults.check(subscriptions, self._writers)
        self._held: List[Tuple[float, int, str, Any]] = []
        self._incoming: List[Tuple[float, int, Callable, Any]] = []
        self._order = itertools.count()
        #: Samples dropped because they did not decode, by topic.
        self.decode_errors: Counter = Counter()

    def _topic(self, topic: str, ch: Channel) -> Topic:
        if topic not in self._topics:
            self._topics[topic] = Topic(self.participant, dds_topic_name(topic), ch.dds_type)
        return self._topics[topic]

    def now(self) -> float:
        """Return the node's clock: simulated time, or seconds since the node started."""
        if self._use_sim_time:
            return 0.0 if self.sim_time is None else self.sim_time
        return self._clock() - self._start

    def _clock_callback(self, msg: Any, now: float) -> List[Tuple[str, Any]]:
        if self.sim_time is not None and msg.stamp < self.sim_time:
            for timer in self._timers:        # time went back (a new simulation): new grid
                timer[0] = msg.stamp + timer[1]
        self.sim_time = msg.stamp
        return []

    def publish(self, publications: List[Tuple[str, Any]]) -> None:
        """
        Write a handler's publications, subject to the injected faults.

        Raises
        ------
        KeyError
            The logic published on a topic missing from its ``publications()``.

        """
        now = self.now()
        for topic, message in publications:
            hold = self.faults.delay(topic, now)
            if hold == 0.0:
                self._write(topic, message)
            elif math.isfinite(hold):
                heapq.heappush(self._held, (now + hold, next(self._order), topic, message))

    def _write(self, topic: str, message: Any) -> None:
        if topic not in self._writers:
            raise KeyError(f'{type(self.logic).__name__} published on {topic}, which is not in '
                           f'its publications()')
        writer, ch = self._writers[topic]
        writer.write(ch.encode(message))

    def request_stop(self) -> None:
        """Make :meth:`spin` return (safe from a signal handler)."""
        self._stop = True

    def spin_once(self, timeout: float) -> None:
        """Wait up to ``timeout`` s for data, then handle it, due timers and held messages."""
        wait = min(timeout, MAX_WAIT, self._next_due() - self.now())
        if wait > 0.0:
            self._waitset.wait(duration(seconds=wait))
        for topic, reader, condition, ch, handler in self._readers:
            for sample in reader.take(TAKE, condition=condition):
                if not sample.sample_info.valid_data:
                    continue
                self.deliver(topic, ch, handler, sample)
        now = self.now()
        if self._use_sim_time and self.sim_time is None:
            self._wait_for_clock()
            return
        for timer in self._timers:
            due, period, handler = timer
            if due <= now:
                self.publish(handler(now))
                timer[0] = due + period * max(1.0, math.floor((now - due) / period) + 1.0)
        while self._incoming and self._incoming[0][0] <= now:
            _, _, handler, message = heapq.heappop(self._incoming)
            self.publish(handler(message, now))
        while self._held and self._held[0][0] <= now:
            _, _, topic, message = heapq.heappop(self._held)
            self._write(topic, message)

    def deliver(self, topic: str, ch: Channel, handler: Callable, sample: Any) -> None:
        """
        Decode a sample and hand it to its handler; one that does not decode is dropped.

        A receiving-side fault drops it, or holds it for its delay. Under ``use_sim_time``,
        samples that arrive before the first ``/clock`` are dropped: the node's clock cannot
        judge their stamps yet.
        """
        if self._use_sim_time and self.sim_time is None and topic != CLOCK_TOPIC:
            return
        now = self.now()
        try:
            message = ch.decode(sample, now)
        except ValueError as exc:
            undecodable(self.logic, self.decode_errors, topic, exc, self.log)
            return
        hold = self.faults.delay(topic, now, 'in')
        if hold == 0.0:
            self.publish(handler(message, now))
        elif math.isfinite(hold):
            heapq.heappush(self._incoming, (now + hold, next(self._order), handler, message))

    def _wait_for_clock(self) -> None:
        waiting = getattr(self.logic, 'waiting', None)
        if waiting is not None and self._clock() - self._waited >= WAITING_PERIOD:
            self._waited = self._clock()
            self.publish(waiting(self.now()))

    def _next_due(self) -> float:
        dues = [timer[0] for timer in self._timers]
        dues += [queue[0][0] for queue in (self._held, self._incoming) if queue]
        return min(dues, default=math.inf)

    def spin(self, until: Optional[float] = None,
             stop: Callable[[], bool] = lambda: False) -> None:
        """Run until :meth:`request_stop`, ``stop()``, or the node's clock reaches ``until``."""
        end = math.inf if until is None else until
        while not self._stop and not stop() and self.now() < end:
            self.spin_once(end - self.now())

    def close(self) -> None:
        """Drop the readers, writers and topics (the participant stays)."""
        for _, _, condition, _, _ in self._readers:
            self._waitset.detach(condition)
        self._readers.clear()
        self._writers.clear()
        self._topics.clear()
