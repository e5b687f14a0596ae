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
ROS 2 parameter files (``<node>: {ros__parameters: {...}}``), resolved the way rcl resolves them.

A file is read by :mod:`wpfcbf_ros.params.rcl_yaml`, which follows ``rcl_yaml_param_parser``
event by event: what rcl accepts is accepted here (the ``!!python/tuple`` lists launch_ros
writes, nested namespaces, ``yes``/``on`` booleans, hexadecimal integers) and what rcl refuses
is refused, with its reason and line.

Node keys may use the wildcards ``*`` (one namespace level or a name) and ``**`` (any number of
levels): ``/**`` reaches every node, ``/**/controller`` every controller. The rule, measured
against rclpy: every source (each parameter file and each ``-p`` rule, in command-line order)
goes into one table keyed by node key as written, the keys kept in the order of their first
appearance and a later source overwriting values inside the same key; a node then applies the
keys that match it in that order, each over the ones before. So a block that comes later in the
table wins, whatever its wildcards.

Unknown keys are errors, not silent defaults: a key in a block that names the node (no wildcard
in its last segment) must be one of the node's parameters, and a key that no node of the package
declares is an error wherever it is. Values are checked with ROS's strictness (an integer for a
double parameter is rejected); an empty list, which rcl reads as a parameter without a value,
is the empty array for an array parameter and an error for any other.
"""

from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.rcl_yaml import node_key_matches, ParameterTable, RclYamlError, UNSET
from wpfcbf_ros.params.qos_overrides import check_qos_override, is_qos_override
from wpfcbf_ros.params.schema import ParamSpec, ROS_BUILTIN
from wpfcbf_ros.params.validate import check_value

__all__ = ['ParameterFile', 'ParameterTable', 'check_node_keys', 'load_parameter_file',
           'merge_sources', 'node_overrides', 'parse_parameter_text', 'unknown_keys']

#: Node key -> {dotted parameter name: value}, in the order rcl applies them: a
#: :class:`~wpfcbf_ros.params.rcl_yaml.ParameterTable`, or a plain mapping of the same shape.
ParameterFile = Mapping[str, Mapping[str, Any]]


def parse_parameter_text(text: str, source: str,
                         table: Optional[ParameterTable] = None) -> ParameterTable:
    """
    Read the text of a parameter file as rcl reads it (see :mod:`wpfcbf_ros.params.rcl_yaml`).

    Into ``table``, after the sources it holds, when given (it is returned); else a new table.

    Raises
    ------
    ParameterError
        rcl would refuse the text; the message gives rcl's reason and the line.

    """
    table = ParameterTable() if table is None else table
    try:
        table.read_text(text)
    except RclYamlError as exc:
        raise ParameterError(source, f'cannot read the parameter file: {exc}') from None
    return table


def load_parameter_file(path: Union[str, Path],
                        table: Optional[ParameterTable] = None) -> ParameterTable:
    """Read a parameter file (see :func:`parse_parameter_text`)."""
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(str(path), f'cannot read the parameter file: {exc}') from None
    return parse_parameter_text(text, str(path), table)


def merge_sources(sources: Iterable[ParameterFile]) -> ParameterTable:
    """
    Merge parameter sources as rcl does: keys in order of first appearance, later values win.

    A source is a parameter file's table, or a plain mapping of the same shape (the values
    launch_ros writes for a node, as a node-named block).
    """
    merged = ParameterTable()
    for blocks in sources:
        merged.extend(blocks if isinstance(blocks, ParameterTable) else ParameterTable(blocks))
    return merged


def _names_node(key: str) -> bool:
    return '*' not in key.rsplit('/', 1)[-1]


def _matching(blocks: ParameterFile, fqn: str) -> List[Tuple[str, Mapping[str, Any]]]:
    return [(key, values) for key, values in blocks.items() if node_key_matches(key, fqn)]


def node_overrides(blocks: ParameterFile, fqn: str, schema: Mapping[str, ParamSpec],
                   source: str = 'parameter file',
                   package: Sequence[Mapping[str, ParamSpec]] = ()) -> Dict[str, Any]:
    """
    Return the values that ``blocks`` give the node ``fqn`` (e.g. ``/robot_1/controller``).

    Keys that the node does not declare are left out, or are errors as :func:`check_node_keys`
    says (with ``package``, the tables of every node of the package).

    Raises
    ------
    ParameterError
        A key of a block naming this node is not one of its parameters, or a value is invalid;
        the message names the parameter and the block.

    """
    check_node_keys(blocks, fqn, schema, package, source)
    out: Dict[str, Any] = {}
    for key, values in _matching(blocks, fqn):
        for name, value in values.items():
            spec = schema.get(name)
            if spec is None:
                continue
            try:
                out[name] = check_value(spec, [] if value is UNSET else value, strict=True)
            except ParameterError as exc:
                raise ParameterError(name, f'{exc.reason} (in {source}, block {key})') from exc
    return out


def check_node_keys(blocks: ParameterFile, fqn: str, schema: Mapping[str, ParamSpec],
                    package: Sequence[Mapping[str, ParamSpec]] = (),
                    source: str = 'parameter file') -> None:
    """
    Reject the keys that reach node ``fqn`` and that it cannot take.

    A key of a block naming the node must be one of its parameters (or a ROS built-in such as
    ``use_sim_time``); a key of a wildcard block must be declared by one of ``package``'s tables
    (every node of the package), when they are given. A QoS override
    (:mod:`~wpfcbf_ros.params.qos_overrides`) may reach any node, and its value is checked.

    Raises
    ------
    ParameterError
        Naming the key, the node and the block.

    """
    for key, values in _matching(blocks, fqn):
        for name, value in values.items():
            if name in schema or name in ROS_BUILTIN:
                continue
            if is_qos_override(name):
                try:
                    check_qos_override(name, value)
                except ParameterError as exc:
                    raise ParameterError(name, f'{exc.reason} (in {source}, block {key})') \
                        from None
                continue
            if _names_node(key):
                raise ParameterError(name, f'unknown parameter of {fqn} (in {source}, '
                                           f'block {key})')
            if package and not any(name in table for table in package):
                raise ParameterError(name, f'unknown parameter: no node of wpfcbf_ros declares '
                                           f'it (in {source}, block {key})')


def unknown_keys(blocks: ParameterFile,
                 nodes: Iterable[Tuple[str, Mapping[str, ParamSpec]]]) -> Dict[str, str]:
    """Return the keys (``name -> block``) that no node of ``nodes`` (fqn, schema) declares."""
    nodes = list(nodes)
    unknown = {}
    for key, values in blocks.items():
        reached = [schema for fqn, schema in nodes if node_key_matches(key, fqn)]
        for name in values:
            if name not in ROS_BUILTIN and not is_qos_override(name) and \
                    not any(name in schema for schema in reached):
                unknown[name] = key
    return unknown
