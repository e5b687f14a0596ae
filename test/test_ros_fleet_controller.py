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
The case study with the fleet controller, in real rclpy processes (``controllers:=fleet``).

The node list is the launch file's with ``controllers='fleet'``: the simulator, one
``fleet_controller`` process and the supervisor, which switches each robot's stages through the
parameter services of ``/<robot>/controller`` in that process. The six robots converge with no
collision, and every process exits 0, with the poses from ``/fleet/poses``. (The fleet
controller on each robot's odometry runs in the documented ``ros2 launch`` tests: managed, and
driving fake bases.)
"""

from pathlib import Path

import pytest
import yaml

from ros_support import converged_fleet, require_rclpy
from wpfcbf_ros.params.yaml_file import load_parameter_file
from wpfcbf_ros.runs.launch_plan import fleet_nodes

rclpy = require_rclpy()

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'case_study.yaml'
TIMEOUT = 150.0


@pytest.mark.slow
def test_the_fleet_controller_drives_the_case_study_to_convergence(tmp_path):
    tree = yaml.safe_load(CONFIG.read_text())
    tree['/**/controller']['ros__parameters']['qp.solver'] = 'exact'   # the batched step
    tree['/**/controller']['ros__parameters']['pose_source'] = 'fleet_poses'
    config = tmp_path / 'case_study.yaml'
    config.write_text(yaml.safe_dump(tree))
    plan = fleet_nodes(load_parameter_file(config), str(config), shutdown_on_converged=True,
                       controllers='fleet')
    assert [spec.fqn for spec in plan] == ['/unicycle_sim', '/fleet_controller', '/supervisor']
    with converged_fleet(rclpy, plan, config, tmp_path, TIMEOUT, '/fleet_controller') as procs:
        log = procs.log('/fleet_controller')
        assert 'fleet controller: 6 robots in one process' in log
        assert log.count('stage converged') == 6, log[-3000:]
