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

"""The README's parameter tables are the ones the schema generates."""

from pathlib import Path
import re

from wpfcbf_ros.params.docs import markdown_table
from wpfcbf_ros.params.schema import NODE_SCHEMAS

README = (Path(__file__).resolve().parents[1] / 'README.md').read_text()


def test_parameter_tables_match_the_schema():
    for node, schema in NODE_SCHEMAS.items():
        found = re.search(rf'<!-- params:{node} -->\n(.*?)\n<!-- /params -->', README, re.S)
        assert found, f'README has no parameter table for {node}'
        assert found.group(1) == markdown_table(schema), f'README table of {node} is stale'
