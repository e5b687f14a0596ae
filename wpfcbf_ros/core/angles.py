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

"""Angle helpers."""

import numpy as np
from numpy.typing import ArrayLike

__all__ = ['wrap_angle']


def wrap_angle(angle: ArrayLike) -> np.ndarray:
    """
    Map angles to (-pi, pi].

    Parameters
    ----------
    angle : array_like
        Angles in rad, any shape.

    Returns
    -------
    numpy.ndarray
        Same shape, each value in (-pi, pi]; -pi maps to pi.

    """
    a = np.asarray(angle, dtype=float)
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)
