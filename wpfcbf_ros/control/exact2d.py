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
from typing import Optional, Tuple

import numpy as np

__all__ = ['min_norm_2d', 'min_norm_2d_batch', 'min_penalised_2d', 'min_penalised_2d_batch',
           'min_tracking_soft_2d_batch', 'one_sided']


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
    violated = np.flatnonzero(h > tol * norms)
    if violated.size == 0:
        return np.zeros(2)
    margin = -tol * np.maximum(norms, 1.0)
    singles = g[violated] * (h[violated] / norms[violated] ** 2)[:, None]
    ok = np.all(singles @ g.T - h >= margin, axis=1)
    if np.any(ok):
        return singles[np.argmax(ok)]
    i = np.repeat(violated, len(h))
    j = np.tile(np.arange(len(h)), len(violated))
    keep = (i != j) & ~((j < i) & np.isin(j, violated))      # each pair once
    i, j = i[keep], j[keep]
    det = g[i, 0] * g[j, 1] - g[i, 1] * g[j, 0]
    ok = np.abs(det) > 1e-12 * norms[i] * norms[j]
    i, j, det = i[ok], j[ok], det[ok]
    pairs = np.stack(((h[i] * g[j, 1] - h[j] * g[i, 1]) / det,
                      (g[i, 0] * h[j] - g[j, 0] * h[i]) / det), axis=-1)
    feasible = np.all(pairs @ g.T - h >= margin, axis=1)
    if not np.any(feasible):
        return None
    pairs = pairs[feasible]
    return pairs[np.argmin(np.einsum('ij,ij->i', pairs, pairs))]


def min_penalised_2d(a: np.ndarray, b: float, weight: float, g: np.ndarray, h: np.ndarray,
                     tol: float = 1e-9) -> Optional[np.ndarray]:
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


#: Robots solved together in the last, exhaustive pair stage of :func:`min_norm_2d_batch`.
PAIR_CHUNK = 256


