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

from typing import Dict, List, Sequence, Tuple

from wpfcbf_ros.nodes.messages import ControllerStatus, FleetEvents, FleetStatus

__all__ = ['events_to_pairs', 'fleet_status_to_pairs', 'status_from_pairs', 'status_to_pairs']

Pairs = List[Tuple[str, str]]
_FLOATS = ('upsilon', 'lie_norm', 'slack', 'solve_time', 'phi_term')


def status_to_pairs(status: ControllerStatus) -> Pairs:
    """Return a controller status as (key, value) strings."""
    return [('robot', status.robot), ('stage', status.stage), ('qp_status', status.qp_status),
            *((k, repr(float(getattr(status, k)))) for k in _FLOATS),
            ('reason', status.reason), ('deadlock', status.deadlock)]


def status_from_pairs(pairs: Sequence[Tuple[str, str]], stamp: float) -> ControllerStatus:
    """
    Read a controller status back from its pairs.

    Raises
    ------
    ValueError
        A key is missing or a number does not parse; the message names it.

    """
    values: Dict[str, str] = dict(pairs)
    try:
        numbers = {k: float(values[k]) for k in _FLOATS}
        return ControllerStatus(stamp, values['robot'], values['stage'], numbers['upsilon'],
                                numbers['lie_norm'], values['qp_status'], numbers['slack'],
                                numbers['solve_time'], numbers['phi_term'],
                                values.get('reason', ''), values.get('deadlock', 'none'))
    except KeyError as exc:
        raise ValueError(f'controller status without key {exc.args[0]!r}') from exc


def events_to_pairs(events: FleetEvents) -> Pairs:
    """Return the simulator's rule violations as (key, value) strings."""
    return [('collisions', ' '.join(f'{a}-{b}' for a, b in events.collisions)),
            ('wall_violations', ' '.join(events.wall_violations)),
            ('timed_out', ' '.join(events.timed_out)),
            ('min_pair_distance', repr(float(events.min_pair_distance)))]


def fleet_status_to_pairs(status: FleetStatus) -> Pairs:
    """Return every robot's stage, and whether all converged, as (key, value) strings."""
    return [*status.stages, ('all_converged', str(status.all_converged).lower()),
            ('stalled', ' '.join(status.stalled))]
