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
Faults injected into what a node publishes or receives: data that comes late or not at all.

A rule is ``drop:TOPIC:START:END`` (nothing on TOPIC from START to END s of the node's clock) or
``delay:TOPIC:START:END:SECONDS`` (what is published then is sent SECONDS later). These act on
what the node publishes, so every subscriber misses it. Prefixed with ``in:`` (``in:drop:...``,
``in:delay:...``) a rule acts on what the node receives on TOPIC instead: only this node misses
it or gets it late, as when one reader loses a link; ``out:`` is the default, spelt out. The
node's clock starts when the node does, or is simulated time under ``use_sim_time``.
"""

from dataclasses import dataclass
from typing import Iterable, Sequence, Tuple

__all__ = ['SIDES', 'FaultPlan', 'FaultRule', 'parse_fault']

#: Where a rule acts: ``out`` on the node's publications, ``in`` on what it receives.
SIDES = ('out', 'in')
_FORMS = ('drop:TOPIC:START:END or delay:TOPIC:START:END:SECONDS, optionally after in: or '
          'out:')


@dataclass(frozen=True)
class FaultRule:
    """One injected fault on one topic, on one side of the node, over one time window."""

    kind: str
    topic: str
    start: float
    end: float
    delay: float = 0.0
    side: str = 'out'

    def applies(self, topic: str, now: float, side: str = 'out') -> bool:
        """Return whether a message on ``topic`` at ``now``, on ``side``, is affected."""
        return side == self.side and topic == self.topic and self.start <= now < self.end


def parse_fault(text: str) -> FaultRule:
    """
    Parse ``[in:|out:]drop:TOPIC:START:END`` or ``[in:|out:]delay:TOPIC:START:END:SECONDS``.

    Raises
    ------
    ValueError
        Naming the rule and what is wrong with it.

    """
    parts = text.split(':')
    side = parts.pop(0) if parts and parts[0] in SIDES else 'out'
    expected = {'drop': 4, 'delay': 5}
    if not parts or parts[0] not in expected:
        raise ValueError(f'fault {text!r}: expected {_FORMS}')
    if len(parts) != expected[parts[0]]:
        raise ValueError(f'fault {text!r}: {parts[0]} takes {expected[parts[0]] - 1} fields '
                         f'after the kind, got {len(parts) - 1}')
    if not parts[1].startswith('/'):
        raise ValueError(f'fault {text!r}: the topic must be absolute, as /robot_1/odom')
    try:
        numbers = [float(v) for v in parts[2:]]
    except ValueError:
        raise ValueError(f'fault {text!r}: START, END and SECONDS must be numbers') from None
    if not numbers[0] < numbers[1] or (len(numbers) == 3 and numbers[2] <= 0.0):
        raise ValueError(f'fault {text!r}: expected START < END and SECONDS > 0')
    delay = numbers[2] if len(numbers) == 3 else 0.0
    return FaultRule(parts[0], parts[1], numbers[0], numbers[1], delay, side)


@dataclass(frozen=True)
class FaultPlan:
    """The faults of one node; the first rule that applies decides."""

    rules: Tuple[FaultRule, ...] = ()

    @classmethod
    def parse(cls, texts: Sequence[str]) -> 'FaultPlan':
        """Return the plan of ``--inject`` arguments."""
        return cls(tuple(parse_fault(t) for t in texts))

    def check(self, subscribed: Iterable[str], published: Iterable[str]) -> None:
        """
        Check that every rule names a topic the node has on that side.

        Raises
        ------
        ValueError
            Naming the rule, its side and the node's topics there.

        """
        topics = {'in': sorted(subscribed), 'out': sorted(published)}
        for rule in self.rules:
            if rule.topic not in topics[rule.side]:
                what = 'receives' if rule.side == 'in' else 'publishes'
                raise ValueError(f'fault {rule.side}:{rule.kind}:{rule.topic}: this node '
                                 f'{what} no {rule.topic} (it {what} {topics[rule.side]})')

    def delay(self, topic: str, now: float, side: str = 'out') -> float:
        """Return how long to hold a message: 0 to pass it now, inf to drop it."""
        for rule in self.rules:
            if rule.applies(topic, now, side):
                return float('inf') if rule.kind == 'drop' else rule.delay
        return 0.0
