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

"""The managed launch plan, without ROS: the same nodes, run by their lifecycle twins."""

from pathlib import Path
import re

import pytest

from wpfcbf_ros.params.yaml_file import load_parameter_file
from wpfcbf_ros.ros.entry import EXECUTABLES
from wpfcbf_ros.runs.launch_plan import CONTROLLERS, fleet_nodes

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config' / 'case_study.yaml'


@pytest.mark.parametrize('controllers', CONTROLLERS)
def test_a_managed_plan_is_the_plan_with_every_node_run_by_its_managed_twin(controllers):
    blocks = load_parameter_file(CONFIG)
    plain = fleet_nodes(blocks, 'case_study.yaml', 3, True, controllers=controllers)
    managed = fleet_nodes(blocks, 'case_study.yaml', 3, True, controllers=controllers,
                          managed=True)
    assert not any(n.managed for n in plain) and all(n.managed for n in managed)
    assert [n.executable for n in managed] == [f'{n.executable}_managed' for n in plain]
    assert [(n.fqn, n.values) for n in managed] == [(n.fqn, n.values) for n in plain]


def test_every_managed_executable_is_installed_and_runs_a_function_of_ros_managed():
    scripts = set(re.findall(r"'(\w+) = wpfcbf_ros\.cli\.executables:(\w+)'",
                             (ROOT / 'setup.py').read_text()))
    for name, target in EXECUTABLES.items():
        assert (name, name) in scripts
        if name.endswith('_managed'):
            assert target == f'wpfcbf_ros.ros.managed:{name.removesuffix("_managed")}'
            assert name.removesuffix('_managed') in EXECUTABLES
    # every node has its managed twin
    assert {n.removesuffix('_managed') for n in EXECUTABLES if n.endswith('_managed')} == \
        {n for n in EXECUTABLES if not n.endswith('_managed')}
