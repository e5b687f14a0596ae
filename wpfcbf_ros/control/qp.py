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
The per-robot QP on OSQP, with its relaxation ladder.

Decision ``z = (v, omega, delta_f, delta_s)``: the command and two slacks, minimising
``v^2 + omega^2 + w_f delta_f^2 + w_s delta_s^2``. ``delta_f`` relaxes the FCBF row and
``delta_s`` every safety row; rows with a slack pinned to ``[0, 0]`` are hard. The rungs are

1. ``optimal``: every row hard;
2. ``fcbf_relaxed``: ``delta_f >= 0``; safety, wall and actuator rows hard;
3. ``safety_relaxed``: ``delta_f, delta_s >= 0``; wall and actuator rows hard;
4. ``stopped``: zero command.

The problem is set up once with a dense, fully stored constraint matrix (zeros stored
explicitly, absent neighbours as zero rows with infinite bounds) and then only updated in place
(``Ax``, ``l``, ``u``) and warm started. Every answer is checked against its rows before use: OSQP
reports infeasibility with huge iterates rather than NaN. When the all-hard rung does not end
cleanly (solved and polished), its answer is repaired by the exact two-unknown solver of
:mod:`wpfcbf_ros.control.exact2d`, so an ``optimal`` answer is the true optimum.
"""

import signal
from typing import Dict, List, Optional, Tuple

import numpy as np
import osqp
from scipy import sparse

from wpfcbf_ros.constants import QpStatus, ROW_TOLERANCE
from wpfcbf_ros.control.exact2d import min_norm_2d, one_sided
from wpfcbf_ros.control.ladder import FCBF_WEIGHT, named_solution, QpSolution, SAFETY_WEIGHT
from wpfcbf_ros.control.rows import FAMILIES, RobotRows, RowKind

__all__ = ['FcbfQp']

#: OSQP statuses whose iterate may still be usable: it is kept only if its rows verify.
_USABLE = (osqp.SolverStatus.OSQP_SOLVED, osqp.SolverStatus.OSQP_SOLVED_INACCURATE,
           osqp.SolverStatus.OSQP_MAX_ITER_REACHED)

#: The decision's column of the slack that relaxes each relaxed kind's rows.
_SLACK_COLUMN = {RowKind.FCBF: 2, RowKind.SAFETY: 3}

#: Runs of rows: ``(stored, given)`` slices of the same length.
_Runs = List[Tuple[slice, slice]]

#: Rows stored per kind at first: the FCBF row, four walls and two two-sided actuator rows;
#: the safety rows take the capacity, and any kind grows when it has more rows.
_INITIAL = {RowKind.FCBF: 1, RowKind.WALL: 4, RowKind.ACTUATOR: 2}


class FcbfQp:
    """
    One robot's QP, built once and updated in place.

    Parameters
    ----------
    capacity : int
        Neighbour rows stored; grows (with one new setup) when more neighbours are in range.
    fcbf_weight, safety_weight : float
        Penalties ``w_f`` and ``w_s`` of the slacks (``w_s >> w_f``).

    """

    def __init__(self, capacity: int = 8, fcbf_weight: float = FCBF_WEIGHT,
                 safety_weight: float = SAFETY_WEIGHT) -> None:
        self._weights = (fcbf_weight, safety_weight)
        self._setup({**_INITIAL, RowKind.SAFETY: max(1, int(capacity))})

    @property
    def capacity(self) -> int:
        """Return the number of neighbour rows in the stored pattern."""
        return self._capacity[RowKind.SAFETY]

    def _setup(self, capacity: Dict[RowKind, int]) -> None:
        """Lay out a block of rows per kind, in the kinds' order, then the two slack rows."""
        self._capacity = capacity
        self._placements: Dict[Tuple[int, ...], Tuple[_Runs, _Runs, List[slice]]] = {}
        self._blocks: Dict[RowKind, slice] = {}
        start = 0
        for kind in sorted(capacity):
            self._blocks[kind] = slice(start, start + capacity[kind])
            start += capacity[kind]
        m = start + 2
        self._a = np.zeros((m, 4))
        self._lower = np.full(m, -np.inf)
        self._upper = np.full(m, np.inf)
        for kind, column in _SLACK_COLUMN.items():
            self._a[self._blocks[kind], column] = 1.0     # relaxed rows carry their slack
        self._slack_f_row = m - 2
        self._slack_s_row = m - 1
        self._a[self._slack_f_row, 2] = 1.0
        self._a[self._slack_s_row, 3] = 1.0
        self._actuators = self._blocks[RowKind.ACTUATOR]
        # Column-major data of the dense matrix: every entry stored, zeros included.
        a_csc = sparse.csc_matrix((self._a.T.ravel(), np.tile(np.arange(m), 4),
                                   np.arange(0, 4 * m + 1, m)), shape=(m, 4))
        w_f, w_s = self._weights
        p = sparse.csc_matrix(np.diag([2.0, 2.0, 2.0 * w_f, 2.0 * w_s]))
        self._solver = osqp.OSQP()
        self._lower[self._slack_f_row:] = 0.0
        self._upper[self._slack_f_row:] = 0.0
        self._reference = np.zeros(2)
        self._solver.setup(p, np.zeros(4), a_csc, self._lower, self._upper, verbose=False,
                           eps_abs=1e-9, eps_rel=1e-9, polishing=True, max_iter=20000,
                           warm_starting=True)

    def solve(self, rows: RobotRows, reference: Optional[np.ndarray] = None) -> QpSolution:
        """
        Solve down the ladder and return the first answer whose rows hold.

        ``rows`` are one robot's rows (:class:`~wpfcbf_ros.control.rows.RobotRows`); a kind
        with more rows than its capacity (the neighbours, typically) rebuilds the problem larger.
        With ``reference`` (the safety filter's nominal command) the objective is
        ``|u - reference|^2``: its linear term ``-2 reference . u`` is set in place.
        """
        self._set_reference(np.zeros(2) if reference is None else reference)
        below, above, unused = self._placement(rows)
        a, lower, upper = self._a, self._lower, self._upper
        for dst, src in below:
            a[dst, :2], lower[dst] = rows.g[src], rows.h[src]
        for dst, src in above:
            upper[dst] = -rows.h[src]
        for dst in unused:
            a[dst, :2], lower[dst] = 0.0, -np.inf
        iterations = 0
        for rung in range(3):
            upper[self._slack_f_row] = 0.0 if rung == 0 else np.inf
            upper[self._slack_s_row] = np.inf if rung == 2 else 0.0
            if rung == 0:
                self._solver.update(Ax=a.T.ravel(), l=lower, u=upper)
            else:
                self._solver.update(l=lower, u=upper)
            result = self._solver.solve(raise_error=False)
            iterations += int(result.info.iter)
            if result.info.status_val == osqp.SolverStatus.OSQP_SIGINT:
                # OSQP takes SIGINT over while it solves: hand it back to the process.
                signal.raise_signal(signal.SIGINT)
                break
            clean = (result.info.status_val == osqp.SolverStatus.OSQP_SOLVED
                     and result.info.status_polish == 1)
            if rung == 0 and not clean:
                repaired = self._exact_hard_solution()
                if repaired is not None:
                    return self._solution(repaired, iterations)
                continue
            if result.info.status_val in _USABLE:
                z = self._accept(np.asarray(result.x, dtype=float))
                if z is not None:
                    return self._solution(z, iterations)
        return QpSolution(np.zeros(2), QpStatus.STOPPED, 0.0, 0.0, iterations)

    def _set_reference(self, reference: np.ndarray) -> None:
        """Make the objective ``|u - reference|^2`` (up to a constant), if it is not already."""
        if not np.array_equal(reference, self._reference):
            self._reference = np.array(reference, dtype=float)
            self._solver.update(q=np.concatenate((-2.0 * self._reference, [0.0, 0.0])))

    def _placement(self, rows: RobotRows) -> Tuple[_Runs, _Runs, List[slice]]:
        """
        Return where ``rows`` go in the stored problem, by runs of consecutive rows.

        ``(below, above, unused)``: ``(stored, given)`` slices of the rows bounding from below
        (each family's block, the given rows first) and of the rows bounding from above (a
        two-sided family's, whose bounds are their negated right-hand sides), and the stored
        rows left unused. A family with more rows than its block first rebuilds the problem
        larger. Cached per ``rows.ends``: the same neighbour count comes back step after step.
        """
        placement = self._placements.get(rows.ends)
        if placement is not None:
            return placement
        sides = {kind: rows.sides(kind) for kind in FAMILIES}
        counts = {kind: low.stop - low.start for kind, (low, _) in sides.items()}
        over = {kind: max(2 * self._capacity.get(kind, 0), count)
                for kind, count in counts.items() if count > self._capacity.get(kind, 0)}
        if over:
            self._setup({**self._capacity, **over})
        below, above, unused = [], [], []
        for kind, block in self._blocks.items():
            low, high = sides[kind]
            stored = slice(block.start, block.start + counts[kind])
            below.append((stored, low))
            if high is not None:
                above.append((stored, high))
            if stored.stop < block.stop:
                unused.append(slice(stored.stop, block.stop))
        placement = _merged(below), above, unused
        self._placements[rows.ends] = placement
        return placement

    @staticmethod
    def _solution(z: np.ndarray, iterations: int) -> QpSolution:
        """Name the answer by the slacks it uses (:func:`~.ladder.named_solution`)."""
        return named_solution(z[:2], z[2], z[3], iterations)

    def _exact_hard_solution(self) -> Optional[np.ndarray]:
        """Exact optimum of the all-hard rung (slacks zero), or None if it is infeasible."""
        rows = slice(0, self._slack_f_row)
        g, h = one_sided(self._a[rows, :2], self._lower[rows], self._upper[rows])
        w = min_norm_2d(g, h - g @ self._reference)
        return None if w is None else \
            self._accept(np.concatenate((w + self._reference, [0.0, 0.0])))

    def _accept(self, z: np.ndarray) -> Optional[np.ndarray]:
        """Return z with actuator rows repaired, or None if a row fails its tolerance."""
        if not np.isfinite(z).all():
            return None
        act = self._a[self._actuators, :2] @ z[:2]
        limit = self._upper[self._actuators]
        over = (np.abs(act) / limit).max()
        if over > 1.0:
            if over > 1.0 + ROW_TOLERANCE:
                return None
            z = z.copy()
            z[:2] /= over * (1.0 + 1e-12)
        values = self._a @ z
        if (values < self._lower - ROW_TOLERANCE).any() or \
                (values > self._upper + ROW_TOLERANCE).any():
            return None
        return z


def _merged(runs: _Runs) -> _Runs:
    """Join ``(stored, given)`` runs that continue each other in both, dropping empty ones."""
    out: _Runs = []
    for stored, given in runs:
        if stored.stop == stored.start:
            continue
        if out and out[-1][0].stop == stored.start and out[-1][1].stop == given.start:
            last_stored, last_given = out.pop()
            out.append((slice(last_stored.start, stored.stop),
                        slice(last_given.start, given.stop)))
        else:
            out.append((stored, given))
    return out
