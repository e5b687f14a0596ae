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
The parameters of a ROS 2 command line: ``--params-file FILE`` and ``-p [node:]name:=value``.

Only what lies in a ``--ros-args`` section counts (up to ``--`` or the next ``--ros-args``), as
rcl reads it. Files and rules go into one table in command-line order, as rcl's argument parser
puts them: a rule without a node prefix is a ``/**`` entry, its value read as rcl reads YAML.
"""

import re
from typing import Mapping, Sequence

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.rcl_yaml import ParameterTable, RclYamlError
from wpfcbf_ros.params.schema import NODE_SCHEMAS, ParamSpec
from wpfcbf_ros.params.yaml_file import load_parameter_file, node_overrides

__all__ = ['check_ros_arguments', 'parameter_table']

#: ROS arguments followed by a value (rcl's arguments.c), besides the two read here.
_WITH_VALUE = ('-r', '--remap', '-e', '--enclave', '--log-level', '--log-config-file',
               '--log-file-name')

#: ``[node:]name:=value``: rcl's parameter rule (a node name token, dotted name tokens, which
#: may hold a topic's slashes: ``qos_overrides./robot_1/odom.subscription.depth``).
_RULE = re.compile(r'(?:(?P<node>\w+):)?(?P<name>\w+(?:\.[\w/]+)*):=(?P<value>.*)', re.DOTALL)


def parameter_table(argv: Sequence[str]) -> ParameterTable:
    """
    Return the parameters of ``argv``'s ROS arguments, in the order rcl applies them.

    Raises
    ------
    ParameterError
        A ``-p`` argument is not ``[node:]name:=value`` or its value is not one rcl reads, or
        a file cannot be read.

    """
    table = ParameterTable()
    inside = False
    tokens = iter(argv)
    for token in tokens:
        if token == '--ros-args':
            inside = True
        elif token == '--':
            inside = False
        elif not inside:
            continue
        elif token == '--params-file':
            load_parameter_file(next(tokens, ''), table)
        elif token in ('-p', '--param'):
            text = next(tokens, '')
            rule = _RULE.fullmatch(text)
            if rule is None:
                raise ParameterError(text, 'expected -p name:=value')
            try:
                table.read_rule(rule['node'] or '/**', rule['name'], rule['value'])
            except RclYamlError as exc:
                raise ParameterError(rule['name'], f'cannot read the value '
                                                   f'{rule["value"]!r}: {exc}') from None
        elif token in _WITH_VALUE:
            next(tokens, '')
    return table


def check_ros_arguments(fqn: str, schema: Mapping[str, ParamSpec],
                        ros_args: Sequence[str]) -> None:
    """
    Check what the command line's parameter files and ``-p`` give node ``fqn``, as rcl reads them.

    rclpy ignores a key that the node does not declare; here it is an error where a block names
    the node, or where no node of the package declares it (a typo), and every value the node
    takes is checked with the node's rules.

    Raises
    ------
    ParameterError
        Naming the parameter, the node and the block.

    """
    table = parameter_table(ros_args)
    if table:
        node_overrides(table, fqn, schema, 'the parameter files', tuple(NODE_SCHEMAS.values()))
