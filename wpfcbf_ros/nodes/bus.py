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
In-process transport: runs node logics together on a simulated clock, deterministically.

Publications are delivered at once, in publication order, to subscribers in registration order.
Timers fire at ``k * period`` (first at one period, as ROS timers do), earliest first, ties in
registration order. A node logic's services are called with :meth:`InProcessBus.call`.
"""

from collections import defaultdict, deque
import heapq
from typing import Any, Callable, Deque, Dict, List, Tuple

__all__ = ['InProcessBus']


class InProcessBus:
    """A deterministic discrete-event bus for node logics."""

    def __init__(self) -> None:
        self.time = 0.0
        self._subscribers: Dict[str, List[Callable]] = defaultdict(list)
        self._timers: List[Tuple[float, int, int, float, Callable]] = []
        self._order = 0
        self._services: Dict[str, Any] = {}

    def add(self, node: Any) -> None:
        """Register a node logic's subscriptions, timers and services."""
        for topic, handler in node.subscriptions().items():
            self.subscribe(topic, handler)
        for period, handler in node.timers():
            self.add_timer(period, handler)
        for name, service in getattr(node, 'services', dict)().items():
            if name in self._services:
                raise ValueError(f'service {name} is offered twice')
            self._services[name] = service

    def call(self, name: str, request: Any) -> Any:
        """Call service ``name`` now; deliver what the call publishes; return the response."""
        service = self._services.get(name)
        if service is None:
            raise ValueError(f'no service {name} on the bus')
        response, publications = service.handler(request, self.time)
        for topic, msg in publications:
            self.publish(topic, msg)
        return response

    def subscribe(self, topic: str, handler: Callable) -> None:
        """Call ``handler(message, now)`` for every message on ``topic``."""
        self._subscribers[topic].append(handler)

    def add_timer(self, period: float, handler: Callable) -> None:
        """Call ``handler(now)`` every ``period`` seconds of simulated time."""
        self._order += 1
        heapq.heappush(self._timers, (period, self._order, 1, period, handler))

    def publish(self, topic: str, message: Any) -> None:
        """Deliver a message, and then whatever its handlers publish, breadth first."""
        queue: Deque[Tuple[str, Any]] = deque([(topic, message)])
        while queue:
            t, msg = queue.popleft()
            for handler in self._subscribers.get(t, ()):
                queue.extend(handler(msg, self.time))

    def run_until(self, end: float, stop: Callable[[], bool] = lambda: False) -> float:
        """Fire timers in time order until ``end`` or until ``stop()``; return the time reached."""
        while self._timers and self._timers[0][0] <= end + 1e-12 and not stop():
            due, order, count, period, handler = heapq.heappop(self._timers)
            self.time = due
            for topic, msg in handler(due):
                self.publish(topic, msg)
            heapq.heappush(self._timers, ((count + 1) * period, order, count + 1, period,
                                          handler))
        return self.time
