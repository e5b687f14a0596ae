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
ROS 2 parameter files (``<node>: {ros__parameters: {...}}``), read the way rcl reads them.

Node keys may use the wildcards ``*`` (one namespace level or a name) and ``**`` (any number of
levels): ``/**`` reaches every node, ``/**/controller`` every controller. Blocks whose node name is
a wildcard are applied first, in file order, then blocks naming the node, so a fully qualified
block wins. A node takes from wildcard-name blocks the keys it declares; a key in a block that
names the node must be one of its parameters, and a key that no node declares is an error: a typo
in a YAML file is an error, not a silent default. Values are checked with ROS's strictness (an
integer for a double parameter is rejected).
"""

from pathlib import Path
import re
from typing import Any, Dict, Iterable, Mapping, Tuple, Union

import yaml

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.schema import ParamSpec
from wpfcbf_ros.params.validate import check_value

__all__ = ['load_parameter_file', 'node_overrides', 'unknown_keys']

ParameterFile = Dict[str, Dict[str, Any]]


def _flatten(prefix: str, tree: Mapping[str, Any], out: Dict[str, Any]) -> None:
    for key, value in tree.items():
        name = f'{prefix}.{key}' if prefix else str(key)
        if isinstance(value, dict):
            _flatten(name, value, out)
        else:
            out[name] = value


def load_parameter_file(path: Union[str, Path]) -> ParameterFile:
    """
    Read a parameter file into ``{node key: {dotted parameter name: value}}``.

    Nested mappings under ``ros__parameters`` are flattened with dots, as ROS does.
    """
    path = Path(path)
    try:
        tree = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError(str(path), f'cannot read the parameter file: {exc}') from exc
    if not isinstance(tree, dict):
        raise ParameterError(str(path), 'expected a mapping of node names to ros__parameters')
    blocks: ParameterFile = {}
    for node, body in tree.items():
        if not isinstance(body, dict) or set(body) != {'ros__parameters'} or \
                not isinstance(body['ros__parameters'], dict):
            raise ParameterError(f'{path}: {node}', 'expected exactly one key, '
                                                    'ros__parameters, holding a mapping')
        flat: Dict[str, Any] = {}
        _flatten('', body['ros__parameters'], flat)
        blocks[_absolute(str(node))] = flat
    return blocks


def _absolute(key: str) -> str:
    return key if key.startswith('/') else '/' + key


def _pattern(key: str) -> re.Pattern:
    parts = []
    for segment in key.strip('/').split('/'):
        if segment == '**':
            parts.append('(?:/[^/]+)*')
        else:
            parts.append('/' + re.escape(segment).replace(r'\*', '[^/]+'))
    return re.compile(''.join(parts) + '$')


def _names_node(key: str) -> bool:
    return '*' not in key.rsplit('/', 1)[-1]


def node_overrides(blocks: ParameterFile, fqn: str, schema: Mapping[str, ParamSpec],
                   source: str = 'parameter file') -> Dict[str, Any]:
    """
    Return the values that ``blocks`` give the node ``fqn`` (e.g. ``/robot_1/controller``).

    Raises
    ------
    ParameterError
        A key of a block naming this node is not one of its parameters, or a value is invalid;
        the message names the parameter and the block.

    """
    matching = [(key, values) for key, values in blocks.items() if _pattern(key).match(fqn)]
    ordered = [kv for kv in matching if not _names_node(kv[0])] + \
        [kv for kv in matching if _names_node(kv[0])]
    out: Dict[str, Any] = {}
    for key, values in ordered:
        for name, value in values.items():
            spec = schema.get(name)
            if spec is None:
                if _names_node(key):
                    raise ParameterError(name, f'unknown parameter of {fqn} (in {source}, '
                                               f'block {key})')
                continue
            try:
                out[name] = check_value(spec, value, strict=True)
            except ParameterError as exc:
                raise ParameterError(name, f'{exc.reason} (in {source}, block {key})') from exc
    return out


def unknown_keys(blocks: ParameterFile,
                 nodes: Iterable[Tuple[str, Mapping[str, ParamSpec]]]) -> Dict[str, str]:
    """Return the keys (``name -> block``) that no node of ``nodes`` (fqn, schema) declares."""
    nodes = list(nodes)
    unknown = {}
    for key, values in blocks.items():
        reached = [schema for fqn, schema in nodes if _pattern(key).match(fqn)]
        for name in values:
            if not any(name in schema for schema in reached):
                unknown[name] = key
    return unknown