def min_norm_2d_batch(g: np.ndarray, h: np.ndarray,
                      tol: float = 1e-9) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve :func:`min_norm_2d` for many robots at once: ``g`` (n, m, 2), ``h`` (n, m).

    Rows with ``g = 0`` and ``h < 0`` pad robots with fewer rows. The same staged enumeration:
    robots whose rows all hold at 0; then the projection onto each robot's most violated row
    (``max h_k / |g_k|`` is a lower bound on ``|u|``, so when that projection is feasible it is
    the optimum); then the projections onto the other violated rows that this bound leaves
    possible; then the pairs of each robot's two most violated rows with every row, and then
    all pairs, each pair a candidate only with non-negative KKT multipliers
    (``u = l_i g_i + l_j g_j``, ``l >= 0``: a feasible one is optimal), so that feasibility is
    checked for few candidates; last, for robots still unsolved (in practice the infeasible
    ones), every pair, in chunks of ``PAIR_CHUNK`` robots. Returns ``u`` (n, 2) and
    ``feasible`` (n,); ``u`` is 0 where infeasible.
    """
    n, m, _ = g.shape
    norms = np.hypot(g[..., 0], g[..., 1])
    live = norms > 1e-12
    infeasible = np.any(~live & (h > tol), axis=1)
    scale = np.where(live, norms, 1.0)
    violated = live & (h > tol * norms)
    margin = -tol * np.maximum(norms, 1.0)
    u = np.zeros((n, 2))
    solved = ~violated.any(axis=1) & ~infeasible
    rest = np.flatnonzero(~solved & ~infeasible)
    if rest.size:
        ratio = np.where(violated[rest], h[rest] / scale[rest], -np.inf)
        worst = np.argmax(ratio, axis=1)
        gw = g[rest, worst]
        cand = gw * (h[rest, worst] / scale[rest, worst] ** 2)[:, None]
        ok = np.all(np.einsum('rjd,rd->rj', g[rest], cand) - h[rest] >= margin[rest], axis=1)
        u[rest[ok]] = cand[ok]
        solved[rest[ok]] = True
        # The projection onto row k has norm ratio_k, so it breaks the worst row w by at
        # least |g_w| (ratio_w - ratio_k): only rows within the tolerance of w are candidates.
        left = ~ok
        gn = scale[rest[left], worst[left]]
        gap = gn[:, None] * (ratio[left, worst[left], None] - ratio[left])
        near = violated[rest[left]] & (gap <= 2.0 * tol * np.maximum(gn, 1.0)[:, None])
        near[np.arange(len(gn)), worst[left]] = False            # tried just above
        robot, row = np.nonzero(near)
        robot = rest[left][robot]
        singles = g[robot, row] * (h[robot, row] / scale[robot, row] ** 2)[:, None]
        hit, first = _first_feasible(singles, robot, g, h, margin)
        u[robot[first]] = singles[first]
        solved[hit] = True
    rest = np.flatnonzero(~solved & ~infeasible)
    if rest.size and m > 2:
        order = np.argsort(np.where(violated[rest], -h[rest] / scale[rest], np.inf),
                           axis=1)[:, :2]
        i = np.repeat(order, m, axis=1)                         # (r, 2m)
        j = np.tile(np.arange(m), (rest.size, 2))
        _solve_pairs(rest, i, j, g, h, scale, violated, margin, tol, u, solved, first=True)
    rest = np.flatnonzero(~solved & ~infeasible)
    if rest.size and m > 2:
        i, j = _row_pairs(m)
        _solve_pairs(rest, i, j, g, h, scale, violated, margin, tol, u, solved, first=False)
    rest = np.flatnonzero(~solved & ~infeasible)
    i, j = _row_pairs(m)
    for start in range(0, rest.size, PAIR_CHUNK):
        chunk = rest[start:start + PAIR_CHUNK]
        gs, hs, ns, vs, ms = g[chunk], h[chunk], scale[chunk], violated[chunk], margin[chunk]
        det = gs[:, i, 0] * gs[:, j, 1] - gs[:, i, 1] * gs[:, j, 0]
        valid = (np.abs(det) > 1e-12 * ns[:, i] * ns[:, j]) & (vs[:, i] | vs[:, j])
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
    return u, solved


@functools.lru_cache(maxsize=64)
def _row_pairs(m: int) -> Tuple[np.ndarray, np.ndarray]:
    """Return the pairs ``i < j`` of m rows (read-only, cached: the same m comes back)."""
    i, j = np.triu_indices(m, k=1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


def _first_feasible(cand, robot, g, h, margin, key=None):
    """
    Pick one feasible candidate per robot among candidates ``cand`` (k, 2) of ``robot`` (k,).

    ``robot`` is sorted; the pick is the first feasible candidate of each robot, or, with
    ``key`` (k,), the one of least key (the first of them on a tie). Returns the robots found
    and the candidates' indices.
    """
    values = np.einsum('kd,kmd->km', cand, g[robot]) - h[robot]
    ok = np.flatnonzero(np.all(values >= margin[robot], axis=1))
    if key is not None:
        ok = ok[np.lexsort((ok, key[ok], robot[ok]))]
    hit, first = np.unique(robot[ok], return_index=True)
    return hit, ok[first]


def _solve_pairs(rest, i, j, g, h, scale, violated, margin, tol, u, solved, first):
    """
    Intersections of rows ``i`` and ``j`` of robots ``rest`` (r,), KKT-checked.

    ``i``, ``j`` are (r, P), or (P,) for the same pairs for every robot. Candidates are the
    pairs with non-negative multipliers and a row violated at 0 (with ``first``, row i) that
    hold the robot's most violated row; a robot takes its first feasible candidate (``first``)
    or its feasible candidate of least norm. ``u`` and ``solved`` are updated in place.
    """
    gs, hs, ss, vs = g[rest], h[rest], scale[rest], violated[rest]
    rows = np.arange(rest.size)[:, None] if i.ndim == 2 else slice(None)
    gi, gj, hi, hj = gs[rows, i], gs[rows, j], hs[rows, i], hs[rows, j]
    det = gi[..., 0] * gj[..., 1] - gi[..., 1] * gj[..., 0]
    covered = vs[rows, i] if first else vs[rows, i] | vs[rows, j]
    valid = (np.abs(det) > 1e-12 * ss[rows, i] * ss[rows, j]) & covered
    det = np.where(valid, det, 1.0)
    c0 = (hi * gj[..., 1] - hj * gi[..., 1]) / det
    c1 = (gi[..., 0] * hj - gj[..., 0] * hi) / det
    lam_i = (c0 * gj[..., 1] - c1 * gj[..., 0]) / det
    lam_j = (gi[..., 0] * c1 - gi[..., 1] * c0) / det
    w = np.argmax(np.where(vs, hs / ss, -np.inf), axis=1)
    r = np.arange(rest.size)
    gw, hw, mw = gs[r, w], hs[r, w, None], margin[rest, w, None]
    holds = c0 * gw[:, :1] + c1 * gw[:, 1:] - hw >= mw
    robot, pair = np.nonzero(valid & (lam_i >= -tol) & (lam_j >= -tol) & holds)
    picked = np.stack((c0[robot, pair], c1[robot, pair]), axis=-1)
    key = None if first else np.einsum('kd,kd->k', picked, picked)
    hit, chosen = _first_feasible(picked, rest[robot], g, h, margin, key)
    u[hit] = picked[chosen]
    solved[hit] = True


def min_penalised_2d_batch(a: np.ndarray, b: np.ndarray, weight: float, g: np.ndarray,
                           h: np.ndarray,
                           tol: float = 1e-9) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve :func:`min_penalised_2d` for many robots: ``a`` (n, 2), ``b`` (n,), rows as above.

    ``weight`` is a number or one per robot (n,).
    """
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
    g0, g1 = g[..., 0], g[..., 1]
    gz = np.empty_like(g)                          # g L^-T, with (L^-T)_10 = 0
    gz[..., 0] = g0 * m[:, None, 0, 0]
    gz[..., 1] = g0 * m[:, None, 0, 1] + g1 * m[:, None, 1, 1]
    z, ok = min_norm_2d_batch(gz, h - (g0 * u_star[:, None, 0] + g1 * u_star[:, None, 1]), tol)
    return u_star + np.einsum('nde,ne->nd', m, z), ok


