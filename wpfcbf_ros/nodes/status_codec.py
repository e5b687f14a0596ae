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
Status messages as key/value pairs, the body of a ``diagnostic_msgs/DiagnosticStatus``.

Standard messages only: ament_python packages cannot generate interfaces, and
``DiagnosticStatus`` is what ROS tools (``ros2 topic echo``, rqt) already show. Floats are
written with ``repr``, which round-trips exactly.
"""

from dataclasses import dataclass
from typing import Dict, List, Sequence, Tuple

from wpfcbf_ros.nodes.diagnostics import ERROR, OK, WARN
from wpfcbf_ros.nodes.messages import Admission, ControllerStatus, FleetEvents, FleetStatus

__all__ = [
    'ERROR',
    'OK',
    'WARN',
    'Diagnostic',
    'admission_diagnostic',
    'admission_from_pairs',
    'admission_to_pairs',
    'events_diagnostic',
    'events_from_pairs',
    'events_to_pairs',
    'fleet_status_diagnostic',
    'fleet_status_from_pairs',
    'fleet_status_to_pairs',
    'status_diagnostic',
    'status_from_pairs',
    'status_to_pairs',
]

Pairs = List[Tuple[str, str]]


@dataclass(frozen=True)
class Diagnostic:
    """The fields of a DiagnosticStatus, whichever transport carries it."""

    name: str
    message: str
    level: int
    pairs: Pairs


_FLOATS = ('upsilon', 'lie_norm', 'slack', 'solve_time', 'phi_term')


#: The safety filter's figures, written in mode ``filter`` only.
_FILTER_FLOATS = ('nominal_v', 'nominal_omega', 'nominal_age', 'correction_v',
                  'correction_omega', 'correction')


def status_to_pairs(status: ControllerStatus) -> Pairs:
    """
    Return a controller status as (key, value) strings.

    In mode ``filter`` also the nominal command, its age, the correction and the active rows
    (``active_rows``: ``family:count`` words).
    """
    pairs = [('robot', status.robot), ('stage', status.stage), ('qp_status', status.qp_status),
             *((k, repr(float(getattr(status, k)))) for k in _FLOATS),
             ('reason', status.reason), ('deadlock', status.deadlock),
             ('rejected_inputs', str(status.rejected_inputs)),
             ('stale_neighbours', ' '.join(status.stale_neighbours)),
             ('mode', status.mode), ('enabled', str(status.enabled).lower())]
    if status.mode == 'filter':
        pairs += [*((k, repr(float(getattr(status, k)))) for k in _FILTER_FLOATS),
                  ('active_rows', ' '.join(f'{kind}:{n}' for kind, n in status.active_rows))]
    return pairs


def status_from_pairs(pairs: Sequence[Tuple[str, str]], stamp: float) -> ControllerStatus:
    """
    Read a controller status back from its pairs.

    Raises
    ------
    ValueError
        A key is missing or a number does not parse; the message names it. A status without
        ``rejected_inputs`` (an older controller) reads as 0, one without ``mode`` as
        ``fcbf``, enabled, and one without the filter's figures as zeros.

    """
    values: Dict[str, str] = dict(pairs)
    try:
        numbers = {k: float(values[k]) for k in _FLOATS}
        figures = {k: float(values.get(k, '0.0')) for k in _FILTER_FLOATS}
        active = tuple((kind, int(n)) for kind, _, n in
                       (word.partition(':') for word in values.get('active_rows', '').split()))
        enabled = values.get('enabled', 'true')
        if enabled not in ('true', 'false'):
            raise ValueError(f'controller status: expected enabled true or false, got '
                             f'{enabled!r}')
        return ControllerStatus(stamp, values['robot'], values['stage'], numbers['upsilon'],
                                numbers['lie_norm'], values['qp_status'], numbers['slack'],
                                numbers['solve_time'], numbers['phi_term'],
                                values.get('reason', ''), values.get('deadlock', 'none'),
                                int(values.get('rejected_inputs', '0')),
                                tuple(values.get('stale_neighbours', '').split()),
                                values.get('mode', 'fcbf'), enabled == 'true',
                                active_rows=active, **figures)
    except KeyError as exc:
        raise ValueError(f'controller status without key {exc.args[0]!r}') from exc


def events_to_pairs(events: FleetEvents) -> Pairs:
    """Return the simulator's rule violations as (key, value) strings."""
    return [('collisions', ' '.join(f'{a}-{b}' for a, b in events.collisions)),
            ('wall_violations', ' '.join(events.wall_violations)),
            ('timed_out', ' '.join(events.timed_out)),
            ('min_pair_distance', repr(float(events.min_pair_distance))),
            ('reset', ' '.join(events.reset))]


