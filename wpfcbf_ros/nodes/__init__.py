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
The nodes without ROS: one logic per node, the topic table, and the in-process transport.

``logic`` is what a node logic declares, ``controller``, ``simulator`` and ``supervisor`` the
three nodes, ``fleet_controller`` every robot's controller in one node, ``goal_planner`` a
nominal command source for the controller's safety filter, ``topics`` the table
every transport reads (type, QoS, codec of each topic), ``bus`` the deterministic in-process
transport.
"""

from wpfcbf_ros.nodes.bus import InProcessBus
from wpfcbf_ros.nodes.controller import ControllerLogic
from wpfcbf_ros.nodes.fleet_controller import FleetControllerLogic
from wpfcbf_ros.nodes.goal_planner import GoalPlannerLogic
from wpfcbf_ros.nodes.logic import NodeLogic, SetResult
from wpfcbf_ros.nodes.simulator import SimulatorLogic
from wpfcbf_ros.nodes.supervisor import SupervisorLogic

__all__ = ['ControllerLogic', 'FleetControllerLogic', 'GoalPlannerLogic', 'InProcessBus',
           'NodeLogic', 'SetResult', 'SimulatorLogic', 'SupervisorLogic']
