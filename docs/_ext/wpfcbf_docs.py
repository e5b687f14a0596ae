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
Sphinx extension: the reference tables, generated from the code at every build.

Before Sphinx reads the sources it writes ``reference/_generated/``: each node's parameter
table (from the parameter schema), the controller's runtime safety directions, the command
reference (from the ``wpfcbf`` parsers), the topics and their QoS (from the topic table) and
the statuses of ``/diagnostics`` (from their rules). The pages include them, so the published
reference cannot drift from the code. Sphinx passes its application as ``app``; the module
imports nothing of Sphinx, so the tests can check the generated files without it.
"""

from pathlib import Path
import re
from typing import Any, List

from wpfcbf_ros.cli.reference import markdown_reference
from wpfcbf_ros.nodes import diagnostics, topics
from wpfcbf_ros.params import fleet_description, safety
from wpfcbf_ros.params.docs import markdown_table
from wpfcbf_ros.params.schema import NODE_SCHEMAS


def generated_files() -> dict:
    """Return the generated files, by name under ``reference/_generated``."""
    files = {f'{node}-parameters.md': markdown_table(schema)
             for node, schema in NODE_SCHEMAS.items()}
    files['controller-safety.md'] = safety.markdown_table()
    files['cli.md'] = markdown_reference()
    files['topics-qos.md'] = topics.markdown_qos_table()
    files['diagnostics.md'] = diagnostics.markdown_reference()
    files['fleet-description-fields.md'] = fleet_description.markdown_table(
        fleet_description.FLEET_FIELDS)
    files['fleet-description-robot.md'] = fleet_description.markdown_table(
        fleet_description.ROBOT_FIELDS)
    return files


def write_generated(app: Any) -> None:
    """Write the generated tables where the reference pages include them."""
    folder = Path(app.srcdir) / 'reference' / '_generated'
    folder.mkdir(parents=True, exist_ok=True)
    for name, text in generated_files().items():
        path = folder / name
        if not path.exists() or path.read_text() != text + '\n':
            path.write_text(text + '\n')


#: ``|x|`` outside inline literals: an absolute value in the docstrings' maths, which reST would
#: read as a substitution.
ABSOLUTE_VALUE = re.compile(r'(?<![`|\w])\|([^|`\n]+?)\|(?![`|\w])')


def literal_absolute_values(app: Any, what: str, name: str, obj: Any, options: Any,
                            lines: List[str]) -> None:
    """Show the docstrings' ``|x|`` as literals (autodoc-process-docstring handler)."""
    lines[:] = [ABSOLUTE_VALUE.sub(r'``|\1|``', line) for line in lines]


def setup(app: Any) -> dict:
    """Register the generator and the docstring handler with Sphinx."""
    app.connect('builder-inited', write_generated)
    app.connect('autodoc-process-docstring', literal_absolute_values)
    return {'version': '1', 'parallel_read_safe': True, 'parallel_write_safe': True}
