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

"""The fleet models: the simulator, Algorithm 1 and the batch controller (runners: ``runs/``)."""

from wpfcbf_ros.fleet.algorithm1 import Algorithm1, resolve_mu_safe, StageSwitch
from wpfcbf_ros.fleet.simulator import StepReport, UnicycleFleet

__all__ = ['Algorithm1', 'StageSwitch', 'StepReport', 'UnicycleFleet', 'resolve_mu_safe']
