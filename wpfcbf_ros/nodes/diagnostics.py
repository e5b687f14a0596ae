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
What the nodes report on ``/diagnostics``, without ROS: levels, statuses and their rules.

A node logic with a ``diagnostics(now)`` method returns :class:`DiagnosticRecord` s, the fields
of a ``diagnostic_msgs/DiagnosticStatus``; every transport that wires it publishes them together
as one ``diagnostic_msgs/DiagnosticArray`` (:class:`DiagnosticReport`) every
:data:`DIAGNOSTICS_PERIOD` seconds. A status is named ``<node fqn>: <what>``, as
diagnostic_aggregator's analyzers and rqt_robot_monitor group them, and its ``hardware_id`` is
the robot it is about (empty for the fleet).

The rules that set each level are functions of plain figures here (:func:`controller_record`,
:func:`simulator_record`, :func:`supervisor_record`); the logics gather the figures. The tables
:data:`KEYS` and :data:`RULES` describe them for the reference (:func:`markdown_reference`).
"""

from collections import Counter
from dataclasses import dataclass
import math
from typing import Dict, List, Mapping, Optional, Sequence, Tuple

__all__ = [
    'DIAGNOSTICS_PERIOD',
    'ERROR',
    'KEYS',
    'LEVEL_NAMES',
    'OK',
    'RULES',
    'STALE',
    'WARN',
    'ControllerStep',
    'DiagnosticRecord',
    'DiagnosticReport',
    'Findings',
    'controller_record',
    'markdown_reference',
    'new_rejections',
    'simulator_record',
    'status_name',
    'supervisor_record',
]

#: diagnostic_msgs/DiagnosticStatus levels.
OK, WARN, ERROR, STALE = 0, 1, 2, 3
#: Each level as diagnostic tools name it.
LEVEL_NAMES = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR', STALE: 'STALE'}
#: How often a node publishes its diagnostics (s, on the steady clock).
DIAGNOSTICS_PERIOD = 1.0

Pairs = Tuple[Tuple[str, str], ...]


@dataclass(frozen=True)
class DiagnosticRecord:
    """One status of a node: the fields of a diagnostic_msgs/DiagnosticStatus."""

    level: int
    name: str
    message: str
    hardware_id: str = ''
    values: Pairs = ()

    @property
    def level_name(self) -> str:
        """Return the level as diagnostic tools name it (``OK``, ``WARN``, ...)."""
        return LEVEL_NAMES[self.level]


@dataclass(frozen=True)
class DiagnosticReport:
    """What a node publishes on ``/diagnostics`` at ``stamp`` (its clock, s): its statuses."""

    stamp: float
    statuses: Tuple[DiagnosticRecord, ...]


def status_name(fqn: str, what: str) -> str:
    """Return a status's name: ``<node fqn>: <what>`` (``/robot_1/controller: control``)."""
    return f'{fqn}: {what}'


class Findings:
    """The problems found for one status: the worst level, and a message that lists them."""

    def __init__(self) -> None:
        self.level = OK
        self.problems: List[str] = []

    def add(self, level: int, text: str) -> None:
        """Note a problem at ``level``; the status takes the worst level noted."""
        self.level = max(self.level, level)
        self.problems.append(text)

    def rejections(self, fresh: Mapping[str, int], total: int) -> List[Tuple[str, str]]:
        """
        Note the inputs rejected since the last report (WARN); return their key-values.

        ``fresh``: by reason, since the last report; ``total``: every input rejected so far.
        """
        if fresh:
            self.add(WARN, _rejections_text(fresh))
        return [('rejected_since_last_report', str(sum(fresh.values()))),
                ('rejected_inputs', str(total))]

    def record(self, name: str, ok_message: str, hardware_id: str,
               values: Sequence[Tuple[str, str]]) -> DiagnosticRecord:
        """Return the status: the problems, worst first, or ``ok_message`` when none."""
        message = '; '.join(self.problems) if self.problems else ok_message
        return DiagnosticRecord(self.level, name, message, hardware_id, tuple(values))


