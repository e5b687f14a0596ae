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

"""A parameter file with some values changed, written back as a complete ROS 2 parameter file."""

from typing import Any, Dict, List, Mapping, Tuple

import yaml

from wpfcbf_ros.errors import ParameterError

__all__ = ['rewrite_parameter_text']


def _holders(tree: Dict[str, Any], name: str) -> List[Tuple[Dict[str, Any], str]]:
    """Return the (mapping, key) pairs under which ``name`` is written, flat or nested."""
    found = [(tree, name)] if name in tree else []
    parts = name.split('.')
    for cut in range(1, len(parts)):
        sub = tree.get('.'.join(parts[:cut]))
        if isinstance(sub, dict):
            found += _holders(sub, '.'.join(parts[cut:]))
    return found


class _Dumper(yaml.SafeDumper):
    """Mappings as blocks, lists on one line, as the package's own files are written."""


_Dumper.add_representer(
    list, lambda dumper, data: dumper.represent_sequence('tag:yaml.org,2002:seq', data,
                                                         flow_style=True))


def rewrite_parameter_text(text: str, changes: Mapping[str, Any], header: str,
                           source: str) -> str:
    """
    Return the parameter file ``text`` with ``changes`` applied, as YAML.

    Each changed parameter is set in every node block that writes it (flat, ``a.b: 1``, or
    nested, ``a: {b: 1}``); one that no block writes is added to ``/**``. ``header`` becomes a
    comment at the top. The other values are kept (comments and layout of the input are not).

    Raises
    ------
    ParameterError
        The text is not a mapping of node keys to ``ros__parameters``.

    """
    try:
        tree = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ParameterError(source, f'cannot read the parameter file: {exc}') from exc
    if not isinstance(tree, dict) or not all(
            isinstance(b, dict) and isinstance(b.get('ros__parameters'), dict)
            for b in tree.values()):
        raise ParameterError(source, 'expected a mapping of node names to ros__parameters')
    for name, value in changes.items():
        holders = [h for block in tree.values() for h in _holders(block['ros__parameters'], name)]
        if not holders:
            holders = [(tree.setdefault('/**', {'ros__parameters': {}})['ros__parameters'], name)]
        for mapping, key in holders:
            mapping[key] = list(value) if isinstance(value, tuple) else value
    comment = ''.join(f'# {line}\n' if line else '#\n' for line in header.splitlines())
    return comment + yaml.dump(tree, Dumper=_Dumper, sort_keys=False, default_flow_style=False,
                               width=100)
