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
The Robotarium: export a fleet as a submission folder, and run such a folder locally in rps.

:mod:`~wpfcbf_ros.robotarium.export` writes the folder (``main.py``, the controller modules
generated from this package's own source, the parameters as Python literals, a README);
:mod:`~wpfcbf_ros.robotarium.run` runs it in the Robotarium's simulator ``rps`` and turns its
recording into our metrics and figure.
"""

from wpfcbf_ros.robotarium.export import (export_submission, exported_modules, ExportError,
                                          rewrite_module, robotarium_checks)
from wpfcbf_ros.robotarium.limits import ROBOTARIUM

__all__ = ['ROBOTARIUM', 'ExportError', 'export_submission', 'exported_modules',
           'rewrite_module', 'robotarium_checks']
