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
Runners above the node logic: fleet files and launch plans, runs, campaigns, sweeps, metrics.

``config`` and ``launch_plan`` read a fleet's parameter file and list its nodes, ``run`` runs
the node logics in process, ``campaign``, ``sweep`` and ``executors`` run random layouts on
every core or a Dask cluster, and ``metrics`` turns any run into ``metrics.json``. They import
``nodes/`` and ``fleet/``, never the other way round.
"""
