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
wpfcbf_ros: weighted polar finite-time control barrier functions for unicycle fleets.

The public names are imported on first use (PEP 562), so that importing a submodule, such as
the ROS 2 entry points, does not load numpy, scipy and the solvers first.
"""

import importlib
from typing import Any

__all__ = [
    'BarrierDomainError',
    'ControlResult',
    'FcbfController',
    'ParameterError',
    'WeightedPolarBarrier',
    'heading_bound',
    'lemma1_singular_state',
    'mu_bounds',
    'singular_residual',
    'virtual_point',
    'wrap_angle',
]
__version__ = '0.1.0'

#: Where each public name lives.
_HOMES = {
    'BarrierDomainError': 'wpfcbf_ros.errors',
    'ParameterError': 'wpfcbf_ros.errors',
    'ControlResult': 'wpfcbf_ros.control',
    'FcbfController': 'wpfcbf_ros.control',
    'WeightedPolarBarrier': 'wpfcbf_ros.core',
    'heading_bound': 'wpfcbf_ros.core',
    'lemma1_singular_state': 'wpfcbf_ros.core',
    'mu_bounds': 'wpfcbf_ros.core',
    'singular_residual': 'wpfcbf_ros.core',
    'virtual_point': 'wpfcbf_ros.core',
    'wrap_angle': 'wpfcbf_ros.core',
}


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first use."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value


def __dir__() -> list:
    return sorted([*globals(), *__all__])
