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

"""Import an optional part (DDS, bags) for a subcommand; say how to install it if missing."""

from types import ModuleType

from wpfcbf_ros.optional import import_optional

__all__ = ['import_bag', 'import_dds']


def import_dds(module: str) -> ModuleType:
    """
    Return ``wpfcbf_ros.dds.<module>``.

    Raises
    ------
    MissingDependencyError
        ``cyclonedds`` is not installed; the message says how to install it.

    """
    return import_optional(
        f'wpfcbf_ros.dds.{module}', ('cyclonedds',),
        "the DDS transport needs cyclonedds: python3 -m pip install 'wpfcbf_ros[dds]' "
        '(or pip install cyclonedds)')


def import_bag() -> ModuleType:
    """
    Return ``wpfcbf_ros.runs.bag``.

    Raises
    ------
    MissingDependencyError
        ``rosbags`` is not installed; the message says how to install it.

    """
    return import_optional('wpfcbf_ros.runs.bag', ('rosbags',),
                           "bags need rosbags: python3 -m pip install 'wpfcbf_ros[bag]' "
                           '(or pip install rosbags)')
