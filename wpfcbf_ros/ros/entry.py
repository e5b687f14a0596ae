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
What the console scripts of ``ros2 run`` run (:mod:`wpfcbf_ros.cli.executables`).

Each executable installs the stop handlers first and only then imports its node module (rclpy,
numpy and the solvers take about a second to import), so a signal at any point of start-up ends
the process at once with exit code 0 (:mod:`wpfcbf_ros.ros.stop`).
"""

import importlib
import sys
import traceback
from typing import NoReturn

from wpfcbf_ros.ros import stop

__all__ = ['EXECUTABLES', 'run_executable']

#: Executable -> the module whose ``main`` runs it, or ``module:function``.
EXECUTABLES = {
    'controller': 'wpfcbf_ros.ros.controller_node',
    'fleet_controller': 'wpfcbf_ros.ros.fleet_controller_node',
    'unicycle_sim': 'wpfcbf_ros.ros.unicycle_sim_node',
    'supervisor': 'wpfcbf_ros.ros.supervisor_node',
    'goal_planner': 'wpfcbf_ros.ros.goal_planner_node',
    'controller_managed': 'wpfcbf_ros.ros.managed:controller',
    'fleet_controller_managed': 'wpfcbf_ros.ros.managed:fleet_controller',
    'unicycle_sim_managed': 'wpfcbf_ros.ros.managed:unicycle_sim',
    'supervisor_managed': 'wpfcbf_ros.ros.managed:supervisor',
    'goal_planner_managed': 'wpfcbf_ros.ros.managed:goal_planner',
}


def run_executable(name: str) -> NoReturn:
    """Run executable ``name`` with the process's arguments; end the process with its code."""
    module, _, function = EXECUTABLES[name].partition(':')
    try:
        stop.install(own_process=True)
        main = getattr(importlib.import_module(module), function or 'main')
    except stop.StopRequested:
        stop.end(0)
    code = 0
    try:
        main()
    except stop.StopRequested:
        pass
    except SystemExit as exc:
        code = _exit_code(exc)
    except Exception:   # printed as the interpreter would; then the same end
        traceback.print_exc()
        code = 1
    stop.end(code)


def _exit_code(exc: SystemExit) -> int:
    """Return the exit code the interpreter gives ``exc`` (printing a message it carries)."""
    if exc.code is None:
        return 0
    if isinstance(exc.code, int):
        return exc.code
    print(exc.code, file=sys.stderr)
    return 1
