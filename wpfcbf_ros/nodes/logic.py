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
What a node logic is: the declarations every transport wires, and what the three nodes share.

A node logic (:mod:`~wpfcbf_ros.nodes.controller`, :mod:`~wpfcbf_ros.nodes.simulator`,
:mod:`~wpfcbf_ros.nodes.supervisor`) declares ``subscriptions()`` (topic -> handler),
``publications()`` (the topics it publishes on) and ``timers()`` ((period, handler) pairs).
Every handler takes ``(message, now)`` or ``(now)`` and returns the publications it makes, as
``(topic, message)`` pairs. A transport (the in-process bus, the rclpy shell, Cyclone DDS) only
routes them, with the message types, QoS and codecs of the topic table
(:mod:`~wpfcbf_ros.nodes.topics`). Time is the node's clock in seconds.

A node logic may also declare ``services()`` (service name -> :class:`Service`): a handler
``(request, now)`` returns the response and the publications the call makes. The request and
the response are dataclasses with the fields of the ROS service's (``SetBoolRequest(data)``,
``SetBoolResponse(success, message)``), so a transport copies them field by field. The rclpy
shell and the in-process bus serve them; the Cyclone DDS transport does not.
"""

import abc
from collections import Counter
from dataclasses import dataclass
import math
from typing import Any, Callable, Dict, List, Mapping, Optional, Tuple

from wpfcbf_ros.nodes.diagnostics import new_rejections
from wpfcbf_ros.nodes.messages import Odometry

__all__ = ['QUATERNION_TOLERANCE', 'SET_BOOL', 'Handler', 'NodeLogic', 'Publication', 'Service',
           'ServiceHandler', 'SetResult', 'odometry_problem', 'undecodable']

Publication = Tuple[str, Any]
Handler = Callable[..., List[Publication]]
#: A service handler: ``(request, now)`` -> ``(response, publications)``.
ServiceHandler = Callable[[Any, float], Tuple[Any, List[Publication]]]
#: A quaternion whose squared length is farther than this from 1 is not a rotation.
QUATERNION_TOLERANCE = 1e-2
#: The ROS 2 type of an on/off switch.
SET_BOOL = 'std_srvs/srv/SetBool'


@dataclass(frozen=True)
class Service:
    """A service of a node logic: its ROS 2 type, its request's dataclass, its handler."""

    ros_type: str
    request: type
    handler: ServiceHandler


def odometry_problem(msg: Odometry) -> Optional[str]:
    """
    Return what makes an odometry message unusable by any node that takes it, or None.

    A non-finite stamp or pose, or a pose read from a zero or non-unit quaternion. What else a
    controller rejects (a stamp in the future, out of order) depends on the controller.
    """
    norm = msg.quaternion_norm
    # one sum is finite exactly when its terms are, but for sums beyond the float range
    if not math.isfinite(msg.stamp + msg.x + msg.y + msg.phi + norm) and \
            not all(math.isfinite(v) for v in (msg.stamp, msg.x, msg.y, msg.phi, norm)):
        return 'non-finite odometry'
    if norm == 0.0:
        return 'zero quaternion'
    if abs(norm * norm - 1.0) > QUATERNION_TOLERANCE:
        return 'non-unit quaternion'
    return None


def _ignore(text: str) -> None:
    """Drop a log line (no transport attached)."""


def _milestone(count: int) -> bool:
    """Return whether ``count`` is 1, 10, 100, ...: the occurrences worth a log line."""
    return str(count).rstrip('0') == '1'


@dataclass(frozen=True)
class SetResult:
    """Outcome of a parameter change, as rcl_interfaces/SetParametersResult reports it."""

    successful: bool
    reason: str = ''


class NodeLogic(abc.ABC):
    """
    What the node logics share: their declarations, where they log, what they reject.

    ``log`` takes what the node rejects (a transport sets its warning logger there), ``info``
    what it does (its info logger); both drop their lines until a transport sets them.
    """

    #: The node, as messages name it.
    kind = 'node'

    def __init__(self) -> None:
        self._params: Dict[str, Any] = {}
        self.log: Callable[[str], None] = _ignore
        self.info: Callable[[str], None] = _ignore
        #: Inputs rejected so far, by reason.
        self.rejected: Counter = Counter()
        #: What the last diagnostics report had counted of :attr:`rejected`.
        self.reported: Counter = Counter()

    @property
    def params(self) -> Dict[str, Any]:
        """Return the node's parameters, validated."""
        return self._params

    @abc.abstractmethod
    def subscriptions(self) -> Dict[str, Handler]:
        """Return the topics this node takes, each with its handler ``(message, now)``."""

    @abc.abstractmethod
    def publications(self) -> List[str]:
        """Return the topics this node publishes on."""

    @abc.abstractmethod
    def timers(self) -> List[Tuple[float, Handler]]:
        """Return the node's timers: (period in s, handler ``(now)``)."""

    def services(self) -> Dict[str, Service]:
        """Return the services this node offers, by name (none, unless it says so)."""
        return {}

    def start(self) -> List[Publication]:
        """Return what the node publishes once it is wired (nothing, unless it says so)."""
        return []

    @property
    def finished(self) -> bool:
        """Return whether the node has done its work and its process may end."""
        return False

    def reject(self, reason: str) -> None:
        """Count a rejected input; log its 1st, 10th, 100th, ... occurrence."""
        self.rejected[reason] += 1
        n = self.rejected[reason]
        if _milestone(n):
            self.log(f'rejected input: {reason} ({n} so far)')

    def new_rejections(self) -> Dict[str, int]:
        """Return the inputs rejected since the last diagnostics report, by reason."""
        return new_rejections(self.rejected, self.reported)

    def set_parameters(self, values: Mapping[str, Any], strict: bool = False) -> SetResult:
        """Refuse every change: the node's parameters are fixed at start."""
        return SetResult(False, f'{self.kind} parameters are fixed at start; restart the node')


def undecodable(logic: Any, counter: Counter, topic: str, error: Exception,
                log: Callable[[str], None]) -> None:
    """
    Count, by topic, a message that did not decode; log its 1st, 10th, 100th, ... occurrence.

    What every transport does with it: the message is dropped, and a node logic counts it among
    the inputs it rejected (a controller's status reports them).
    """
    counter[topic] += 1
    n = counter[topic]
    if _milestone(n):
        log(f'ignored a message on {topic} ({n} so far): {error}')
    if isinstance(logic, NodeLogic):
        logic.rejected[f'undecodable message on {topic}'] += 1