def min_tracking_soft_2d_batch(a: np.ndarray, b: np.ndarray, weight: float, g: np.ndarray,
                               h: np.ndarray, nominal: np.ndarray, omega_scale: float = 1.0,
                               tol: float = 1e-9) -> Tuple[np.ndarray, np.ndarray]:
    """
    Solve ``min |S (u - u_nom)|^2 + weight max(0, b - a u)^2 s.t. g u >= h`` for many robots.

    The detour QP: the row ``a u >= b`` soft, the others hard; ``S = diag(1, omega_scale)``
    (with ``omega_scale = l`` the error is that of the virtual point's velocity); ``weight`` is a
    number or one per robot. In ``u' = S u`` and ``w = u' - S u_nom`` it is the better of two
    pieces: ``a' w >= b'`` hard (no slack, :func:`min_norm_2d_batch`) and ``a' w <= b'`` with the
    penalty (:func:`min_penalised_2d_batch`). The two pieces cover every point the hard rows
    admit, so a robot is infeasible exactly when its hard rows are. Returns ``u`` (n, 2) and
    ``feasible`` (n,).
    """
    unscale = np.array([1.0, 1.0 / omega_scale])
    a, g = a * unscale, g * unscale
    nominal = nominal / unscale
    shifted = h - np.einsum('nmd,nd->nm', g, nominal)
    bs = b - np.einsum('nd,nd->n', a, nominal)
    w_hard, ok_hard = min_norm_2d_batch(np.concatenate((a[:, None], g), axis=1),
                                        np.concatenate((bs[:, None], shifted), axis=1), tol)
    w_soft, ok_soft = min_penalised_2d_batch(
        a, bs, weight, np.concatenate((g, -a[:, None]), axis=1),
        np.concatenate((shifted, -bs[:, None]), axis=1), tol)
    value_hard = np.where(ok_hard, np.einsum('nd,nd->n', w_hard, w_hard), np.inf)
    value_soft = np.where(ok_soft, np.einsum('nd,nd->n', w_soft, w_soft)
                          + np.asarray(weight) * (bs - np.einsum('nd,nd->n', a, w_soft)) ** 2,
                          np.inf)
    w = np.where((value_soft < value_hard)[:, None], w_soft, w_hard)
    return (nominal + w) * unscale, ok_hard | ok_soft
