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
Exact minimum-norm QP in two unknowns, by enumeration of active sets.

``min |u|^2 subject to G u >= h`` with ``u`` in R^2: a strictly convex problem whose optimum has
at most two active rows, so it is one of: ``0``, the projection of 0 onto one row's line, or the
intersection of two rows' lines. The feasible candidate of least norm is the optimum; none
feasible means the problem is infeasible. Used to verify and repair OSQP's answers.
"""

from typing import Optional

import numpy as np

__all__ = ['min_norm_2d', 'one_sided']


def one_sided(a: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """Rewrite ``lower <= a u <= upper`` (infinite bounds allowed) as ``G u >= h``."""
    lo = np.isfinite(lower)
    hi = np.isfinite(upper)
    g = np.concatenate((a[lo], -a[hi]))
    h = np.concatenate((lower[lo], -upper[hi]))
    return g, h


def min_norm_2d(g: np.ndarray, h: np.ndarray, tol: float = 1e-9) -> Optional[np.ndarray]:
    """
    Return the optimum of ``min |u|^2 s.t. g u >= h`` (g: (m, 2)), or None if infeasible.

    Rows with ``|g_k| <= 1e-12`` only test feasibility. A candidate is feasible when every row
    holds to ``tol`` (absolute, scaled by the row norm).
    """
    norms = np.hypot(g[:, 0], g[:, 1])
    live = norms > 1e-12
    if np.any(~live & (h > tol)):
        return None
    g, h, norms = g[live], h[live], norms[live]
    if not np.any(h > tol * norms):
        return np.zeros(2)
    singles = g * (h / norms**2)[:, None]
    i, j = np.triu_indices(len(h), k=1)
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > 1e-12 * norms[i] * norms[j]
    i, j, det = i[ok], j[ok], det[ok]
    pairs = np.stack(((h[i] * g[j, 1] - h[j] * g[i, 1]) / det,
                      (g[i, 0] * h[j] - g[j, 0] * h[i]) / det), axis=-1)
    candidates = np.concatenate((singles, pairs))
    slack = candidates @ g.T - h
    feasible = np.all(slack >= -tol * np.maximum(norms, 1.0), axis=1)
    if not np.any(feasible):
        return None
    candidates = candidates[feasible]
    return candidates[np.argmin(np.einsum('ij,ij->i', candidates, candidates))]
