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
Small numpy helpers for the fleet step's hot paths.

There the arrays hold tens of robots, and a numpy function's own overhead costs as much as its
arithmetic.
"""

import numpy as np

__all__ = ['stacked_pair']


def stacked_pair(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Return ``np.stack((x, y), axis=-1)`` of float arrays of one shape, without its overhead."""
    out = np.empty((*np.shape(x), 2))
    out[..., 0], out[..., 1] = x, y
    return out
