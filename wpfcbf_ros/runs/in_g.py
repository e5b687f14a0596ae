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

"""What a campaign records over a whole layout: robots in G and their heading against its bound."""

import numpy as np

from wpfcbf_ros.core.angles import wrap_angle

__all__ = ['InGRecord']


class InGRecord:
    """
    The worst heading ratio of every robot over every control step it spends in G.

    A robot is in G at a step when its Upsilon >= 0 under the weights of that step; its heading
    ratio is ``|wrap(phi - phi_term)| / (sigma3 / mu2^(1/p))``, with the ``mu2`` and ``phi_term``
    of the same step (Prop. 2 and 3). One vectorised update per step, O(N).

    Parameters
    ----------
    robots : int
        Fleet size.
    sigma3 : float
        Heading scale of the barrier, rad.
    p : int
        Exponent of the barrier.

    """

    def __init__(self, robots: int, sigma3: float, p: int) -> None:
        self.sigma3 = float(sigma3)
        self.exponent = 1.0 / p
        self.worst = np.zeros(robots)
        self.in_g = np.zeros(robots, dtype=bool)

    def update(self, upsilon: np.ndarray, phi: np.ndarray, phi_term: np.ndarray,
               mu2: np.ndarray) -> None:
        """Record one control step: each robot's Upsilon, heading, target heading and mu2."""
        self.in_g = upsilon >= 0.0
        ratio = self.ratios(phi, phi_term, mu2)
        np.maximum(self.worst, np.where(self.in_g, ratio, 0.0), out=self.worst)

    def ratios(self, phi: np.ndarray, phi_term: np.ndarray, mu2: np.ndarray) -> np.ndarray:
        """Return each robot's heading error over its bound ``sigma3 / mu2^(1/p)``."""
        return np.abs(wrap_angle(phi - phi_term)) / (self.sigma3 / mu2**self.exponent)

    @property
    def robots_in_g(self) -> int:
        """Return how many robots were in G at the last step recorded."""
        return int(np.count_nonzero(self.in_g))

    @property
    def worst_ratio(self) -> float:
        """Return the worst heading ratio of any robot over its whole time in G (0 if never)."""
        return float(np.max(self.worst, initial=0.0))