def new_rejections(rejected: Mapping[str, int], reported: Counter) -> Dict[str, int]:
    """
    Return the inputs rejected since the last report, by reason; mark them reported.

    ``rejected`` counts every rejection so far (a node logic's ``rejected``), ``reported`` what
    the previous report had seen; it is updated in place.
    """
    fresh = {reason: n - reported[reason] for reason, n in rejected.items()
             if n > reported[reason]}
    reported.update(fresh)
    return fresh


def _rejections_text(fresh: Mapping[str, int]) -> str:
    total = sum(fresh.values())
    worst = max(fresh, key=lambda reason: fresh[reason])
    more = f' and {len(fresh) - 1} other reasons' if len(fresh) > 1 else ''
    return f'{total} inputs rejected since the last report ({worst}: {fresh[worst]}{more})'


def _seconds(value: Optional[float]) -> str:
    return 'none' if value is None or not math.isfinite(value) else f'{value:.3f}'


@dataclass(frozen=True)
class ControllerStep:
    """The QP status, stage, stall state and stop reason of a controller's last step."""

    qp_status: str
    stage: str
    deadlock: str
    reason: str


def controller_record(fqn: str, robot: str, *, odometry_age: Optional[float],
                      odom_timeout: float, step: Optional[ControllerStep],
                      neighbours: Sequence[str], heard: Sequence[str],
                      stale: Sequence[str], fresh_rejections: Mapping[str, int],
                      rejected_total: int, held: str = '',
                      disabled: bool = False) -> DiagnosticRecord:
    """
    Return a controller's status (``<fqn>: control``, hardware id the robot).

    ERROR when its own odometry is missing or older than ``odom_timeout`` (``odometry_age``:
    seconds since the last, None before any), or when its last step stopped the robot (no rung
    of the QP ladder was feasible, or another stop reason); WARN when that step relaxed a rung
    (``fcbf_relaxed``, ``safety_relaxed``), when a neighbour's pose is stale (``stale``), or when
    inputs were rejected since the last report; OK otherwise. A robot held at a zero command on
    purpose (``held``: why) is not an error: disabled (``~/enable``, ``disabled``) it is OK and
    says so, waiting for a fresh nominal command (safety-filter mode) it is WARN.
    """
    found = Findings()
    if odometry_age is None:
        found.add(ERROR, 'no odometry of its own yet')
    elif odometry_age > odom_timeout:
        found.add(ERROR, f'own odometry stale ({odometry_age:.3f} s > odom_timeout '
                         f'{odom_timeout:g} s)')
    if held:
        found.add(OK if disabled else WARN, held)
    elif step is not None and step.qp_status == 'stopped' and odometry_age is not None and \
            odometry_age <= odom_timeout:
        found.add(ERROR, f'stopped: {step.reason or "no rung of the QP ladder is feasible"}')
    elif step is not None and step.qp_status in ('fcbf_relaxed', 'safety_relaxed'):
        found.add(WARN, f'QP relaxed: {step.qp_status}')
    if stale:
        found.add(WARN, f'stale neighbours: {" ".join(stale)}')
    rejected = found.rejections(fresh_rejections, rejected_total)
    missing = [n for n in neighbours if n not in heard]
    values = [
        ('robot', robot),
        ('qp_status', step.qp_status if step else 'none'),
        ('stage', step.stage if step else 'none'),
        ('deadlock', step.deadlock if step else 'none'),
        ('reason', step.reason if step else ''),
        ('odometry_age', _seconds(odometry_age)),
        ('odom_timeout', f'{odom_timeout:g}'),
        ('neighbours_heard', f'{len(heard)}/{len(neighbours)}'),
        ('neighbours_not_heard', ' '.join(missing)),
        ('stale_neighbours', ' '.join(stale)),
        *rejected,
    ]
    ok = f'{step.qp_status}, stage {step.stage}' if step else 'running'
    return found.record(status_name(fqn, 'control'), ok, robot, values)


