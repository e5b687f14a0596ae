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
The QP's constraint rows, for one robot or a whole fleet, each row named by its kind.

Every row acts on the command ``u = (v, omega)`` and reads ``g . u >= h``. The virtual point
moves as ``r_dot = R(phi) L u`` with ``R(phi) L = [[cos phi, -l sin phi], [sin phi, l cos phi]]``,
so a direction ``d`` gives the row ``d^T R(phi) L = (d . (cos, sin), l d . (-sin, cos))``.

The families, in the order every robot's rows take (:class:`RowKind`):

- ``FCBF``: the barrier condition (eq. 5, 15), ``L_g Upsilon . u >= -gamma sign(U) |U|^rho``;
  the ladder relaxes it from the ``fcbf_relaxed`` rung on;
- ``SAFETY``: one row per neighbour within ``safety.neighbour_radius``, relaxed by one shared
  slack on the ``safety_relaxed`` rung;
- ``WALL``: the four arena walls (``arena.enabled``), always hard;
- ``ACTUATOR``: the actuator limits, always hard. The family is two-sided: its rows are each
  limit's lower side, then the same rows negated (the upper sides), in the same order.

:meth:`RowBuilder.build` lays out the rows of ``k`` robots as ``(m, k)`` arrays by component,
robots along the last axis (what the batched solvers of :mod:`~wpfcbf_ros.control.exact2d`
read): the FCBF row first, then each robot's safety and wall rows, padding rows
``0 . u >= -1`` (kind ``PADDING``) where a robot has fewer than the longest, then the actuator
rows. Every row carries its kind, and the solvers and the ladder select rows by kind.

Adding a family is a :class:`RowKind`, a function for its rows and its place in
:meth:`RowBuilder.build`; every backend holds rows of a kind that its ladder does not relax hard.
"""

import enum
import math
import functools
from typing import Dict, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np

from wpfcbf_ros.constants import ACTUATOR_MARGIN, IMPLIED_MARGIN
from wpfcbf_ros.core.arrays import stacked_pair
from wpfcbf_ros.params.views import Actuator, Arena, ControllerSafety, Fcbf

__all__ = ['ACTIVE_TOLERANCE', 'FAMILIES', 'PAD', 'TWO_SIDED', 'WALL_NORMALS', 'ActuatorLimits',
           'Pairs', 'QpRows', 'RobotRows', 'RowBuilder', 'RowKind', 'fcbf_bound',
           'implied_distance', 'safety_rows', 'virtual_point_speed', 'wall_rows']

#: Outward normals of the walls x <= xmax, x >= xmin, y <= ymax, y >= ymin.
WALL_NORMALS = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])

#: Right-hand side of a padding row: ``0 . u >= PAD`` always holds.
PAD = -1.0

#: A row within this of equality (per unit of its norm) at a command is active there.
ACTIVE_TOLERANCE = 1e-9

#: A number, or an array of them (one per row or robot).
Numbers = Union[float, np.ndarray]


class RowKind(enum.IntEnum):
    """The family a row of the QP belongs to; the order is the order of every robot's rows."""

    FCBF = 0
    SAFETY = 1
    WALL = 2
    ACTUATOR = 3
    #: ``0 . u >= -1``: fills the rows of a robot that has fewer than the others.
    PADDING = 4


def fcbf_bound(upsilon: Numbers, gamma: float, rho: float) -> np.ndarray:
    """
    Right-hand side of the FCBF row (eq. 5, 15): ``-gamma sign(U) |U|^rho``; a number or array.

    numpy takes ``|U|^0.5`` of an array as a square root and of a number as a power; the two
    can differ in the last bit.
    """
    return -gamma * np.copysign(np.abs(upsilon) ** rho, upsilon)


