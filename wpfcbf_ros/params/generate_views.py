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
Write :mod:`wpfcbf_ros.params.views`, the typed views of the parameter tables.

Each node's table becomes a frozen dataclass whose fields are its parameters, typed from their
ROS type; a dotted name ``group.name`` becomes the field ``name`` of a group dataclass held in
the field ``group``. A group with the same parameters in several nodes (``barrier``,
``actuator``, ``arena``) is one class, so an algorithm that takes ``Barrier`` takes it from
any node. The module is generated, not written by hand, so that it cannot drift from the
tables; ``test_params_views`` checks that it is up to date. Regenerate it with::

    python -m wpfcbf_ros.params.generate_views
"""

from pathlib import Path
import sys
import textwrap
from typing import Dict, List, Mapping, Tuple

from wpfcbf_ros.params.schema import NODE_SCHEMAS, ParamSpec

__all__ = ['VIEWS_PATH', 'render']

#: Where the generated module lives.
VIEWS_PATH = Path(__file__).with_name('views.py')

#: Python type of each ROS parameter type, in the views.
PYTHON_TYPES = {'bool': 'bool', 'integer': 'int', 'double': 'float', 'string': 'str',
                'double_array': 'Tuple[float, ...]', 'string_array': 'Tuple[str, ...]'}

#: Conversion of a validated value into its view's field.
CONVERSIONS = {'bool': 'bool({})', 'integer': 'int({})', 'double': 'float({})',
               'string': 'str({})', 'double_array': 'tuple(float(x) for x in {})',
               'string_array': 'tuple(str(x) for x in {})'}

#: Class name of each node's view.
NODE_CLASSES = {'controller': 'ControllerParameters', 'unicycle_sim': 'SimulatorParameters',
                'supervisor': 'SupervisorParameters',
                'fleet_controller': 'FleetControllerParameters',
                'goal_planner': 'GoalPlannerParameters'}

HEADER = '''\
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
Typed, frozen views of each node's parameters (generated: do not edit).

Written by ``python -m wpfcbf_ros.params.generate_views`` from the parameter tables of
:mod:`wpfcbf_ros.params.schema`. ``ControllerParameters.from_values(values)`` takes a node's
validated values (names as in the parameter files) and returns its view: ``view.rate_hz``,
``view.barrier.kappa``, ``view.arena.bounds`` (a tuple).
"""

from dataclasses import dataclass
from typing import Any, Mapping, Tuple
'''


def _camel(name: str) -> str:
    return ''.join(part[:1].upper() + part[1:] for part in name.replace('.', '_').split('_'))


def _groups(table: Mapping[str, ParamSpec]) -> Tuple[List[ParamSpec], Dict[str, List[ParamSpec]]]:
    top: List[ParamSpec] = []
    groups: Dict[str, List[ParamSpec]] = {}
    for spec in table.values():
        if '.' in spec.name:
            groups.setdefault(spec.name.split('.', 1)[0], []).append(spec)
        else:
            top.append(spec)
    return top, groups


def _signature(specs: List[ParamSpec]) -> Tuple[Tuple[str, str], ...]:
    return tuple(sorted((s.name, s.type) for s in specs))


def _group_classes() -> Dict[Tuple[str, str], str]:
    """Return (node, group) -> class name: one shared class where the groups are equal."""
    seen: Dict[str, Dict[Tuple[Tuple[str, str], ...], List[str]]] = {}
    for node, table in NODE_SCHEMAS.items():
        for group, specs in _groups(table)[1].items():
            seen.setdefault(group, {}).setdefault(_signature(specs), []).append(node)
    names: Dict[Tuple[str, str], str] = {}
    for group, variants in seen.items():
        for nodes in variants.values():
            for node in nodes:
                names[node, group] = _camel(group) if len(variants) == 1 else \
                    NODE_CLASSES[node].replace('Parameters', '') + _camel(group)
    return names


def _field_doc(spec: ParamSpec) -> str:
    return '\n'.join(textwrap.wrap(spec.description, 99, initial_indent='    #: ',
                                   subsequent_indent='    #: '))


#: Field names that flake8 would take for a digit (E741): the paper's symbols, kept.
PAPER_SYMBOLS = frozenset({'l'})


def _dataclass(name: str, doc: str, fields: List[Tuple[str, str, str]],
               conversions: List[Tuple[str, str]]) -> List[str]:
    lines = ['', '', '@dataclass(frozen=True)', f'class {name}:', f'    """{doc}"""', '']
    for field, annotation, comment in fields:
        noqa = '  # noqa: E741' if field in PAPER_SYMBOLS else ''
        lines += [comment, f'    {field}: {annotation}{noqa}']
    lines += ['', '    @classmethod',
              f"    def from_values(cls, values: Mapping[str, Any]) -> '{name}':",
              '        """Return the view of validated values (every parameter present)."""',
              '        return cls(']
    lines += [f'            {field}={expression},' for field, expression in conversions]
    lines += ['        )']
    return lines


def render() -> str:
    """Return the text of the views module."""
    classes = _group_classes()
    out = HEADER.splitlines()
    exported: List[str] = []
    written = set()
    for node, table in NODE_SCHEMAS.items():
        for group, specs in _groups(table)[1].items():
            name = classes[node, group]
            if name in written:
                continue
            written.add(name)
            exported.append(name)
            fields = [(s.name.split('.', 1)[1].replace('.', '_'), PYTHON_TYPES[s.type],
                       _field_doc(s)) for s in specs]
            conversions = [(s.name.split('.', 1)[1].replace('.', '_'),
                            CONVERSIONS[s.type].format(f"values['{s.name}']")) for s in specs]
            out += _dataclass(name, f'The ``{group}.*`` parameters.', fields, conversions)
    for node, table in NODE_SCHEMAS.items():
        top, groups = _groups(table)
        name = NODE_CLASSES[node]
        exported.append(name)
        fields = [(s.name, PYTHON_TYPES[s.type], _field_doc(s)) for s in top]
        fields += [(g, classes[node, g], f'    #: The ``{g}.*`` parameters.') for g in groups]
        conversions = [(s.name, CONVERSIONS[s.type].format(f"values['{s.name}']")) for s in top]
        conversions += [(g, f'{classes[node, g]}.from_values(values)') for g in groups]
        out += _dataclass(name, f'The parameters of the ``{node}`` node.', fields, conversions)
    all_line = ['', '', '__all__ = [']
    all_line += [f"    '{n}'," for n in sorted(exported)]
    all_line += [']']
    text = '\n'.join(out[:out.index('from typing import Any, Mapping, Tuple') + 1]
                     + all_line + out[out.index('from typing import Any, Mapping, Tuple') + 1:])
    return text + '\n'


def main() -> int:
    """Write the views module; return 0."""
    VIEWS_PATH.write_text(render())
    print(f'wrote {VIEWS_PATH}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
