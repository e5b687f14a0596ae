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
Faults injected into a node's publications, to test the fleet when data comes late or not at all.

A rule is ``drop:TOPIC:START:END`` (nothing on TOPIC from START to END s of the node's clock) or
``delay:TOPIC:START:END:SECONDS`` (what is published then is sent SECONDS later). The node's
clock starts when the node does.
"""

from dataclasses import dataclass
from typing import Sequence, Tuple

__all__ = ['FaultPlan', 'FaultRule', 'parse_fault']


@dataclass(frozen=True)
class FaultRule:
    """One injected fault on one topic over one time window."""

    kind: str
    topic: str
    start: float
    end: float
    delay: float = 0.0

    def applies(self, topic: str, now: float) -> bool:
        """Return whether a publication on ``topic`` at ``now`` is affected."""
        return topic == self.topic and self.start <= now < self.end


def parse_fault(text: str) -> FaultRule:
    """
    Parse ``drop:TOPIC:START:END`` or ``delay:TOPIC:START:END:SECONDS``.

    Raises
    ------
    ValueError
        Naming the rule and what is wrong with it.

    """
    parts = text.split(':')
    expected = {'drop': 4, 'delay': 5}
    if not parts or parts[0] not in expected:
        raise ValueError(f'fault {text!r}: expected drop:TOPIC:START:END or '
                         f'delay:TOPIC:START:END:SECONDS')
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
    return FaultRule(parts[0], parts[1], *numbers)


@dataclass(frozen=True)
class FaultPlan:
    """The faults of one node; the first rule that applies decides."""

    rules: Tuple[FaultRule, ...] = ()

    @classmethod
    def parse(cls, texts: Sequence[str]) -> 'FaultPlan':
        """Return the plan of ``--inject`` arguments."""
        return cls(tuple(parse_fault(t) for t in texts))

    def delay(self, topic: str, now: float) -> float:
        """Return how long to hold a publication: 0 to send it now, inf to drop it."""
        for rule in self.rules:
            if rule.applies(topic, now):
                return float('inf') if rule.kind == 'drop' else rule.delay
        return 0.0
