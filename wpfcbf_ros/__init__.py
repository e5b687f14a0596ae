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

"""wpfcbf_ros: weighted polar finite-time control barrier functions for unicycle fleets."""

from wpfcbf_ros.control import ControlResult, FcbfController
from wpfcbf_ros.core import (heading_bound, lemma1_singular_state, mu_bounds, singular_residual,
                             virtual_point, WeightedPolarBarrier, wrap_angle)
from wpfcbf_ros.errors import BarrierDomainError, ParameterError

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