def events_from_pairs(pairs: Sequence[Tuple[str, str]], stamp: float) -> FleetEvents:
    """
    Read the simulator's rule violations back from their pairs.

    Raises
    ------
    ValueError
        A key is missing or a value does not parse; the message names it. Events without
        ``reset`` (an older simulator) reset no robot.

    """
    values: Dict[str, str] = dict(pairs)
    try:
        split = [pair.split('-', 1) for pair in values['collisions'].split()]
        if any(len(pair) != 2 for pair in split):
            raise ValueError(f'collisions {values["collisions"]!r}: expected a-b pairs')
        collisions = tuple((a, b) for a, b in split)
        return FleetEvents(stamp, collisions, tuple(values['wall_violations'].split()),
                           tuple(values['timed_out'].split()),
                           float(values['min_pair_distance']),
                           tuple(values.get('reset', '').split()))
    except KeyError as exc:
        raise ValueError(f'fleet events without key {exc.args[0]!r}') from exc


_FLEET_KEYS = ('all_converged', 'stalled', 'stale_neighbours')


def fleet_status_to_pairs(status: FleetStatus) -> Pairs:
    """
    Return every robot's stage, whether all converged, and who is stalled or stale.

    ``stale_neighbours`` lists ``robot:neighbour`` pairs (``:`` is in no ROS name).
    """
    return [*status.stages, ('all_converged', str(status.all_converged).lower()),
            ('stalled', ' '.join(status.stalled)),
            ('stale_neighbours', ' '.join(f'{r}:{n}' for r, n in status.stale_neighbours))]


def fleet_status_from_pairs(pairs: Sequence[Tuple[str, str]], stamp: float) -> FleetStatus:
    """
    Read the supervisor's fleet status back from its pairs.

    Raises
    ------
    ValueError
        ``all_converged`` is missing or not ``true``/``false``, or a stale pair is not
        ``robot:neighbour``.

    """
    values: Dict[str, str] = dict(pairs)
    flag = values.get('all_converged')
    if flag not in ('true', 'false'):
        raise ValueError(f'fleet status: expected all_converged true or false, got {flag!r}')
    split = [pair.split(':') for pair in values.get('stale_neighbours', '').split()]
    if any(len(pair) != 2 for pair in split):
        raise ValueError(f'fleet status: stale_neighbours {values["stale_neighbours"]!r}: '
                         f'expected robot:neighbour pairs')
    stale = tuple((robot, neighbour) for robot, neighbour in split)
    stages = tuple((k, v) for k, v in pairs if k not in _FLEET_KEYS)
    return FleetStatus(stamp, stages, flag == 'true', tuple(values.get('stalled', '').split()),
                       stale)


def admission_to_pairs(admission: Admission) -> Pairs:
    """Return the supervisor's word to one robot as (key, value) strings."""
    return [('robot', admission.robot), ('admitted', str(admission.admitted).lower()),
            ('gate_x', repr(float(admission.gate_x))), ('gate_y', repr(float(admission.gate_y))),
            ('sense', repr(float(admission.sense)))]


def admission_from_pairs(pairs: Sequence[Tuple[str, str]], stamp: float) -> Admission:
    """
    Read an admission back from its pairs.

    Raises
    ------
    ValueError
        A key is missing, ``admitted`` is not ``true``/``false``, or a number does not parse.

    """
    values: Dict[str, str] = dict(pairs)
    try:
        flag = values['admitted']
        if flag not in ('true', 'false'):
            raise ValueError(f'admission: expected admitted true or false, got {flag!r}')
        return Admission(stamp, values['robot'], flag == 'true', float(values['gate_x']),
                         float(values['gate_y']), float(values['sense']))
    except KeyError as exc:
        raise ValueError(f'admission without key {exc.args[0]!r}') from exc


def admission_diagnostic(admission: Admission) -> Diagnostic:
    """Return an admission as a diagnostic (OK; its message says admitted or held)."""
    return Diagnostic(f'wpfcbf/{admission.robot}/admission',
                      'admitted' if admission.admitted else 'held', OK,
                      admission_to_pairs(admission))


def status_diagnostic(status: ControllerStatus) -> Diagnostic:
    """Return a controller status as a diagnostic: OK when optimal, ERROR when stopped."""
    level = OK if status.qp_status == 'optimal' else ERROR if status.qp_status == 'stopped' \
        else WARN
    return Diagnostic(f'wpfcbf/{status.robot}', status.qp_status, level, status_to_pairs(status))


def events_diagnostic(events: FleetEvents) -> Diagnostic:
    """Return the simulator's rule violations: ERROR for a collision or a wall, else WARN."""
    bad = bool(events.collisions or events.wall_violations)
    text = (f'collisions: {list(events.collisions)}, wall violations: '
            f'{list(events.wall_violations)}, timed out: {list(events.timed_out)}')
    if events.reset:
        text += f', reset: {list(events.reset)}'
    return Diagnostic('wpfcbf/unicycle_sim', text, ERROR if bad else WARN,
                      events_to_pairs(events))


def fleet_status_diagnostic(status: FleetStatus) -> Diagnostic:
    """Return the supervisor's fleet status: OK once every robot converged."""
    if status.all_converged:
        return Diagnostic('wpfcbf/supervisor', 'all converged', OK, fleet_status_to_pairs(status))
    return Diagnostic('wpfcbf/supervisor', 'converging', WARN, fleet_status_to_pairs(status))
