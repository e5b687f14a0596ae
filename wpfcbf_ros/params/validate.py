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
Validation of parameter values against the tables of :mod:`wpfcbf_ros.params.schema`.

A parameter set is validated as a whole and either accepted or rejected with a
:class:`~wpfcbf_ros.errors.ParameterError` naming the parameter and the rule; the caller's
current values are never modified, so a running node keeps its last good parameters.
"""

import math
from typing import Any, Dict, Mapping, Optional

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.schema import ParamSpec

__all__ = ['check_value', 'defaults', 'validate_parameters']


def _type_name(value: Any) -> str:
    return type(value).__name__


def _check_number(spec: ParamSpec, value: Any, strict: bool) -> Any:
    if spec.type == 'integer':
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParameterError(spec.name, f'expected an integer, got {_type_name(value)} '
                                            f'{value!r}')
        value = int(value)
    else:
        ints_ok = not strict and isinstance(value, int)
        if isinstance(value, bool) or not (isinstance(value, float) or ints_ok):
            hint = ' (write it with a decimal point, e.g. 1.0)' if isinstance(value, int) else ''
            raise ParameterError(spec.name, f'expected a double, got {_type_name(value)} '
                                            f'{value!r}{hint}')
        value = float(value)
        if not math.isfinite(value):
            raise ParameterError(spec.name, f'expected a finite number, got {value!r}')
    lo, hi = spec.minimum, spec.maximum
    below = lo is not None and (value <= lo if spec.exclusive_minimum else value < lo)
    above = hi is not None and (value >= hi if spec.exclusive_maximum else value > hi)
    if below or above or (spec.nonzero and value == 0) or (spec.even and value % 2):
        raise ParameterError(spec.name, f'expected {spec.rule()}, got {value!r}')
    return value


def check_value(spec: ParamSpec, value: Any, strict: bool = False) -> Any:
    """
    Return ``value`` normalised to the spec's type, or raise ParameterError.

    With ``strict`` an integer is rejected for a double, as ROS 2 rejects a YAML ``1`` for a
    parameter declared as double; otherwise it is converted.
    """
    if spec.type == 'bool':
        if not isinstance(value, bool):
            raise ParameterError(spec.name, f'expected a bool, got {_type_name(value)} '
                                            f'{value!r}')
        return value
    if spec.type == 'string':
        if not isinstance(value, str):
            raise ParameterError(spec.name, f'expected a string, got {_type_name(value)} '
                                            f'{value!r}')
        if spec.choices and value not in spec.choices:
            raise ParameterError(spec.name, f'expected {spec.rule()}, got {value!r}')
        return value
    if spec.type in ('integer', 'double'):
        return _check_number(spec, value, strict)
    if not isinstance(value, (list, tuple)):
        raise ParameterError(spec.name, f'expected a list ({spec.type}), got '
                                        f'{_type_name(value)} {value!r}')
    if spec.type == 'string_array':
        for item in value:
            if not isinstance(item, str):
                raise ParameterError(spec.name, f'expected a list of strings, got item '
                                                f'{item!r}')
        items = tuple(value)
    else:
        element = ParamSpec(spec.name, 'double', 0.0, '')
        items = tuple(_check_number(element, item, strict) for item in value)
    if spec.length is not None and len(items) != spec.length:
        raise ParameterError(spec.name, f'expected {spec.length} values, got {len(items)}')
    return items


def defaults(schema: Mapping[str, ParamSpec]) -> Dict[str, Any]:
    """Return the default value of every parameter of a table."""
    return {name: spec.default for name, spec in schema.items()}


def _check_consistency(values: Mapping[str, Any]) -> None:
    """Rules that involve several parameters (each applies when its parameters are present)."""
    bounds = values.get('arena.bounds')
    if bounds is not None and not (bounds[0] < bounds[1] and bounds[2] < bounds[3]):
        raise ParameterError('arena.bounds', f'expected xmin < xmax and ymin < ymax, got '
                                             f'{list(bounds)}')
    if 'safety.neighbour_radius' in values and \
            values['safety.neighbour_radius'] <= values['safety.distance']:
        raise ParameterError('safety.neighbour_radius',
                             f'expected > safety.distance = {values["safety.distance"]!r}, got '
                             f'{values["safety.neighbour_radius"]!r}')
    robots = values.get('robots')
    if robots is not None:
        if len(set(robots)) != len(robots) or not all(robots):
            raise ParameterError('robots', f'expected distinct non-empty names, got '
                                           f'{list(robots)}')
        poses = values.get('initial_poses')
        if poses is not None and len(poses) != 3 * len(robots):
            raise ParameterError('initial_poses', f'expected 3 values (x, y, phi) per robot, '
                                                  f'{3 * len(robots)} for {len(robots)} '
                                                  f'robots, got {len(poses)}')
    name = values.get('robot_name')
    if name and name in values.get('neighbours', ()):
        raise ParameterError('neighbours', f'expected other robots, got its own name {name!r}')
    if 'eps2' in values and not values['eps2'] < abs(values['barrier.kappa']):
        raise ParameterError('eps2', f'expected < |barrier.kappa| = '
                                     f'{abs(values["barrier.kappa"])!r}, got {values["eps2"]!r}')


def validate_parameters(schema: Mapping[str, ParamSpec], updates: Mapping[str, Any],
                        current: Optional[Mapping[str, Any]] = None,
                        strict: bool = False) -> Dict[str, Any]:
    """
    Apply ``updates`` to ``current`` (the defaults when omitted) and validate the result.

    Parameters
    ----------
    schema : mapping
        A node's parameter table.
    updates : mapping
        New values by parameter name; an unknown name is an error.
    current : mapping, optional
        The node's current, valid values; not modified.
    strict : bool
        Reject integers for doubles, as ROS 2 does.

    A ``read_only`` parameter may be set only when there are no ``current`` values (at start);
    afterwards a change of its value is rejected.

    Returns
    -------
    dict
        The complete new parameter set.

    """
    values = dict(defaults(schema) if current is None else current)
    for name, value in updates.items():
        spec = schema.get(name)
        if spec is None:
            close = sorted(n for n in schema if n.split('.')[-1] == name.split('.')[-1])
            hint = f'; did you mean {close[0]!r}?' if close else ''
            raise ParameterError(name, f'unknown parameter{hint}')
        checked = check_value(spec, value, strict)
        if current is not None and spec.read_only and checked != current[name]:
            raise ParameterError(name, 'read-only once the node runs (it is set at start)')
        values[name] = checked
    _check_consistency(values)
    return values
