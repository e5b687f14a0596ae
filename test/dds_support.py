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

"""Import the DDS transport for a test: skip without it, fail in CI (WPFCBF_REQUIRE_DDS=1)."""

import importlib

from ament_support import skip_or_fail


def require(module: str):
    """
    Import ``module`` (cyclonedds, rosbags or a wpfcbf_ros.dds module) or skip with the reason.

    Where ``WPFCBF_REQUIRE_DDS=1`` (CI installs the ``test`` extra), a missing module fails the
    test instead: a wire-compatibility check that did not run is not a pass.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        skip_or_fail(f'{exc.name} is not installed (pip install ".[test]")',
                     'WPFCBF_REQUIRE_DDS')
