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

"""ament_flake8 over the package (ament's configuration: max line 99, its ignore list)."""

import pytest

from ament_support import import_ament, package_paths


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    main = import_ament('ament_flake8.main')
    paths = package_paths('wpfcbf_ros', 'launch', 'test', 'bench', 'setup.py')
    rc, errors = main.main_with_errors(argv=paths)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)
