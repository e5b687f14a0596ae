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
The baseline our users would otherwise pick: a centralised single-integrator barrier certificate.

Written from its description (the Robotarium simulator's certificate): one cvxopt QP over all
2N velocities per step, ``min |u - u_nominal|^2`` subject to, for every pair,
``-2 (x_i - x_j)^T (u_i - u_j) <= gamma h^3`` with ``h = |x_i - x_j|^2 - r^2`` (gamma 100,
r = 0.15 m + 2 x 0.05 m), and an 8-sided speed polygon of 0.2 m/s per robot; cvxopt with
``reltol`` and ``feastol`` 1e-2 and 50 iterations (passed per call, not set process-wide), the
matrices rebuilt in Python loops at every call.
"""

import math

import numpy as np

__all__ = ['centralised_certificate']

GAMMA = 100.0
SAFETY_RADIUS = 0.15 + 2 * 0.05
SPEED = 0.2
POLYGON = [(math.cos(2 * math.pi * k / 8), math.sin(2 * math.pi * k / 8)) for k in range(8)]
OPTIONS = {'show_progress': False, 'reltol': 1e-2, 'feastol': 1e-2, 'maxiters': 50}


def centralised_certificate(positions: np.ndarray, nominal: np.ndarray) -> np.ndarray:
    """Return safe single-integrator velocities (N, 2) closest to ``nominal`` (N, 2)."""
    from cvxopt import matrix, solvers  # noqa: PLC0415  (optional: the bench extra)

    n = len(positions)
    rows, rhs = [], []
    for i in range(n - 1):
        for j in range(i + 1, n):
            d = positions[i] - positions[j]
            h = float(d @ d) - SAFETY_RADIUS**2
            row = [0.0] * (2 * n)
            row[2 * i], row[2 * i + 1] = -2.0 * d[0], -2.0 * d[1]
            row[2 * j], row[2 * j + 1] = 2.0 * d[0], 2.0 * d[1]
            rows.append(row)
            rhs.append(GAMMA * h**3)
    for i in range(n):
        for cx, cy in POLYGON:
            row = [0.0] * (2 * n)
            row[2 * i], row[2 * i + 1] = cx, cy
            rows.append(row)
            rhs.append(SPEED)
    p = matrix(2.0 * np.eye(2 * n))
    q = matrix(-2.0 * nominal.reshape(-1))
    g = matrix(np.array(rows))
    h = matrix(np.array(rhs))
    solution = solvers.qp(p, q, g, h, options=OPTIONS)
    return np.array(solution['x']).reshape(n, 2)
