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
The README's parameter tables, generated from the schema.

``python -m wpfcbf_ros.params.docs`` prints them, and the table of runtime safety directions
(:mod:`~wpfcbf_ros.params.safety`); a test checks that the README holds exactly what this
prints, between the ``<!-- params:NODE -->`` and ``<!-- /params -->`` markers (``<!--
safety:controller -->`` and ``<!-- /safety -->``).
"""

import math
from typing import Any, Mapping

from wpfcbf_ros.params import safety
from wpfcbf_ros.params.schema import NODE_SCHEMAS, ParamSpec

__all__ = ['markdown_table']


def _default(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return 'pi/20' if math.isclose(value, math.pi / 20) else repr(value)
    if isinstance(value, tuple):
        return '[' + ', '.join(_default(v) for v in value) + ']'
    return f"'{value}'" if isinstance(value, str) else str(value)


def markdown_table(schema: Mapping[str, ParamSpec]) -> str:
    """Return a Markdown table of a node's parameters: name, type, default, rule, meaning."""
    lines = ['| parameter | type | default | rule | description |',
             '| --- | --- | --- | --- | --- |']
    for spec in schema.values():
        rule = ', '.join(filter(None, (spec.rule(), 'read-only' if spec.read_only else '')))
        lines.append(f'| `{spec.name}` | {spec.type} | `{_default(spec.default)}` | '
                     f'{rule.replace("|", "/")} | {spec.description.replace("|", "/")} |')
    return '\n'.join(lines)


if __name__ == '__main__':
    for node, table in NODE_SCHEMAS.items():
        print(f'<!-- params:{node} -->\n{markdown_table(table)}\n<!-- /params -->\n')
    print(f'<!-- safety:controller -->\n{safety.markdown_table()}\n<!-- /safety -->')