def safety_rows(dx: np.ndarray, dy: np.ndarray, squared: np.ndarray, c: Numbers,
                s: Numbers, l: float, distance: Union[float, np.ndarray],  # noqa: E741
                gamma: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Pairwise certificates, each neighbour sharing half the effort; ``(g0, g1, h)``, any shape.

    ``2 (r_i - r_j)^T R(phi_i) L u >= -(gamma / 2) (|r_i - r_j|^2 - distance^2)``, from the
    differences ``r_i - r_j = (dx, dy)`` of the virtual points, their squared norms and the
    heading ``cos phi_i``, ``sin phi_i`` (numbers, or one per row) of the robot the row belongs
    to. ``distance`` is one float, or one per row: a stale neighbour's disc grown by its
    reachable set.
    """
    return (2.0 * (dx * c + dy * s), 2.0 * l * (dy * c - dx * s),
            -0.5 * gamma * (squared - distance**2))


def wall_rows(x: Numbers, y: Numbers, c: Numbers, s: Numbers,
              l: float, inner: Sequence[float],  # noqa: E741
              gamma: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Arena walls: ``-n^T R(phi) L u >= -gamma (b - margin - n^T r)``; ``(g0, g1, h)``, (4, ...).

    For virtual points ``r = (x, y)`` with headings ``c``, ``s`` (numbers, or arrays of one
    shape); ``inner`` are ``b - margin``, ``b = (xmax, -xmin, ymax, -ymin)`` the walls' offsets
    along their normals :data:`WALL_NORMALS`. The normals are the axes, so ``-n^T R(phi) L`` is
    ``(-c, l s)``, ``(c, -l s)``, ``(-s, -l c)``, ``(s, l c)``.
    """
    ls, lc = l * s, l * c
    return (np.array((-c, c, -s, s)), np.array((ls, -ls, -lc, lc)),
            -gamma * np.array((inner[0] - x, inner[1] + x, inner[2] - y, inner[3] + y)))


def virtual_point_speed(model: str, max_linear_speed: float, base_length: float,
                        max_angular_speed: float, l: float) -> float:  # noqa: E741
    """
    Return the largest speed ``|r_dot| = sqrt(v^2 + l^2 omega^2)`` of a virtual point (m/s).

    ``wheel``: on ``|v| + (b/2) |omega| <= v_max`` it is ``v_max max(1, 2 l / b)`` (a vertex);
    ``box``: ``sqrt(v_max^2 + l^2 omega_max^2)``.
    """
    if model == 'wheel':
        return max_linear_speed * max(1.0, 2.0 * l / base_length)
    return math.hypot(max_linear_speed, l * max_angular_speed)


def implied_distance(slope: float, gamma: float, distance: float) -> float:
    """
    Return a neighbour distance beyond which the actuator limits imply the safety row.

    With ``support(g) <= slope |d|`` for the row ``g u >= h`` of a neighbour at ``d``, the
    row is implied with the margin :data:`~wpfcbf_ros.constants.IMPLIED_MARGIN` once
    ``q (1 - M) >= slope |d| + M``, ``q = gamma / 2 (|d|^2 - distance^2)``: beyond the larger
    root of that quadratic (returned a hair larger, to be safe from rounding).
    """
    a = 0.5 * gamma * (1.0 - IMPLIED_MARGIN)
    c = a * distance**2 + IMPLIED_MARGIN
    return (slope + math.sqrt(slope**2 + 4.0 * a * c)) / (2.0 * a) * (1.0 + 1e-6)


class ActuatorLimits:
    """
    The actuator limits as rows, and the support function of the commands they admit.

    ``wheel``: ``|v| + (b/2) |omega| <= v_max``, i.e. both wheels' linear speeds
    ``v -/+ (b/2) omega`` within ``[-v_max, v_max]``. ``box``: ``|v| <= v_max`` and
    ``|omega| <= omega_max``. Limits are kept ``ACTUATOR_MARGIN`` inside.
    """

    def __init__(self, model: str, max_linear_speed: float, base_length: float,
                 max_angular_speed: float, l: float) -> None:  # noqa: E741
        shrink = 1.0 - ACTUATOR_MARGIN
        if model == 'wheel':
            half = 0.5 * base_length
            rows = np.array([[1.0, -half], [1.0, half]])
            upper = np.full(2, shrink * max_linear_speed)
            vmax = upper[0]
            self._support = lambda g0, g1: vmax * np.maximum(np.abs(g0), np.abs(g1) / half)
            #: A bound on ``support(g) / |d|`` of a safety row (``|g| <= 2 |d| (1, l)``).
            self.slope = 2.0 * vmax * max(1.0, l / half)
        else:
            rows = np.eye(2)
            upper = np.array([shrink * max_linear_speed, shrink * max_angular_speed])
            vmax, wmax = upper
            self._support = lambda g0, g1: vmax * np.abs(g0) + wmax * np.abs(g1)
            self.slope = 2.0 * (vmax + l * wmax)
        #: The one-sided rows ``g u >= h``: each limit's lower side, then its upper side.
        self.g = np.concatenate((rows, -rows))
        self.h = np.concatenate((-upper, -upper))

    def support(self, g0: np.ndarray, g1: np.ndarray) -> np.ndarray:
        """Return ``max g . u`` over the commands within the limits, for rows ``g``; any shape."""
        return self._support(g0, g1)

    def needed(self, g0: np.ndarray, g1: np.ndarray, h: np.ndarray) -> np.ndarray:
        """
        Return which rows ``g u >= h`` the limits do not imply; any shape.

        A row is implied when ``h <= min g . u = -support(g)`` over the commands within the
        limits (a symmetric set), with the margin :data:`~wpfcbf_ros.constants.IMPLIED_MARGIN`
        relative: such a row can never be active, nor its line hold a feasible candidate, so
        leaving it out changes no answer.
        """
        return h > -self._support(g0, g1) - IMPLIED_MARGIN * (1.0 + np.abs(h))


#: The constraint families (every kind but padding), in their order.
FAMILIES = (RowKind.FCBF, RowKind.SAFETY, RowKind.WALL, RowKind.ACTUATOR)
#: The families bounded on both sides: their rows bound ``g . u`` from below, then the same
#: rows negated bound it from above.
TWO_SIDED = (RowKind.ACTUATOR,)
_FAMILIES = np.array(FAMILIES, dtype=np.int8)


class Pairs(NamedTuple):
    """
    Neighbour pairs: robot ``owner[p]`` sees a neighbour's virtual point at ``(dx, dy)[p]``.

    ``dx``, ``dy`` (P,) are ``r_owner - r_neighbour``, ``squared`` (P,) its squared norm,
    ``distance`` the safety distance (one float, or one per pair); ``owner`` (P,) is ascending,
    or None for the pairs of one robot.
    """

    dx: np.ndarray
    dy: np.ndarray
    squared: np.ndarray
    distance: Union[float, np.ndarray]
    owner: Optional[np.ndarray] = None


class RobotRows(NamedTuple):
    """
    One robot's rows ``g u >= h``, ``g`` (m, 2) and ``h`` (m,), grouped by kind.

    Each family's rows are consecutive, in :class:`RowKind` order, and ``ends[kind]`` is where
    the rows of ``kind`` end (every family's, padding left out). Selections are views where
    they can be.
    """

    g: np.ndarray
    h: np.ndarray
    ends: Tuple[int, ...]

    @property
    def kind(self) -> np.ndarray:
        """Return the family of every row, (m,)."""
        return _kinds(_counts(self.ends))

    def span(self, kind: RowKind) -> slice:
        """Return where the rows of ``kind`` are."""
        return slice(self.ends[kind - 1] if kind else 0, self.ends[kind])

    def sides(self, kind: RowKind) -> Tuple[slice, Optional[slice]]:
        """
        Return where the rows of ``kind`` bound ``g . u`` from below, and from above.

        The second is None for a one-sided family; for a two-sided one (:data:`TWO_SIDED`) its
        rows there are the rows bounding from below, negated, in the same order.
        """
        rows = self.span(kind)
        if kind not in TWO_SIDED:
            return rows, None
        half = rows.start + (rows.stop - rows.start) // 2
        return slice(rows.start, half), slice(half, rows.stop)

    def mask(self, kind: RowKind) -> np.ndarray:
        """Return which rows are of ``kind`` (m,)."""
        mine = np.zeros(len(self.h), dtype=bool)
        mine[self.span(kind)] = True
        return mine

    def select(self, kind: RowKind) -> 'RobotRows':
        """Return the rows of ``kind``."""
        rows = self.span(kind)
        ends = tuple(min(max(end - rows.start, 0), rows.stop - rows.start) for end in self.ends)
        return RobotRows(self.g[rows], self.h[rows], ends)

    def without(self, kind: RowKind) -> 'RobotRows':
        """Return every row but those of ``kind``."""
        rows = self.span(kind)
        size = rows.stop - rows.start
        ends = tuple(end - min(max(end - rows.start, 0), size) for end in self.ends)
        if rows.start == 0:
            return RobotRows(self.g[rows.stop:], self.h[rows.stop:], ends)
        keep = np.r_[0:rows.start, rows.stop:len(self.h)]
        return RobotRows(self.g[keep], self.h[keep], ends)

    def lifted(self, kind: RowKind) -> 'RobotRows':
        """
        Return the rows with those of ``kind`` lifted: each reads ``0 . u >= PAD``, always true.

        The layout stays (the solvers and the ladder find every kind where it was); the safety
        filter lifts the FCBF row when it does not keep it.
        """
        rows = self.span(kind)
        g, h = self.g.copy(), self.h.copy()
        g[rows], h[rows] = 0.0, PAD
        return RobotRows(g, h, self.ends)

    def shifted(self, reference: np.ndarray) -> 'RobotRows':
        """
        Return the rows in ``w = u - reference``: ``g . w >= h - g . reference``.

        ``min |w|^2`` over them is the command nearest to ``reference`` (the safety filter's
        objective) in the metric of the plain QP, which minimises ``|u|^2``; a padding or lifted
        row (``g = 0``) stays what it was.
        """
        return RobotRows(self.g, self.h - self.g @ reference, self.ends)

    def active(self, u: np.ndarray, tol: float = ACTIVE_TOLERANCE) -> Dict[RowKind, int]:
        """
        Return how many rows of each family ``u`` holds with equality (to ``tol``, by row norm).

        A row is active when ``g . u - h <= tol |g|``; lifted rows (``g = 0``) never are. A
        two-sided family counts a limit once (both its sides cannot be active).
        """
        norms = np.hypot(self.g[:, 0], self.g[:, 1])
        tight = (norms > 0.0) & (self.g @ u - self.h <= tol * norms)
        return {kind: int(tight[self.span(kind)].sum()) for kind in FAMILIES}

    def dense(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Tuple[int, ...]]:
        """
        Return the rows two-sided, one per constraint: ``lower <= a u <= upper``.

        ``(a, lower, upper, ends)``, in the same order; the actuator limits (the last rows) are
        one row each with both bounds, every other row has ``upper = inf``.
        """
        lower, ends, start = [], [], 0
        for kind in FAMILIES:
            below, above = self.sides(kind)
            lower.append(below)
            start += below.stop - below.start
            ends.append(start)
        keep = np.r_[tuple(lower)]
        upper = np.full(len(keep), np.inf)
        for kind in TWO_SIDED:
            below, above = self.sides(kind)
            start = ends[kind] - (below.stop - below.start)
            upper[start:ends[kind]] = -self.h[above]
        return self.g[keep], self.h[keep], upper, tuple(ends)


def _counts(ends: Sequence[int]) -> Tuple[int, ...]:
    """Return the rows of each family from where each family's rows end."""
    return tuple(end - start for start, end in zip((0, *ends[:-1]), ends, strict=True))


@functools.lru_cache(maxsize=256)
def _kinds(counts: Tuple[int, ...]) -> np.ndarray:
    """Return the kinds (read-only, cached) of rows with ``counts`` rows of each family."""
    kind = np.repeat(_FAMILIES, counts)
    kind.flags.writeable = False
    return kind


class QpRows(NamedTuple):
    """
    The rows of ``k`` robots, one-sided, each array (m, k).

    Row ``i`` of robot ``r`` is ``g0[i, r] v + g1[i, r] omega >= h[i, r]``, of kind
    ``kind[i, r]`` (:class:`RowKind`).
    """

    g0: np.ndarray
    g1: np.ndarray
    h: np.ndarray
    kind: np.ndarray

    def robot(self, r: int = 0) -> RobotRows:
        """Return robot ``r``'s rows, padding left out."""
        keep = self.kind[:, r] != int(RowKind.PADDING)
        g = np.stack((self.g0[keep, r], self.g1[keep, r]), axis=-1)
        ends = np.searchsorted(self.kind[keep, r], _FAMILIES + 1)
        return RobotRows(g, self.h[keep, r], tuple(ends.tolist()))

    def lifted(self, kind: RowKind) -> 'QpRows':
        """Return the rows with those of ``kind`` reading ``0 . u >= PAD``, always true."""
        mine = self.kind == int(kind)
        return QpRows(np.where(mine, 0.0, self.g0), np.where(mine, 0.0, self.g1),
                      np.where(mine, PAD, self.h), self.kind)

    def only(self, kind: RowKind) -> 'QpRows':
        """Return the rows of ``kind``, which must take the same rows in every robot."""
        return self._rows(self._slots(kind))

    def without(self, kind: RowKind) -> 'QpRows':
        """Return every row but those of ``kind``, which must take the same rows in every robot."""
        return self._rows(~self._slots(kind))

    def split(self, kind: RowKind) -> Tuple['QpRows', 'QpRows']:
        """Return :meth:`only` and :meth:`without` of ``kind``, its rows found once."""
        slots = self._slots(kind)
        return self._rows(slots), self._rows(~slots)

    def _slots(self, kind: RowKind) -> np.ndarray:
        """
        Return which rows are of ``kind`` (m,), the same in every robot.

        True of the FCBF row (always the first); raises ValueError otherwise.
        """
        mine = self.kind == int(kind)
        slots = mine.all(axis=1)
        if mine[~slots].any():
            raise ValueError(f'rows of kind {kind.name} are not in the same rows of every robot')
        return slots

    def _rows(self, keep: np.ndarray) -> 'QpRows':
        """Return the rows where ``keep`` (m,); a view when they are consecutive."""
        index = keep.nonzero()[0]
        rows: Union[slice, np.ndarray] = index
        if index.size and index[-1] - index[0] == index.size - 1:
            rows = slice(index[0], index[-1] + 1)
        return QpRows(self.g0[rows], self.g1[rows], self.h[rows], self.kind[rows])

    def stacked(self, robots: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return the rows of ``robots`` as ``g`` (len(robots), m, 2) and ``h`` (len, m)."""
        return (stacked_pair(self.g0[:, robots].T, self.g1[:, robots].T),
                self.h[:, robots].T)


class RowBuilder:
    """
    Every family's rows of a QP, from one set of controller parameters.

    Parameters
    ----------
    l : float
        Distance ``nid.l`` of the virtual point ahead of the centre (m).
    fcbf, safety, arena, actuator
        The ``fcbf.*``, ``safety.*``, ``arena.*`` and ``actuator.*`` parameters.

    """

    def __init__(self, l: float, fcbf: Fcbf, safety: ControllerSafety,  # noqa: E741
                 arena: Arena, actuator: Actuator) -> None:
        self._l = l
        self._fcbf = fcbf.gamma, fcbf.rho
        self._safety_gamma = safety.gamma
        self.actuators = ActuatorLimits(actuator.model, actuator.max_linear_speed,
                                        actuator.base_length, actuator.max_angular_speed, l)
        bounds = np.asarray(arena.bounds, dtype=float)
        offsets = np.array((bounds[1], -bounds[0], bounds[3], -bounds[2]))
        self._walls = (tuple((offsets - arena.margin).tolist()), arena.gamma) \
            if arena.enabled else None
        #: Beyond this distance the actuator limits imply a neighbour's safety row.
        self.implied_beyond = implied_distance(self.actuators.slope, safety.gamma,
                                               safety.distance)

    def build(self, lie: np.ndarray, upsilon: np.ndarray, r: np.ndarray, c: np.ndarray,
              s: np.ndarray, pairs: Pairs, leave_out_implied: bool = False) -> QpRows:
        """
        Return the rows of ``k`` robots.

        Parameters
        ----------
        lie, upsilon : (k, 2), (k,)
            ``L_g Upsilon`` and Upsilon of each robot.
        r, c, s : (k, 2), (k,), (k,)
            Virtual points, and the cosine and sine of the headings.
        pairs : Pairs
            Every robot's neighbours (owners in ``0 .. k - 1``).
        leave_out_implied : bool
            Leave out the safety and wall rows the actuator limits imply
            (:meth:`ActuatorLimits.needed`): the same answers from fewer rows; neighbours
            beyond :attr:`implied_beyond` are left out unbuilt.

        """
        act = self.actuators
        l = self._l  # noqa: E741
        b = fcbf_bound(upsilon, *self._fcbf)
        dx, dy, squared, distance, owner = pairs
        assert owner is not None, 'the pairs of k robots name their owners'
        near = (squared <= self.implied_beyond**2).nonzero()[0] if leave_out_implied else None
        if near is not None and near.size < len(squared):
            owner, dx, dy, squared = owner[near], dx[near], dy[near], squared[near]
            if isinstance(distance, np.ndarray) and distance.ndim:
                distance = distance[near]
        safety = safety_rows(dx, dy, squared, c[owner], s[owner], l, distance,
                             self._safety_gamma)
        if leave_out_implied:
            keep = act.needed(*safety)
            owner, safety = owner[keep], tuple(a[keep] for a in safety)
        walls = None if self._walls is None else wall_rows(r[:, 0], r[:, 1], c, s, l,
                                                           *self._walls)
        wall_keep = None
        if walls is not None and leave_out_implied:
            wall_keep = act.needed(*walls)
            if not wall_keep.any():
                walls = None
        return self._packed(lie, b, owner, safety, walls, wall_keep)

    def build_robot(self, lie: np.ndarray, upsilon: float, r: np.ndarray, c: float, s: float,
                    pairs: Pairs) -> RobotRows:
        """
        Return one robot's rows, all of them: :meth:`build`'s for ``k = 1``, laid out (m, 2).

        ``lie`` (2,), ``r`` (2,); ``c``, ``s`` the cosine and sine of the heading.
        """
        act = self.actuators
        n = len(pairs.squared)
        walls = 0 if self._walls is None else 4
        ends = (1, 1 + n, 1 + n + walls, 1 + n + walls + len(act.h))
        g = np.empty((ends[-1], 2))
        h = np.empty(ends[-1])
        g[0] = lie
        h[0] = fcbf_bound(upsilon, *self._fcbf)
        rows = slice(1, ends[1])
        g[rows, 0], g[rows, 1], h[rows] = safety_rows(pairs.dx, pairs.dy, pairs.squared, c, s,
                                                      self._l, pairs.distance,
                                                      self._safety_gamma)
        if self._walls is not None:
            rows = slice(ends[1], ends[2])
            g[rows, 0], g[rows, 1], h[rows] = wall_rows(r[0], r[1], c, s, self._l, *self._walls)
        g[ends[2]:], h[ends[2]:] = act.g, act.h
        return RobotRows(g, h, ends)

    def _packed(self, lie: np.ndarray, b: np.ndarray, owner: np.ndarray, safety,
                walls, wall_keep: Optional[np.ndarray]) -> QpRows:
        """Lay out the rows of k robots, each robot's safety then wall rows, padded."""
        k = len(b)
        act = self.actuators
        per_robot = np.bincount(owner, minlength=k)
        slot = 1 + np.arange(len(owner)) - np.repeat(np.cumsum(per_robot) - per_robot,
                                                     per_robot)
        if walls is not None:
            wall_keep = np.ones((4, k), dtype=bool) if wall_keep is None else wall_keep
            row, robot = wall_keep.nonzero()
            wall_slot = 1 + per_robot[robot] + np.cumsum(wall_keep, axis=0)[row, robot] - 1
            per_robot = per_robot + wall_keep.sum(axis=0)
        width = int(per_robot.max(initial=0))
        m = 1 + width + len(act.h)
        g0, g1 = np.zeros((m, k)), np.zeros((m, k))
        h = np.full((m, k), PAD)
        kind = np.full((m, k), int(RowKind.PADDING), dtype=np.int8)
        g0[0], g1[0], h[0], kind[0] = lie[:, 0], lie[:, 1], b, int(RowKind.FCBF)
        g0[slot, owner], g1[slot, owner], h[slot, owner] = safety
        kind[slot, owner] = int(RowKind.SAFETY)
        if walls is not None:
            for full, part in zip((g0, g1, h), walls, strict=True):
                full[wall_slot, robot] = part[row, robot]
            kind[wall_slot, robot] = int(RowKind.WALL)
        tail = slice(1 + width, m)
        g0[tail], g1[tail], h[tail] = (a[:, None] for a in (act.g[:, 0], act.g[:, 1], act.h))
        kind[tail] = int(RowKind.ACTUATOR)
        return QpRows(g0, g1, h, kind)
