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
The QoS override parameters, without ROS: their names, and the values rclpy takes.

Under rclpy every publisher and subscription of the nodes declares, read-only,
``qos_overrides.<topic>.<publisher|subscription>.<policy>`` for the policies of rclpy's
``QoSOverridingOptions.with_default_policies()`` (history, depth, reliability), ``<topic>`` as
the node resolves it (``/robot_1/odom``). A parameter file or ``-p`` sets them at start, as any
parameter; they are not in the nodes' parameter tables, so the checks of the command line and
of the parameter files take them here: a policy that cannot be overridden or a value rclpy
would refuse is an error that names the parameter.
"""

import re
from typing import Any, Dict, Tuple

from wpfcbf_ros.errors import ParameterError

__all__ = ['POLICIES', 'PREFIX', 'check_qos_override', 'is_qos_override']

#: The first token of every QoS override parameter.
PREFIX = 'qos_overrides'

#: The policies that can be overridden, with the values each takes (None: an integer >= 0).
POLICIES: Dict[str, Tuple[str, ...]] = {
    'history': ('keep_last', 'keep_all', 'system_default'),
    'depth': (),
    'reliability': ('reliable', 'best_effort', 'system_default'),
}

_NAME = re.compile(r'qos_overrides\.(?P<topic>/[^.]+(?:\.[^.]+)*?)\.'
                   r'(?P<side>publisher|subscription)(?:_\w+)?\.(?P<policy>\w+)')


def is_qos_override(name: str) -> bool:
    """Return whether ``name`` is a QoS override parameter (``qos_overrides.`` ...)."""
    return name.startswith(PREFIX + '.')


def check_qos_override(name: str, value: Any) -> None:
    """
    Check a QoS override parameter: its name, its policy and its value.

    Raises
    ------
    ParameterError
        Not ``qos_overrides.<topic>.<publisher|subscription>.<policy>``, a policy that cannot be
        overridden, or a value rclpy would refuse; names the parameter.

    """
    match = _NAME.fullmatch(name)
    if match is None:
        raise ParameterError(name, 'expected qos_overrides.<topic>.<publisher|subscription>.'
                                   '<policy>, with the topic in full (/robot_1/odom)')
    policy = match['policy']
    if policy not in POLICIES:
        raise ParameterError(name, f'the nodes can override {", ".join(POLICIES)}, not '
                                   f'{policy}')
    allowed = POLICIES[policy]
    if not allowed:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ParameterError(name, f'expected an integer >= 0, got {value!r}')
    elif not isinstance(value, str) or value.lower() not in allowed:
        raise ParameterError(name, f'expected one of {", ".join(allowed)}, got {value!r}')
