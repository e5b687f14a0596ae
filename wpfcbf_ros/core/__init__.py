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

"""The maths of the paper: the barrier, its derivatives and the analysis of Section IV."""

from wpfcbf_ros.core.analysis import (heading_bound, lemma1_singular_state, mu_bounds,
                                      sample_domain, singular_residual)
from wpfcbf_ros.core.angles import wrap_angle
from wpfcbf_ros.core.barrier import BarrierState, virtual_point, WeightedPolarBarrier

__all__ = [
                                      'BarrierState',
                                      'WeightedPolarBarrier',
                                      'heading_bound',
                                      'lemma1_singular_state',
                                      'mu_bounds',
                                      'sample_domain',
                                      'singular_residual',
                                      'virtual_point',
                                      'wrap_angle',
]
