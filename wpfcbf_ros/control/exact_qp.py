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
safety-relaxed rung (robots already closer than the safety distance) has two more unknowns, the
FCBF slack and the slack shared by the safety rows: in ``z = (v, omega, sqrt(w_f) delta_f,
sqrt(w_s) delta_s)`` it is a minimum-norm problem in four unknowns, solved by the active-set
enumeration of :func:`~wpfcbf_ros.control.exact_nd.min_norm_nd`. No rung needs OSQP.
"""

from typing import Optional

import numpy as np

from wpfcbf_ros.constants import QpStatus
from wpfcbf_ros.control.exact2d import min_norm_2d, min_penalised_2d
from wpfcbf_ros.control.exact_nd import min_norm_nd
from wpfcbf_ros.control.ladder import FCBF_WEIGHT, named_solution, QpSolution, SAFETY_WEIGHT
from wpfcbf_ros.control.rows import RobotRows, RowKind

__all__ = ['ExactQp', 'safety_relaxed']


def safety_relaxed(a: np.ndarray, b: float, g: np.ndarray, h: np.ndarray, safety: np.ndarray,
                   fcbf_weight: float = FCBF_WEIGHT,
                   safety_weight: float = SAFETY_WEIGHT) -> QpSolution:
    """
    Solve the safety-relaxed rung exactly; ``stopped`` if even it is infeasible.

    ``min |u|^2 + w_f delta_f^2 + w_s delta_s^2`` subject to ``a u + delta_f >= b``, the rows of
    ``g u >= h`` where ``safety`` (a mask) relaxed by the one slack ``delta_s``, the other rows
    (walls, actuators) hard, and ``delta_f, delta_s >= 0`` (rung 3 of :mod:`.ladder`).
    """
    m = len(h)
    rows = np.zeros((m + 3, 4))
    rows[0, :2], rows[0, 2] = a, 1.0
    rows[1:m + 1, :2] = g
    rows[1:m + 1, 3] = safety
    rows[m + 1, 2] = rows[m + 2, 3] = 1.0
    rhs = np.concatenate(([b], h, [0.0, 0.0]))
    scale = np.array([1.0, 1.0, fcbf_weight ** -0.5, safety_weight ** -0.5])
    z = min_norm_nd(rows * scale, rhs)
    if z is None:
        return QpSolution(np.zeros(2), QpStatus.STOPPED, 0.0, 0.0, 0)
    u = z[:2]
    safety_slack = np.max(h[safety] - g[safety] @ u, initial=0.0)
    return named_solution(u, b - float(a @ u), float(safety_slack))


class ExactQp:
    """One robot's QP by enumeration; the interface of :class:`FcbfQp`."""

    def __init__(self, fcbf_weight: float = FCBF_WEIGHT,
                 safety_weight: float = SAFETY_WEIGHT) -> None:
        self._weight = fcbf_weight
        self._safety_weight = safety_weight

    def solve(self, rows: RobotRows, reference: Optional[np.ndarray] = None) -> QpSolution:
        """
        Solve down the ladder; see :meth:`FcbfQp.solve`.

        With ``reference`` (the safety filter's nominal command), the objective is
        ``|u - reference|^2``: the same ladder on the rows in ``u - reference``
        (:meth:`~wpfcbf_ros.control.rows.RobotRows.shifted`), its answer shifted back and held
        within the actuator rows as the safety-relaxed rung's is; ``stopped`` is a zero command.
        """
        if reference is None:
            return self._ladder(rows)
        solution = self._ladder(rows.shifted(reference))
        if solution.status == QpStatus.STOPPED:
            return solution                    # a zero command, never the nominal
        return _within_actuators(solution._replace(u=solution.u + reference),
                                 rows.select(RowKind.ACTUATOR))

    def _ladder(self, rows: RobotRows) -> QpSolution:
        """Solve ``min |u|^2`` over ``rows`` down the ladder."""
        u = min_norm_2d(rows.g, rows.h)
        if u is not None:
            return QpSolution(u, QpStatus.OPTIMAL, 0.0, 0.0, 0)
        fcbf = rows.select(RowKind.FCBF)
        a, b = fcbf.g[0], float(fcbf.h[0])
        rest = rows.without(RowKind.FCBF)
        u = min_penalised_2d(a, b, self._weight, rest.g, rest.h)
        if u is not None:
            return QpSolution(u, QpStatus.FCBF_RELAXED, max(0.0, b - float(a @ u)), 0.0, 0)
        solution = safety_relaxed(a, b, rest.g, rest.h, rest.mask(RowKind.SAFETY),
                                  self._weight, self._safety_weight)
        return _within_actuators(solution, rows.select(RowKind.ACTUATOR))


def _within_actuators(solution: QpSolution, actuators: RobotRows) -> QpSolution:
    """
    Return ``solution`` with its command scaled into the actuator rows if it is a hair outside.

    The enumeration in four unknowns holds the rows to its feasibility tolerance (a few 1e-12 of
    a command seen outside the limits), as OSQP's answers are (:meth:`FcbfQp._accept`).
    The actuator rows are ``g u >= h`` with ``h < 0``: a ratio ``g u / h`` above 1 is outside.
    """
    over = float(np.max((actuators.g @ solution.u) / actuators.h))
    if over <= 1.0:
        return solution
    return solution._replace(u=solution.u / (over * (1.0 + 1e-12)))
