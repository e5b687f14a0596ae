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
The per-robot QP solved exactly (``qp.solver: exact``): the same ladder as :class:`FcbfQp`.

The command has two unknowns, so the all-hard rung is solved by active-set enumeration
(:func:`~wpfcbf_ros.control.exact2d.min_norm_2d`) and the FCBF-relaxed rung by the same after a
change of variables (:func:`~wpfcbf_ros.control.exact2d.min_penalised_2d`). The rare
safety-relaxed rung (robots already closer than the safety distance) has a third unknown shared
by the safety rows and is handed to OSQP.
"""

from typing import Optional, Tuple

import numpy as np

from wpfcbf_ros.control.exact2d import min_norm_2d, min_penalised_2d
from wpfcbf_ros.control.qp import FCBF_WEIGHT, FcbfQp, QpSolution, Rows

__all__ = ['ExactQp', 'stack_rows']


def stack_rows(safety: Rows, walls: Optional[Rows],
               actuators: Tuple[np.ndarray, np.ndarray, np.ndarray]) -> Rows:
    """Return the safety, wall and actuator rows as one-sided ``g u >= h`` (all but FCBF)."""
    act_rows, act_lower, act_upper = actuators
    parts = [safety[0], act_rows, -act_rows]
    rhs = [safety[1], act_lower, -act_upper]
    if walls is not None:
        parts.append(walls[0])
        rhs.append(walls[1])
    return np.concatenate(parts), np.concatenate(rhs)


class ExactQp:
    """One robot's QP by enumeration; the interface of :class:`FcbfQp`."""

    def __init__(self, fcbf_weight: float = FCBF_WEIGHT) -> None:
        self._weight = fcbf_weight
        self._fallback: Optional[FcbfQp] = None

    def solve(self, fcbf: Tuple[np.ndarray, float], safety: Rows, walls: Optional[Rows],
              actuators: Tuple[np.ndarray, np.ndarray, np.ndarray]) -> QpSolution:
        """Solve down the ladder; see :meth:`FcbfQp.solve` for the arguments."""
        g, h = stack_rows(safety, walls, actuators)
        a, b = np.asarray(fcbf[0], dtype=float), float(fcbf[1])
        u = min_norm_2d(np.concatenate((a[None, :], g)), np.concatenate(([b], h)))
        if u is not None:
            return QpSolution(u, 'optimal', 0.0, 0.0, 0)
        u = min_penalised_2d(a, b, self._weight, g, h)
        if u is not None:
            return QpSolution(u, 'fcbf_relaxed', max(0.0, b - float(a @ u)), 0.0, 0)
        if self._fallback is None:
            self._fallback = FcbfQp(capacity=max(4, len(safety[1])))
        return self._fallback.solve(fcbf, safety, walls, actuators)