def simulator_record(fqn: str, *, sim_time: float, clock_advanced: bool,
                     robots: Sequence[str], commanded: Sequence[str],
                     timed_out: Sequence[str], collisions: int, wall_violations: int,
                     min_pair_distance: float, fresh_rejections: Mapping[str, int],
                     rejected_total: int) -> DiagnosticRecord:
    """
    Return the simulator's status (``<fqn>: simulation``).

    ERROR when the last step found a collision or a wall violation; WARN when simulated time has
    not advanced since the last report, when a robot's command timed out (or none has come yet)
    or when inputs were rejected since the last report; OK otherwise.
    """
    found = Findings()
    if collisions or wall_violations:
        found.add(ERROR, f'last step: {collisions} collisions, {wall_violations} wall '
                         f'violations')
    if not clock_advanced:
        found.add(WARN, f'simulated time has not advanced since the last report '
                        f'({sim_time:.3f} s)')
    silent = [r for r in robots if r not in commanded]
    if silent:
        found.add(WARN, f'no command yet for {len(silent)} of {len(robots)} robots')
    if timed_out:
        found.add(WARN, f'commands timed out: {" ".join(timed_out)}')
    rejected = found.rejections(fresh_rejections, rejected_total)
    values = [
        ('sim_time', f'{sim_time:.3f}'),
        ('clock_running', str(clock_advanced).lower()),
        ('robots', str(len(robots))),
        ('robots_commanded', f'{len(commanded)}/{len(robots)}'),
        ('timed_out', ' '.join(timed_out)),
        ('min_pair_distance', f'{min_pair_distance:.4f}'),
        *rejected,
    ]
    return found.record(status_name(fqn, 'simulation'), f'running, t = {sim_time:.1f} s', '',
                        values)


def supervisor_record(fqn: str, *, robots: Sequence[str], heard: Sequence[str],
                      stages: Sequence[Tuple[str, str]], all_converged: bool,
                      stalled: Sequence[str], admission: Optional[Tuple[int, bool]],
                      fresh_rejections: Mapping[str, int],
                      rejected_total: int) -> DiagnosticRecord:
    """
    Return the supervisor's status (``<fqn>: algorithm 1``).

    WARN while a robot has sent no status (``heard``: the robots that have), while robots are in
    a stall, or when inputs were rejected since the last report; OK otherwise. ``admission``:
    the robots admitted into G and whether the plan started (coordinated entry), else None.
    """
    found = Findings()
    silent = [r for r in robots if r not in heard]
    if silent:
        found.add(WARN, f'no status yet from {len(silent)} of {len(robots)} robots')
    if stalled:
        found.add(WARN, f'stalled: {" ".join(stalled)}')
    rejected = found.rejections(fresh_rejections, rejected_total)
    counts = Counter(stage for _, stage in stages)
    values = [
        ('robots', str(len(robots))),
        ('robots_heard', f'{len(heard)}/{len(robots)}'),
        ('not_heard', ' '.join(silent)),
        *((f'stage.{stage}', str(counts[stage])) for stage in sorted(counts)),
        ('all_converged', str(all_converged).lower()),
        ('stalled', ' '.join(stalled)),
    ]
    if admission is not None:
        admitted, started = admission
        values += [('admission_started', str(started).lower()),
                   ('admitted', f'{admitted}/{len(robots)}')]
    values += rejected
    ok = 'every robot converged' if all_converged else \
        f'{counts.get("converged", 0)} of {len(robots)} robots converged'
    return found.record(status_name(fqn, 'algorithm 1'), ok, '', values)


