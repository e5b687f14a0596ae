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

"""Import the ament linters, which Debian installs for /usr/bin/python3 only."""

import importlib
import os
from pathlib import Path
import sys

import pytest

#: The package root, which the linters check.
PACKAGE_ROOT = Path(__file__).resolve().parents[1]
DEBIAN_DIST_PACKAGES = '/usr/lib/python3/dist-packages'


def package_paths(*names: str):
    """Return the existing files and folders of the package root among ``names``."""
    return [str(PACKAGE_ROOT / n) for n in names if (PACKAGE_ROOT / n).exists()]


def skip_or_fail(reason: str, variable: str) -> None:
    """
    Skip the test with ``reason``, or fail it where ``<variable>=1`` (CI).

    A check that did not run is not a pass where the machine is meant to run it.
    """
    if os.environ.get(variable) == '1':
        pytest.fail(f'{variable}=1 but {reason}')
    pytest.skip(reason, allow_module_level=True)


def import_ament(module: str):
    """
    Import an ament linter module, looking in Debian's dist-packages as a last resort.

    Missing linters skip the test with the reason, except where ``WPFCBF_REQUIRE_AMENT=1`` (CI),
    where they fail it: a lint check that did not run is not a pass.
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        if DEBIAN_DIST_PACKAGES not in sys.path:
            sys.path.append(DEBIAN_DIST_PACKAGES)
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        skip_or_fail(f'{module} is not installed ({exc}); on Debian: apt-get install '
                     f'python3-{module.replace("_", "-")}', 'WPFCBF_REQUIRE_AMENT')
