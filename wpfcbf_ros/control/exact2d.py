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
intersection of two rows' lines. Candidates are tried in that order, which stops early:

- a feasible projection onto the line of a row violated at 0 is the optimum (it minimises the
  norm over that row's half-plane, a superset of the feasible set);
- a two-row optimum ``u = l_i g_i + l_j g_j`` has ``|u|^2 = l_i h_i + l_j h_j > 0``, so one of its
  rows is violated at 0: only such pairs are formed.

The feasible candidate of least norm is the optimum; none feasible means infeasible.
"""

import functools
import itertools
from typing import List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from wpfcbf_ros.constants import FEASIBILITY_TOLERANCE, PARALLEL

__all__ = ['JOINT_ROBOTS', 'Answer', 'PenalisedRows', 'Problem', 'SoftTracking', 'joins',
           'min_norm_2d', 'min_norm_2d_batch', 'min_norm_2d_by_row', 'min_norm_2d_joint',
           'min_penalised_2d', 'min_penalised_2d_batch', 'min_penalised_2d_by_row',
           'min_tracking_soft_2d_batch', 'one_sided']

#: A set of :func:`min_norm_2d_by_row` problems: its rows ``(g0, g1, h)``, each (m, n).
Problem = Tuple[np.ndarray, np.ndarray, np.ndarray]
#: Their answers: ``u`` (n, 2) and ``feasible`` (n,).
Answer = Tuple[np.ndarray, np.ndarray]


def one_sided(a: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """Rewrite ``lower <= a u <= upper`` (infinite bounds allowed) as ``G u >= h``."""
    lo = np.isfinite(lower)
    hi = np.isfinite(upper)
    g = np.concatenate((a[lo], -a[hi]))
    h = np.concatenate((lower[lo], -upper[hi]))
    return g, h


def min_norm_2d(g: np.ndarray, h: np.ndarray,
                tol: float = FEASIBILITY_TOLERANCE) -> Optional[np.ndarray]:
    """
    Return the optimum of ``min |u|^2 s.t. g u >= h`` (g: (m, 2)), or None if infeasible.

    Rows with ``|g_k| <= PARALLEL`` only test feasibility. A candidate is feasible when every row
    holds to ``tol`` (absolute, scaled by the row norm).
    """
    norms = np.hypot(g[:, 0], g[:, 1])
    live = norms > PARALLEL
    if not live.all():
        if (h[~live] > tol).any():
            return None
        g, h, norms = g[live], h[live], norms[live]
    violated = (h > tol * norms).nonzero()[0]
    if violated.size == 0:
        return np.zeros(2)
    margin = -tol * np.maximum(norms, 1.0)
    singles = g[violated] * (h[violated] / norms[violated] ** 2)[:, None]
    ok = (singles @ g.T - h >= margin).all(axis=1)
    if ok.any():
        return singles[ok.argmax()]
    i = np.repeat(violated, len(h))
    j = np.tile(np.arange(len(h)), len(violated))
    keep = (i != j) & ~((j < i) & np.isin(j, violated))      # each pair once
    i, j = i[keep], j[keep]
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > PARALLEL * norms[i] * norms[j]
    i, j, det = i[ok], j[ok], det[ok]
    pairs = np.stack(((h[i] * g[j, 1] - h[j] * g[i, 1]) / det,
                      (g[i, 0] * h[j] - g[j, 0] * h[i]) / det), axis=-1)
    feasible = (pairs @ g.T - h >= margin).all(axis=1)
    if not feasible.any():
        return None
    pairs = pairs[feasible]
    return pairs[np.argmin(np.einsum('ij,ij->i', pairs, pairs))]


def min_penalised_2d(a: np.ndarray, b: float, weight: float, g: np.ndarray, h: np.ndarray,
                     tol: float = FEASIBILITY_TOLERANCE) -> Optional[np.ndarray]:
    """
    Return the optimum of ``min |u|^2 + weight (b - a u)^2 s.t. g u >= h``, or None.

    The FCBF-relaxed rung once the hard problem is infeasible: then the relaxed row is active
    with a positive slack ``delta = b - a u``. With ``Q = I + w a a^T = L L^T`` and the
    unconstrained optimum ``u* = w b a / (1 + w |a|^2)``, ``z = L^T (u - u*)`` turns the problem
    into :func:`min_norm_2d` in z.
    """
    w = weight
    u_star = (w * b / (1.0 + w * (a @ a))) * a
    q11, q12, q22 = 1.0 + w * a[0] ** 2, w * a[0] * a[1], 1.0 + w * a[1] ** 2
    l11 = np.sqrt(q11)
    l21 = q12 / l11
    l22 = np.sqrt(q22 - l21**2)
    m = np.array([[1.0 / l11, -l21 / (l11 * l22)], [0.0, 1.0 / l22]])   # L^-T
    z = min_norm_2d(g @ m, h - g @ u_star, tol)
    return None if z is None else u_star + m @ z


#: The most robots :func:`min_norm_2d_joint` solves in one call; more are solved set by set (the
#: same answers), where the work per robot outweighs the work per stage.
JOINT_ROBOTS = 256

#: Robots solved together in the last, exhaustive pair stage of :func:`min_norm_2d_batch`.
PAIR_CHUNK = 256


class _Rows(NamedTuple):
    """Many robots' rows by component, (m, n): ``g0 u0 + g1 u1 >= h``, and their test data."""

    g0: np.ndarray
    g1: np.ndarray
    h: np.ndarray
    scale: np.ndarray
    violated: np.ndarray
    margin: np.ndarray

    def take(self, robots: np.ndarray) -> '_Rows':
        """Return the rows of ``robots`` (k,), repeats allowed."""
        return _Rows(*(a[:, robots] for a in self))

    def subset(self, robots: np.ndarray) -> '_Rows':
        """Return the rows of sorted, distinct ``robots``; uncopied when that is every robot."""
        return self if robots.size == self.h.shape[1] else self.take(robots)


def min_norm_2d_batch(g: np.ndarray, h: np.ndarray,
                      tol: float = FEASIBILITY_TOLERANCE) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve :func:`min_norm_2d` for many robots at once: ``g`` (n, m, 2), ``h`` (n, m).

    :func:`min_norm_2d_by_row` on the same rows (which see).
    """
    return min_norm_2d_by_row(np.ascontiguousarray(g[..., 0].T),
                              np.ascontiguousarray(g[..., 1].T), np.ascontiguousarray(h.T), tol)


def min_norm_2d_by_row(g0: np.ndarray, g1: np.ndarray, h: np.ndarray,
                       tol: float = FEASIBILITY_TOLERANCE) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve :func:`min_norm_2d` for many robots, row k of robot r being ``g0[k, r] u0 + ...``.

    ``g0``, ``g1``, ``h`` are (m, n): the robots along the last axis, so that every operation
    runs along the long axis. Rows with ``g = 0`` and ``h < 0`` pad robots with fewer rows.
    The same staged enumeration: robots whose rows all hold at 0; then the projection onto
    each robot's most violated row (``max h_k / |g_k|`` is a lower bound on ``|u|``, so when
    that projection is feasible it is the optimum); then the projections onto the other
    violated rows that this bound leaves possible; then the pairs of each robot's two most
    violated rows with every row, and then all pairs, each pair a candidate only with
    non-negative KKT multipliers (``u = l_i g_i + l_j g_j``, ``l >= 0``: a feasible one is
    optimal), so that feasibility is checked for few candidates; last, for robots still
    unsolved (in practice the infeasible ones), every pair, in chunks of ``PAIR_CHUNK``
    robots. Returns ``u`` (n, 2) and ``feasible`` (n,); ``u`` is 0 where infeasible.
    """
    m, n = h.shape
    norms = np.hypot(g0, g1)
    live = norms > PARALLEL
    infeasible = (~live & (h > tol)).any(axis=0)
    rows = _Rows(g0, g1, h, np.where(live, norms, 1.0), live & (h > tol * norms),
                 -tol * np.maximum(norms, 1.0))
    u = np.zeros((n, 2))
    solved = ~rows.violated.any(axis=0) & ~infeasible
    rest = (~solved & ~infeasible).nonzero()[0]
    if rest.size:
        worst = _solve_singles(rest, rows, tol, u, solved)
        rest, worst = _unsolved(rest, worst, solved)
    if rest.size and m > 2:
        _solve_worst_pairs(rest, worst, rows, tol, u, solved)
        rest, worst = _unsolved(rest, worst, solved)
    if rest.size and m > 2:
        i, j = _row_pairs(m)
        _solve_all_pairs(rest, worst, i, j, rows, tol, u, solved)
        rest = rest[~solved[rest]]
    if rest.size:
        _solve_exhaustive(rest, rows, u, solved)
    return u, solved


def _unsolved(rest: np.ndarray, worst: np.ndarray,
              solved: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Return the robots of ``rest`` still unsolved and their most violated rows ``worst``."""
    left = ~solved[rest]                       # a stage solves robots of rest only
    return rest[left], worst[left]


def _solve_singles(rest: np.ndarray, rows: _Rows, tol: float, u: np.ndarray,
                   solved: np.ndarray) -> np.ndarray:
    """
    Projections of 0 onto single rows of robots ``rest``; ``u`` and ``solved`` in place.

    First onto each robot's most violated row: a feasible one is the optimum. The projection
    onto row k has norm ratio_k, so it breaks the worst row w by at least
    ``|g_w| (ratio_w - ratio_k)``: only rows within the tolerance of w are tried next.
    Returns each robot's most violated row (the first of them on a tie), for the later stages.
    """
    own = rows.subset(rest)
    ratio = np.where(own.violated, own.h / own.scale, -np.inf)
    worst = ratio.argmax(axis=0)
    r = np.arange(rest.size)
    gn = own.scale[worst, r]
    factor = own.h[worst, r] / gn**2
    c0, c1 = own.g0[worst, r] * factor, own.g1[worst, r] * factor
    ok = (own.g0 * c0 + own.g1 * c1 - own.h >= own.margin).all(axis=0)
    u[rest[ok], 0], u[rest[ok], 1] = c0[ok], c1[ok]
    solved[rest[ok]] = True
    left = (~ok).nonzero()[0]
    if not left.size:
        return worst
    gn = gn[left]
    gap = gn * (ratio[worst[left], left] - ratio[:, left])
    near = own.violated[:, left] & (gap <= 2.0 * tol * np.maximum(gn, 1.0))
    near[worst[left], np.arange(left.size)] = False            # tried just above
    row, robot = near.nonzero()
    if row.size:
        robot = left[robot]
        factor = own.h[row, robot] / own.scale[row, robot] ** 2
        _take_first(rest[robot], own.g0[row, robot] * factor, own.g1[row, robot] * factor,
                    rows, u, solved)
    return worst


def _solve_worst_pairs(rest: np.ndarray, worst: np.ndarray, rows: _Rows, tol: float,
                       u: np.ndarray, solved: np.ndarray) -> None:
    """
    Pairs of each robot's two most violated rows with every row; the first feasible one.

    ``worst`` (r,) is the most violated row of each robot of ``rest``.

    The candidates are in the order of the robot's first, then second most violated row, each
    with rows 0 to m - 1; only pairs whose first row is violated at 0 are candidates.
    """
    own = rows.subset(rest)
    order = np.where(own.violated, -own.h / own.scale, np.inf).argsort(axis=0)[:2]
    r = np.arange(rest.size)
    first = tuple(a[order, r][:, None] for a in own)               # (2, 1, r)
    robot, c0, c1 = _pair_candidates(first, own, first[4], _worst_row(own, worst), tol)
    _take_first(rest[robot], c0, c1, rows, u, solved)


def _solve_all_pairs(rest: np.ndarray, worst: np.ndarray, i: np.ndarray, j: np.ndarray,
                     rows: _Rows, tol: float, u: np.ndarray, solved: np.ndarray) -> None:
    """
    Pairs ``i``, ``j`` (P,) of every robot ``rest``, one row violated; the least norm one.

    ``worst`` (r,) is the most violated row of each robot of ``rest``.
    """
    own = rows.subset(rest)
    first = tuple(a[i] for a in own)
    other = tuple(a[j] for a in own)
    robot, c0, c1 = _pair_candidates(first, other, first[4] | other[4], _worst_row(own, worst),
                                     tol)
    _take_first(rest[robot], c0, c1, rows, u, solved, key=c0 * c0 + c1 * c1)


def _worst_row(own: _Rows, worst: np.ndarray) -> Tuple[np.ndarray, ...]:
    """Return g0, g1, h and the margin (r,) of each robot's most violated row ``worst`` (r,)."""
    r = np.arange(len(worst))
    return tuple(a[worst, r] for a in (own.g0, own.g1, own.h, own.margin))


def _pair_candidates(first: Tuple[np.ndarray, ...], other: Tuple[np.ndarray, ...],
                     covered: np.ndarray, worst: Tuple[np.ndarray, ...], tol: float):
    """
    Intersections of rows ``first`` and ``other`` (``_Rows`` fields, broadcasting), KKT-checked.

    The robots are on the last axis. Candidates are the pairs ``covered`` with non-negative
    multipliers that hold the robot's most violated row ``worst``. Returns their robots and
    components in C order: each robot's candidates in the C order of the other axes.
    """
    gi0, gi1, hi, si = first[:4]
    gj0, gj1, hj, sj = other[:4]
    det = gi0 * gj1 - gi1 * gj0
    valid = (np.abs(det) > PARALLEL * si * sj) & covered
    det = np.where(valid, det, 1.0)
    c0 = (hi * gj1 - hj * gi1) / det
    c1 = (gi0 * hj - gj0 * hi) / det
    lam_i = (c0 * gj1 - c1 * gj0) / det
    lam_j = (gi0 * c1 - gi1 * c0) / det
    gw0, gw1, hw, mw = worst
    holds = c0 * gw0 + c1 * gw1 - hw >= mw
    keep = valid & (lam_i >= -tol) & (lam_j >= -tol) & holds
    return keep.nonzero()[-1], c0[keep], c1[keep]


def _take_first(robot: np.ndarray, c0: np.ndarray, c1: np.ndarray, rows: _Rows, u: np.ndarray,
                solved: np.ndarray, key: Optional[np.ndarray] = None) -> None:
    """
    Give each robot its first feasible candidate ``(c0, c1)`` (k,) of ``robot`` (k,).

    A robot's candidates come in its order (others' may be interleaved). With ``key`` (k,),
    the feasible candidate of least key (the first of them on a tie). ``u`` and ``solved`` are
    updated in place.
    """
    if not robot.size:
        return
    g0, g1, h, margin = (a[:, robot] for a in (rows.g0, rows.g1, rows.h, rows.margin))
    ok = (g0 * c0 + g1 * c1 - h >= margin).all(axis=0).nonzero()[0]
    if not ok.size:
        return
    if key is not None:
        ok = ok[np.lexsort((ok, key[ok]))]
    mine = robot[ok]
    at = np.full(len(solved), len(ok))
    np.minimum.at(at, mine, np.arange(len(ok)))          # each robot's first in that order
    first = ok[at[at < len(ok)]]
    u[robot[first], 0], u[robot[first], 1] = c0[first], c1[first]
    solved[robot[first]] = True


def _solve_exhaustive(rest: np.ndarray, rows: _Rows, u: np.ndarray, solved: np.ndarray) -> None:
    """Every pair of robots ``rest``, in chunks of ``PAIR_CHUNK``: the least norm feasible one."""
    i, j = _row_pairs(rows.h.shape[0])
    for start in range(0, rest.size, PAIR_CHUNK):
        chunk = rest[start:start + PAIR_CHUNK]
        own = rows.take(chunk)
        gs = np.stack((own.g0.T, own.g1.T), axis=-1)
        hs, ns, vs, ms = own.h.T, own.scale.T, own.violated.T, own.margin.T
        det = gs[:, i, 0] * gs[:, j, 1] - gs[:, i, 1] * gs[:, j, 0]
        valid = (np.abs(det) > PARALLEL * ns[:, i] * ns[:, j]) & (vs[:, i] | vs[:, j])
        det = np.where(valid, det, 1.0)
        pairs = np.stack(((hs[:, i] * gs[:, j, 1] - hs[:, j] * gs[:, i, 1]) / det,
                          (gs[:, i, 0] * hs[:, j] - gs[:, j, 0] * hs[:, i]) / det), axis=-1)
        values = np.matmul(pairs, gs.transpose(0, 2, 1)) - hs[:, None, :]
        ok = np.all(values >= ms[:, None, :], axis=2) & valid
        size = np.where(ok, np.einsum('rpd,rpd->rp', pairs, pairs), np.inf)
        best = np.argmin(size, axis=1)
        found = np.isfinite(size[np.arange(len(chunk)), best])
        u[chunk[found]] = pairs[found, best[found]]
        solved[chunk[found]] = True


@functools.lru_cache(maxsize=64)
def _row_pairs(m: int) -> Tuple[np.ndarray, np.ndarray]:
    """Return the pairs ``i < j`` of m rows (read-only, cached: the same m comes back)."""
    i, j = np.triu_indices(m, k=1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def min_penalised_2d_batch(a: np.ndarray, b: np.ndarray, weight: Union[float, np.ndarray],
                           g: np.ndarray, h: np.ndarray,
                           tol: float = FEASIBILITY_TOLERANCE) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve :func:`min_penalised_2d` for many robots: ``a`` (n, 2), ``b`` (n,), rows as above.

    ``weight`` is a number or one per robot (n,); :func:`min_penalised_2d_by_row` on the same
    rows.
    """
    return min_penalised_2d_by_row(a, b, weight, np.ascontiguousarray(g[..., 0].T),
                                   np.ascontiguousarray(g[..., 1].T),
                                   np.ascontiguousarray(h.T), tol)


def min_penalised_2d_by_row(a: np.ndarray, b: np.ndarray, weight: Union[float, np.ndarray],
                            g0: np.ndarray, g1: np.ndarray, h: np.ndarray,
                            tol: float = FEASIBILITY_TOLERANCE) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve :func:`min_penalised_2d` for many robots, rows (m, n) as in :func:`min_norm_2d_by_row`.

    ``a`` (n, 2), ``b`` (n,); ``weight`` is a number or one per robot (n,).
    """
    problem = PenalisedRows.of(a, b, weight, g0, g1, h)
    z, ok = min_norm_2d_by_row(problem.g0, problem.g1, problem.h, tol)
    return problem.solution(z), ok


class PenalisedRows(NamedTuple):
    """
    :func:`min_penalised_2d_by_row`'s problems as min-norm rows in ``z = L^T (u - u*)``.

    ``g0``, ``g1``, ``h`` (m, n) are the rows in z (:func:`min_norm_2d_by_row`'s), ``u_star``
    (n, 2) the unconstrained optima and ``m`` (n, 2, 2) ``L^-T``; :meth:`solution` maps the
    optimal z back to u. Built apart from the solve, so that other problems can join that one
    call (:func:`min_norm_2d_joint`).
    """

    g0: np.ndarray
    g1: np.ndarray
    h: np.ndarray
    u_star: np.ndarray
    m: np.ndarray

    @classmethod
    def of(cls, a: np.ndarray, b: np.ndarray, weight: Union[float, np.ndarray],
           g0: np.ndarray, g1: np.ndarray, h: np.ndarray) -> 'PenalisedRows':
        """Return the rows in z of ``min |u|^2 + weight (b - a u)^2 s.t. g u >= h``."""
        w = np.asarray(weight, dtype=float)
        u_star = (w * b / (1.0 + w * np.einsum('nd,nd->n', a, a)))[:, None] * a
        q11 = 1.0 + w * a[:, 0] ** 2
        q12 = w * a[:, 0] * a[:, 1]
        q22 = 1.0 + w * a[:, 1] ** 2
        l11 = np.sqrt(q11)
        l21 = q12 / l11
        l22 = np.sqrt(q22 - l21**2)
        m = np.zeros((len(a), 2, 2))                   # L^-T per robot
        m[:, 0, 0] = 1.0 / l11
        m[:, 0, 1] = -l21 / (l11 * l22)
        m[:, 1, 1] = 1.0 / l22
        # g L^-T, with (L^-T)_10 = 0
        return cls(g0 * m[:, 0, 0], g0 * m[:, 0, 1] + g1 * m[:, 1, 1],
                   h - (g0 * u_star[:, 0] + g1 * u_star[:, 1]), u_star, m)

    def solution(self, z: np.ndarray) -> np.ndarray:
        """Return the commands u (n, 2) of the optima ``z`` (n, 2) of these rows."""
        return self.u_star + np.einsum('nde,ne->nd', self.m, z)


def joins(robots: int) -> bool:
    """Return whether :func:`min_norm_2d_joint` solves sets of ``robots`` robots in one call."""
    return robots <= JOINT_ROBOTS


def min_norm_2d_joint(problems: Sequence[Problem],
                      tol: float = FEASIBILITY_TOLERANCE) -> List[Answer]:
    """
    Solve several sets of :func:`min_norm_2d_by_row` problems in one call: the same answers.

    Each set is ``(g0, g1, h)`` (m_i, n_i), and gets its ``u`` (n_i, 2) and ``feasible``
    (n_i,). The robots are set side by side, the sets with fewer rows padded with rows that
    every ``u`` holds (``g = 0``, ``h = -1``, never a candidate): the staged enumeration costs
    mostly per stage, not per robot, so that one call costs about what its largest set alone
    would.
    """
    sizes = [h.shape[1] for _, _, h in problems]
    if len(problems) == 1 or not joins(sum(sizes)):
        return [min_norm_2d_by_row(*problem, tol) for problem in problems]
    rows = max(h.shape[0] for _, _, h in problems)
    starts = list(itertools.accumulate(sizes, initial=0))
    g0, g1 = np.zeros((rows, starts[-1])), np.zeros((rows, starts[-1]))
    h = np.full((rows, starts[-1]), -1.0)
    spans = [slice(start, end) for start, end in itertools.pairwise(starts)]
    for (a0, a1, ah), span in zip(problems, spans, strict=True):
        g0[:len(ah), span], g1[:len(ah), span], h[:len(ah), span] = a0, a1, ah
    u, ok = min_norm_2d_by_row(g0, g1, h, tol)
    return [(u[span], ok[span]) for span in spans]


def min_tracking_soft_2d_batch(a: np.ndarray, b: np.ndarray, weight: Union[float, np.ndarray],
                               g: np.ndarray, h: np.ndarray, nominal: np.ndarray,
                               omega_scale: float = 1.0,
                               tol: float = FEASIBILITY_TOLERANCE
                               ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve ``min |S (u - u_nom)|^2 + weight max(0, b - a u)^2 s.t. g u >= h`` for many robots.

    The detour QP: the row ``a u >= b`` soft, the others hard; ``S = diag(1, omega_scale)``
    (with ``omega_scale = l`` the error is that of the virtual point's velocity); ``weight`` is a
    number or one per robot. In ``u' = S u`` and ``w = u' - S u_nom`` it is the better of two
    pieces, solved in one call (:func:`min_norm_2d_joint`): ``a' w >= b'`` hard (no slack,
    :func:`min_norm_2d_batch`) and ``a' w <= b'`` with the penalty
    (:func:`min_penalised_2d_batch`). The two pieces cover every point the hard rows admit, so a
    robot is infeasible exactly when its hard rows are. Returns ``u`` (n, 2) and ``feasible``
    (n,).
    """
    return SoftTracking.of(a, b, weight, g, h, nominal, omega_scale).solve(tol)


class SoftTracking(NamedTuple):
    """
    :func:`min_tracking_soft_2d_batch`'s problems as its two pieces' min-norm rows.

    :meth:`rows` gives the pieces (the hard one, then the penalised one) for
    :func:`min_norm_2d_joint`, alone or with other problems in the same call; :meth:`solution`
    picks each robot's better piece from their answers.
    """

    hard: Problem
    soft: PenalisedRows
    a: np.ndarray
    b: np.ndarray
    weight: np.ndarray
    nominal: np.ndarray
    unscale: np.ndarray

    @classmethod
    def of(cls, a: np.ndarray, b: np.ndarray, weight: Union[float, np.ndarray], g: np.ndarray,
           h: np.ndarray, nominal: np.ndarray, omega_scale: float = 1.0) -> 'SoftTracking':
        """Return the pieces of the problems of :func:`min_tracking_soft_2d_batch` (which see)."""
        unscale = np.array([1.0, 1.0 / omega_scale])
        a, g = a * unscale, g * unscale
        nominal = nominal / unscale
        shifted = h - np.einsum('nmd,nd->nm', g, nominal)
        bs = b - np.einsum('nd,nd->n', a, nominal)
        g0, g1, ht = (np.ascontiguousarray(x.T) for x in (g[..., 0], g[..., 1], shifted))
        a0, a1 = a[None, :, 0], a[None, :, 1]
        soft = PenalisedRows.of(a, bs, weight, np.concatenate((g0, -a0)),
                                np.concatenate((g1, -a1)), np.concatenate((ht, -bs[None])))
        hard = (np.concatenate((a0, g0)), np.concatenate((a1, g1)), np.concatenate((bs[None], ht)))
        return cls(hard, soft, a, bs, np.asarray(weight, dtype=float), nominal, unscale)

    def rows(self) -> List[Problem]:
        """Return the two pieces' rows: the hard one's, then the penalised one's."""
        return [self.hard, self.soft[:3]]

    def solution(self, answers: Sequence[Answer]) -> Answer:
        """Return ``u`` (n, 2) and ``feasible`` (n,) from the answers to :meth:`rows`."""
        (w_hard, ok_hard), (z, ok_soft) = answers
        w_soft = self.soft.solution(z)
        a, bs = self.a, self.b
        value_hard = np.where(ok_hard, np.einsum('nd,nd->n', w_hard, w_hard), np.inf)
        value_soft = np.where(ok_soft, np.einsum('nd,nd->n', w_soft, w_soft)
                              + self.weight * (bs - np.einsum('nd,nd->n', a, w_soft)) ** 2,
                              np.inf)
        w = np.where((value_soft < value_hard)[:, None], w_soft, w_hard)
        return (self.nominal + w) * self.unscale, ok_hard | ok_soft

    def solve(self, tol: float = FEASIBILITY_TOLERANCE) -> Answer:
        """Return ``u`` (n, 2) and ``feasible`` (n,): :meth:`solution` of its own call."""
        return self.solution(min_norm_2d_joint(self.rows(), tol))
