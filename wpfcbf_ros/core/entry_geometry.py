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
The geometry of coordinated entry: the holding ring, coordinates along it, slots and gates.

The *holding ring* is the boundary of ``G_d``, the bent rectangle of the same barrier with both
position scales grown by the hold distance ``d``: ``sigma1 + d``, ``sigma2 + d``. G's long sides
are ``sigma2`` from the centre line of radius ``1/|kappa|`` and its ends ``|kappa| sigma1`` rad
from theta_0, so ``G_d`` lies about ``d`` outside G all round (exactly ``d`` on the long sides,
about ``d`` at the ends). Its Omega, ``Omega_d``, is a level-set function of the ring:
``Omega_d(r) = |kappa|`` on it, larger outside.

A point's *ring coordinate* is the arc length along the ring, from the middle of its outer
side, of the ring point with the same p-angle ``t = atan2(sgn(b)|b|^(p/2), sgn(a)|a|^(p/2))``
in ``G_d``'s normalised terms ``(a, b)`` (the parameter of
:func:`~wpfcbf_ros.core.analysis.boundary_at`). The *boundary coordinate* is the same on G's own
boundary with G's terms. A *slot* is a point of G's boundary; its *gate* is where the flow line
of grad Omega through the slot meets the ring, the point from which a robot entering under the
FCBF (which drives it down grad Omega) lands near the slot.
"""

import math
from typing import Tuple

import numpy as np

from wpfcbf_ros.core.analysis import boundary_at
from wpfcbf_ros.core.barrier import WeightedPolarBarrier

__all__ = ['EntryGeometry']

#: Points of the arc-length tables of the ring and of G's boundary.
TABLE_POINTS = 4096
#: Step (m) and most steps of the flow line traced from a slot out to the ring.
FLOW_STEP = 0.004
FLOW_STEPS = 500


def _p_angle(barrier: WeightedPolarBarrier, r: np.ndarray) -> np.ndarray:
    """Return the p-angle ``t`` in [0, 2 pi) of points r (..., 2) in ``barrier``'s terms."""
    a, b = barrier.polar_coordinates(r[..., 0], r[..., 1])
    half = barrier.p / 2.0
    t = np.arctan2(np.sign(b) * np.abs(b) ** half, np.sign(a) * np.abs(a) ** half)
    return np.mod(t, 2.0 * math.pi)


def _arc_table(barrier: WeightedPolarBarrier) -> Tuple[np.ndarray, np.ndarray]:
    """Return the p-angles and the arc lengths (m) of points round ``barrier``'s boundary."""
    t = np.linspace(0.0, 2.0 * math.pi, TABLE_POINTS)
    points = boundary_at(barrier, t)
    return t, np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(points, axis=0).T))))


class EntryGeometry:
    """
    The holding ring ``hold_distance`` outside G, and coordinates along it and along G.

    Parameters
    ----------
    barrier : WeightedPolarBarrier
        The barrier of G (its weights do not matter here).
    hold_distance : float
        How far outside G the ring lies (m), positive.

    """

    def __init__(self, barrier: WeightedPolarBarrier, hold_distance: float) -> None:
        self.barrier = barrier
        self.ring = WeightedPolarBarrier(barrier.kappa, barrier.sigma1 + hold_distance,
                                         barrier.sigma2 + hold_distance, barrier.sigma3,
                                         barrier.p)
        self._ring_t, self._ring_s = _arc_table(self.ring)
        self._g_t, self._g_s = _arc_table(barrier)
        #: Lengths of the ring and of G's boundary (m).
        self.ring_length = float(self._ring_s[-1])
        self.boundary_length = float(self._g_s[-1])
        # +1 when grad Omega_d turned by +90 degrees runs towards growing ring coordinates
        probe = boundary_at(self.ring, np.array([0.1]))
        tangent = self.ring_tangent(probe)
        ahead = self.ring_coordinate(probe + 1e-3 * tangent)
        self.orientation = 1.0 if ahead[0] > self.ring_coordinate(probe)[0] else -1.0

    def ring_coordinate(self, r: np.ndarray) -> np.ndarray:
        """Return the ring coordinate (m, in [0, ring_length)) of points r (..., 2)."""
        s = np.interp(_p_angle(self.ring, np.asarray(r, dtype=float)), self._ring_t,
                      self._ring_s)
        return np.mod(s, self.ring_length)

    def boundary_coordinate(self, r: np.ndarray) -> np.ndarray:
        """Return the coordinate (m) along G's boundary of points r (..., 2)."""
        s = np.interp(_p_angle(self.barrier, np.asarray(r, dtype=float)), self._g_t, self._g_s)
        return np.mod(s, self.boundary_length)

    def boundary_point(self, s: np.ndarray) -> np.ndarray:
        """Return the points (..., 2) of G's boundary at coordinates s (m)."""
        t = np.interp(np.mod(s, self.boundary_length), self._g_s, self._g_t)
        return boundary_at(self.barrier, t)

    def ring_tangent(self, r: np.ndarray) -> np.ndarray:
        """Return the unit tangents (..., 2) of the level sets of Omega_d at r: grad turned +90."""
        grad = self.ring.omega_gradient(r[..., 0], r[..., 1])
        norm = np.maximum(np.hypot(grad[..., 0], grad[..., 1]), 1e-12)
        return np.stack((-grad[..., 1], grad[..., 0]), axis=-1) / norm[..., None]

    def gates(self, slots: np.ndarray) -> np.ndarray:
        """
        Return where the flow lines of grad Omega through slots (k, 2) meet the ring, (k, 2).

        Traced outward in steps of ``FLOW_STEP`` along grad Omega / |grad Omega| until
        ``Omega_d >= |kappa|``, vectorised over the slots.
        """
        r = np.array(slots, dtype=float).reshape(-1, 2)
        level = self.ring.abs_kappa
        for _ in range(FLOW_STEPS):
            inside = self.ring.omega(r[:, 0], r[:, 1]) < level
            if not inside.any():
                break
            grad = self.barrier.omega_gradient(r[inside, 0], r[inside, 1])
            norm = np.maximum(np.hypot(grad[:, 0], grad[:, 1]), 1e-12)
            r[inside] += FLOW_STEP * grad / norm[:, None]
        return r

    def hold_offset(self, r: np.ndarray) -> np.ndarray:
        """
        Return the signed distance (m) of points r (..., 2) inside the ring: positive inside.

        First order: ``(|kappa| - Omega_d(r)) / |grad Omega_d(r)|``.
        """
        omega = self.ring.omega(r[..., 0], r[..., 1])
        grad = self.ring.omega_gradient(r[..., 0], r[..., 1])
        norm = np.maximum(np.hypot(grad[..., 0], grad[..., 1]), 1e-12)
        return (self.ring.abs_kappa - omega) / norm
