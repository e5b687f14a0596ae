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
The relaxation ladder, shared by every QP backend: penalties and answers.

The rungs, by the rows they relax (:class:`~wpfcbf_ros.control.rows.RowKind`):

1. ``optimal``: every row hard;
2. ``fcbf_relaxed``: the FCBF row relaxed by a slack ``delta_f >= 0`` penalised by
   ``FCBF_WEIGHT delta_f^2``; every other row hard;
3. ``safety_relaxed``: the safety rows relaxed as well, by one shared slack ``delta_s >= 0``
   penalised by ``SAFETY_WEIGHT delta_s^2``;
4. ``stopped``: zero command.

Rows of any other kind are hard on every rung. No solver is imported here, so the exact backend
(``qp.solver: exact``) runs without OSQP.
"""

from typing import NamedTuple

import numpy as np

from wpfcbf_ros.constants import QpStatus, ROW_TOLERANCE

__all__ = ['FCBF_WEIGHT', 'SAFETY_WEIGHT', 'QpSolution', 'named_solution', 'row_slack']

#: Penalties of the FCBF slack and of the (much heavier) safety slack.
FCBF_WEIGHT = 1e4
SAFETY_WEIGHT = 1e8


class QpSolution(NamedTuple):
    """An answer of the QP: command, status, slacks and solver iterations."""

    u: np.ndarray
    status: QpStatus
    fcbf_slack: float
    safety_slack: float
    iterations: int


def named_solution(u: np.ndarray, fcbf_slack: float, safety_slack: float,
                   iterations: int = 0) -> QpSolution:
    """
    Return the answer named by the slacks it uses.

    A relaxed problem whose optimum has zero slack is feasible for the harder problem, and its
    optimum there too, so the status says what was relaxed, not which rung ran.
    """
    fcbf_slack = max(0.0, float(fcbf_slack))
    safety_slack = max(0.0, float(safety_slack))
    if safety_slack > ROW_TOLERANCE:
        status = QpStatus.SAFETY_RELAXED
    elif fcbf_slack > ROW_TOLERANCE:
        status = QpStatus.FCBF_RELAXED
    else:
        status = QpStatus.OPTIMAL
    return QpSolution(u, status, fcbf_slack, safety_slack, iterations)


def row_slack(a: np.ndarray, b: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Return each robot's slack of its soft row ``a u >= b`` at ``u``: ``max(0, b - a u)``."""
    return np.maximum(0.0, b - np.einsum('nd,nd->n', a, u))
