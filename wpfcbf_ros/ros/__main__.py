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

"""``python -m wpfcbf_ros.ros EXECUTABLE --ros-args ...``: an executable, without its script."""

import sys

from wpfcbf_ros.ros.entry import EXECUTABLES, run_executable

if len(sys.argv) < 2 or sys.argv[1] not in EXECUTABLES:
    sys.exit(f'usage: python -m wpfcbf_ros.ros {{{",".join(EXECUTABLES)}}} [--ros-args ...]')
run_executable(sys.argv.pop(1))