#: The key-values of each node's status, and what they say.
KEYS: Dict[str, Tuple[Tuple[str, str], ...]] = {
    'controller': (
        ('robot', 'the robot (also the hardware id)'),
        ('qp_status', 'the last step: `optimal`, `fcbf_relaxed`, `safety_relaxed`, `stopped`'),
        ('stage', "Algorithm 1's stage of the robot"),
        ('deadlock', 'the stall state: `none`, `stalled`, `detour`, `held`'),
        ('reason', 'why the robot is stopped, or what was ignored'),
        ('odometry_age', 'seconds since its own odometry (`none` before any)'),
        ('odom_timeout', 'the parameter the age is compared with (s)'),
        ('neighbours_heard', 'neighbours heard from, of those configured'),
        ('neighbours_not_heard', 'the neighbours not heard from yet'),
        ('stale_neighbours', 'neighbours whose pose is older than two control periods'),
        ('rejected_since_last_report', 'inputs rejected since the previous report'),
        ('rejected_inputs', 'inputs rejected since the start'),
    ),
    'unicycle_sim': (
        ('sim_time', 'simulated time reached (s)'),
        ('clock_running', 'whether simulated time advanced since the previous report'),
        ('robots', 'robots simulated'),
        ('robots_commanded', 'robots that have received a command'),
        ('timed_out', 'robots whose command timed out in the last step'),
        ('min_pair_distance', 'the smallest distance between two robots so far (m)'),
        ('rejected_since_last_report', 'inputs rejected since the previous report'),
        ('rejected_inputs', 'inputs rejected since the start'),
    ),
    'supervisor': (
        ('robots', 'robots supervised'),
        ('robots_heard', 'robots whose controller has sent a status'),
        ('not_heard', 'the robots not heard from yet'),
        ('stage.<stage>', 'how many robots are at each stage'),
        ('all_converged', 'whether every robot converged'),
        ('stalled', 'robots in a multi-robot stall'),
        ('admission_started, admitted', 'coordinated entry only: the plan, robots admitted'),
        ('rejected_since_last_report', 'inputs rejected since the previous report'),
        ('rejected_inputs', 'inputs rejected since the start'),
    ),
}

#: The level rules of each node's status, worst first.
RULES: Dict[str, Tuple[Tuple[int, str], ...]] = {
    'controller': (
        (ERROR, 'no odometry of its own yet, or older than `odom_timeout`'),
        (ERROR, 'the last step stopped the robot (no rung of the QP ladder feasible, a lost '
                'neighbour with `neighbour_timeout_action: stop`, waiting for `/clock`)'),
        (WARN, 'the last step relaxed the QP (`fcbf_relaxed`, `safety_relaxed`)'),
        (WARN, '`mode: filter`: no nominal command yet, or one older than '
               '`filter.nominal_timeout` (a zero command, not an error)'),
        (WARN, "a neighbour's pose is stale"),
        (OK, 'disabled through `~/enable` (a zero command on purpose); the message says so'),
        (WARN, 'inputs were rejected since the previous report'),
    ),
    'unicycle_sim': (
        (ERROR, 'the last step found a collision or a wall violation'),
        (WARN, 'simulated time did not advance since the previous report'),
        (WARN, 'a robot has received no command yet, or its command timed out'),
        (WARN, 'inputs were rejected since the previous report'),
    ),
    'supervisor': (
        (WARN, 'a robot has sent no status yet'),
        (WARN, 'robots are in a multi-robot stall'),
        (WARN, 'inputs were rejected since the previous report'),
    ),
}

#: Each node's status name, as :func:`markdown_reference` shows it.
_NAMES = {'controller': '/<robot>/controller: control',
          'unicycle_sim': '/unicycle_sim: simulation',
          'supervisor': '/supervisor: algorithm 1'}


def markdown_reference() -> str:
    """Return the reference of every node's status: its name, its level rules and its keys."""
    lines: List[str] = []
    for node, keys in KEYS.items():
        lines += [f'### `{_NAMES[node]}`', '', '| level | when |', '| --- | --- |']
        lines += [f'| {LEVEL_NAMES[level]} | {text} |' for level, text in RULES[node]]
        lines += ['| OK | otherwise |', '', '| key | value |', '| --- | --- |']
        lines += [f'| `{key}` | {text} |' for key, text in keys]
        lines.append('')
    return '\n'.join(lines).rstrip('\n')
