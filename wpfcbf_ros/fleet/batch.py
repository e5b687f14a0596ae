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
Every robot's QP in one vectorised pass: the fleet-scale path of the same controller.

Given all poses, :class:`FleetController` computes what one :class:`FcbfController` per robot
(``qp.solver: exact``) computes, for a homogeneous fleet: the barrier for all robots in one
call (each with its own Algorithm 1 weights), neighbours within ``safety.neighbour_radius`` from
a k-d tree (no all-pairs loop), every robot's rows from the one row builder
(:class:`~wpfcbf_ros.control.rows.RowBuilder`, laid out robots along the last axis, the rows
the actuator limits imply left out), and the ladder solved by the batched enumerations of
:mod:`wpfcbf_ros.control.exact2d`. The rare safety-relaxed rung is solved robot by robot, on
all of the robot's rows, by the exact enumeration in four unknowns, without OSQP. Used for
large fleets, benchmarks and campaigns; the ROS nodes stay decentralised.

With ``mode: filter`` it computes what :meth:`~wpfcbf_ros.control.controller.FcbfController.filter`
computes for each robot: the same rows (the FCBF row lifted unless ``filter.keep_fcbf``) in
``w = u - u_nom``, the same ladder, no stall detection, detour or holding.
"""

from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from wpfcbf_ros.constants import (FEASIBILITY_TOLERANCE, QP_STATUSES, QpStatus, ROW_TOLERANCE,
                                  STALL_STATES, StallState)
from wpfcbf_ros.control.controller import barrier_from_parameters, row_builder
from wpfcbf_ros.control.deadlock import (activation_reach, choose_senses, detour_problem,
                                         StallDetector)
from wpfcbf_ros.control.exact2d import (Answer, joins, min_norm_2d_by_row, min_norm_2d_joint,
                                        min_penalised_2d_by_row, PenalisedRows, Problem)
from wpfcbf_ros.control.exact_qp import ExactQp
from wpfcbf_ros.control.holding import hold_commands
from wpfcbf_ros.control.ladder import FCBF_WEIGHT, row_slack
from wpfcbf_ros.control.rows import (ACTIVE_TOLERANCE, ActuatorLimits, FAMILIES, Pairs, QpRows,
                                     RowKind)
from wpfcbf_ros.core.entry_geometry import EntryGeometry
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import ControllerParameters

__all__ = ['FleetController', 'FleetResult']


@dataclass(frozen=True)
class FleetResult:
    """
    Commands and statuses of the whole fleet, arrays of length N.

    ``status`` holds :class:`~wpfcbf_ros.constants.QpStatus` codes and ``deadlock``
    :class:`~wpfcbf_ros.constants.StallState` codes.
    """

    v: np.ndarray
    omega: np.ndarray
    status: np.ndarray
    upsilon: np.ndarray
    lie_norm: np.ndarray
    slack: np.ndarray
    phi_term: np.ndarray
    neighbours: np.ndarray
    deadlock: np.ndarray
    #: ``mode: filter``: rows active at each command, by family (N, 4), in
    #: :data:`~wpfcbf_ros.control.rows.FAMILIES` order; None otherwise.
    active: Optional[np.ndarray] = None

    def status_names(self) -> List[str]:
        """Return the status of every robot as a string."""
        return [QP_STATUSES[s] for s in self.status]

    def deadlock_names(self) -> List[str]:
        """Return every robot's deadlock state (``none``, ``stalled``, ``detour``, ``hold``)."""
        return [STALL_STATES[s] for s in self.deadlock]


class FleetController:
    """
    All robots' controllers at once (shared parameters, per-robot weights).

    Parameters
    ----------
    params : mapping, optional
        Controller parameters, as for :class:`FcbfController`.

    """

    def __init__(self, params: Optional[Mapping[str, Any]] = None) -> None:
        self.params = validate_parameters(CONTROLLER, params or {})
        #: The typed view of :attr:`params`.
        self.view = v = ControllerParameters.from_values(self.params)
        self.barrier = barrier_from_parameters(v.barrier)
        self._builder = row_builder(v)
        self._fallback = ExactQp()
        self._detector: Optional[StallDetector] = None
        #: The robots whose all-hard rung was infeasible last step (by index in the fleet).
        self._relaxed = np.zeros(0, dtype=bool)
        self._reach = activation_reach(v.safety.distance, v.deadlock)
        #: The holding ring (``deadlock.admission: supervisor``), else None.
        self.entry = EntryGeometry(self.barrier, v.admission.hold_distance) \
            if v.deadlock.admission == 'supervisor' else None
        # imported here, once: a process of one robot's controller never loads scipy.spatial
        from scipy.spatial import cKDTree  # noqa: PLC0415
        self._kd_tree = cKDTree

    def restart_progress(self, robot: int) -> None:
        """Forget ``robot``'s stall-detection progress (re-enabled after a pause)."""
        if self._detector is not None and robot < len(self._detector.best):
            self._detector.restart(robot)

    def _neighbour_pairs(self, r: np.ndarray, finite: np.ndarray):
        """
        Return the neighbour pairs that may give rows, neighbour counts and blocked robots.

        The pairs (:class:`~wpfcbf_ros.control.rows.Pairs`, ordered by robot) within the
        distance beyond which the actuator limits imply a safety row
        (:attr:`~wpfcbf_ros.control.rows.RowBuilder.implied_beyond`) or the activation reach,
        each robot's count of neighbours within ``safety.neighbour_radius`` (n,), and whether one
        is within the reach (n,). Only these pairs are ordered by robot; :meth:`_robot_pairs`
        finds all of one robot's.
        """
        safety = self.view.safety
        n = len(r)
        index = finite.nonzero()[0]
        pairs = self._kd_tree(r[index]).query_pairs(safety.neighbour_radius, output_type='ndarray')
        i, j = index[pairs[:, 0]], index[pairs[:, 1]]
        x, y = r[:, 0], r[:, 1]
        dx, dy = x[i] - x[j], y[i] - y[j]            # each pair once; reversed, -dx exactly
        squared = dx * dx + dy * dy
        self._all_pairs = (i, j, dx, dy, squared)
        counts = np.bincount(i, minlength=n) + np.bincount(j, minlength=n)
        reach = self._reach
        cut = (squared <= max(self._builder.implied_beyond, reach) ** 2).nonzero()[0]
        src = np.concatenate((i[cut], j[cut]))
        order = src.astype(np.min_scalar_type(n)).argsort(kind='stable')
        src = src[order]
        dx = np.concatenate((dx[cut], -dx[cut]))[order]
        dy = np.concatenate((dy[cut], -dy[cut]))[order]
        squared = np.concatenate((squared[cut], squared[cut]))[order]
        close = np.zeros(n, dtype=bool)
        close[src[squared <= reach**2]] = True
        return Pairs(dx, dy, squared, safety.distance, src), counts, close

    def _robot_pairs(self, robot: int) -> Pairs:
        """Return one robot's pairs with every neighbour within ``safety.neighbour_radius``."""
        i, j, dx, dy, squared = self._all_pairs
        first, second = (i == robot).nonzero()[0], (j == robot).nonzero()[0]
        return Pairs(np.concatenate((dx[first], -dx[second])),
                     np.concatenate((dy[first], -dy[second])),
                     np.concatenate((squared[first], squared[second])),
                     self.view.safety.distance)

    def compute(self, poses: np.ndarray, mu1: Optional[np.ndarray] = None,
                mu2: Optional[np.ndarray] = None,
                hold: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray]] = None,
                nominal: Optional[np.ndarray] = None) -> FleetResult:
        """
        Solve every robot's QP for poses (N, 3) of robot centres.

        ``mu1``, ``mu2`` (N,) are each robot's weights (default: the parameters'). Robots with
        a non-finite pose or a virtual point on the polar centre are ``stopped``; robots with a
        non-finite pose are not obstacles for the others. ``hold`` = ``(held (N,), gates (N, 2),
        senses (N,))`` (``deadlock.admission: supervisor``): the held robots follow the holding
        rule (:mod:`~wpfcbf_ros.control.holding`; deadlock state ``hold``), the others the FCBF.
        With ``mode: filter``, ``nominal`` (N, 2) is every robot's nominal command (required;
        ``hold`` is ignored).
        """
        v = self.view
        poses = np.asarray(poses, dtype=float)
        n = len(poses)
        l = v.nid.l  # noqa: E741
        phi = poses[:, 2]
        finite = np.isfinite(poses).all(axis=1)
        cos_phi, sin_phi = np.cos(phi), np.sin(phi)
        r = np.empty((n, 2))
        r[:, 0], r[:, 1] = poses[:, 0] + l * cos_phi, poses[:, 1] + l * sin_phi
        r[~finite] = 0.0
        active = finite & self.barrier.is_defined(r[:, 0], r[:, 1])
        ids = active.nonzero()[0]
        mu1 = _of_robots(v.barrier.mu1 if mu1 is None else mu1, n, ids)
        mu2 = _of_robots(v.barrier.mu2 if mu2 is None else mu2, n, ids)
        ra, pa = r[ids], phi[ids]
        barrier = self.barrier
        terms = barrier.polar_terms(ra[:, 0], ra[:, 1])     # once: heading, Upsilon, detours
        grad_omega = barrier.omega_gradient_of(terms) if v.heading.mode == 'gradient' else None
        phi_term = np.full(n, 0.0)
        phi_term[ids] = v.heading.phi_term if grad_omega is None else \
            barrier.outward_heading_of(terms, grad_omega)
        state = barrier.evaluate_of(terms, pa, phi_term[ids], l, mu1, mu2)
        lie = state.lie
        upsilon = state.value
        pairs, counts, close = self._neighbour_pairs(r, finite)
        self._pairs = pairs
        rows = self._builder.build(lie, upsilon, ra, cos_phi[ids], sin_phi[ids],
                                   _owned_by(pairs, ids, n), leave_out_implied=True)
        if v.mode == 'filter':
            if nominal is None:
                raise ValueError('mode filter: every robot needs a nominal command')
            u, status, slack, active = self._filter(rows, np.asarray(nominal, dtype=float)[ids],
                                                    lie, upsilon, ra, cos_phi, sin_phi, ids)
            return _fleet_result(n, ids, u, status, upsilon, lie, slack, phi_term, counts,
                                 np.zeros(n, dtype=np.int8), active)
        fcbf, hard = rows.split(RowKind.FCBF)
        b = fcbf.h[0]
        detector = self._detector
        if detector is None or len(detector.best) != n:
            detector = self._detector = StallDetector(n, v.deadlock, v.rate_hz)
        full_upsilon = np.zeros(n)
        full_upsilon[ids] = upsilon
        held = None if hold is None or self.entry is None else np.asarray(hold[0], dtype=bool)
        deadlock = detector.update(full_upsilon,
                                   close if held is None else close & ~held).astype(np.int8)
        if held is not None:
            detector.restart(held)       # a fresh window from admission on
            deadlock[held] = StallState.HOLD
        deadlock[~active] = StallState.NONE
        # int(): numpy compares with, and fills from, an IntEnum member several times slower
        detour = deadlock[ids] == int(StallState.DETOUR)
        u = np.zeros((len(ids), 2))
        ok = np.zeros(len(ids), dtype=bool)
        status = np.full(len(ids), int(QpStatus.STOPPED), dtype=np.int8)
        slack = np.zeros(len(ids))
        if held is not None and held[ids].any():
            assert hold is not None and self.entry is not None, 'robots are held only then'
            k = held[ids].nonzero()[0]
            uk, okk, sk = hold_commands(self.entry, ra[k], pa[k], np.asarray(hold[1])[ids[k]],
                                        np.asarray(hold[2])[ids[k]], close[ids[k]],
                                        *hard.stacked(k), v.admission, v.deadlock.outward,
                                        v.fcbf.gamma, l)
            hit = k[okk]
            u[hit], ok[hit], slack[hit], status[hit] = uk[okk], True, sk[okk], QpStatus.OPTIMAL
        # The FCBF row asking more than the actuators can give: the all-hard rung is infeasible.
        support = self._builder.actuators.support(lie[:, 0], lie[:, 1])
        possible = b <= support + FEASIBILITY_TOLERANCE * (1.0 + np.abs(b))
        if len(self._relaxed) != n:
            self._relaxed = np.zeros(n, dtype=bool)
        likely = ~possible | self._relaxed[ids]
        # a neighbour within the activation reach: its safety row may leave no room for the FCBF
        crowded = likely | close[ids]
        self._relaxed[:] = False

        def ladder(todo: np.ndarray, extra: Sequence[Problem] = ()) -> List[Answer]:
            """
            Solve robots ``todo`` (a mask) down the ladder; return the answers to ``extra``.

            The all-hard rung, and ``extra``, in one call, with the FCBF-relaxed rung of the
            robots that may need it when they fit in that call
            (:func:`~wpfcbf_ros.control.exact2d.joins`): those likely to (the all-hard rung
            infeasible for sure, or last step) and those with a neighbour within the activation
            reach, else the likely ones alone. Then the relaxed rung of any other robot that
            needs it, and robot by robot what is left. A robot's answers are the same whichever
            call solves its rungs; guessing more makes the call a little dearer and a second
            call (about as dear as the first) rarer.
            """
            maybe = (todo & possible).nonzero()[0]
            joined = maybe.size + sum(h.shape[1] for _, _, h in extra)
            guess = (todo & crowded).nonzero()[0]
            if not joins(joined + guess.size):
                guess = (todo & likely).nonzero()[0]
                if not joins(joined + guess.size):
                    guess = guess[:0]
            relaxed = _RelaxedRung(lie, b, hard, guess)
            answers = min_norm_2d_joint([(rows.g0[:, maybe], rows.g1[:, maybe],
                                          rows.h[:, maybe]), *relaxed.rows(), *extra])
            u[maybe], ok[maybe] = answers[0]
            status[maybe[ok[maybe]]] = QpStatus.OPTIMAL
            rest = (todo & ~ok).nonzero()[0]
            self._relaxed[ids[rest]] = True
            if rest.size:
                u1, ok1 = relaxed.solutions(answers[1:len(answers) - len(extra)], rest)
                hit = rest[ok1]
                u[hit] = u1[ok1]
                status[hit] = QpStatus.FCBF_RELAXED
                slack[hit] = row_slack(lie[hit], b[hit], u[hit])
                for k in rest[~ok1]:
                    robot = int(ids[k])
                    sol = self._fallback.solve(self._builder.build_robot(
                        lie[k], upsilon[k], ra[k], cos_phi[robot], sin_phi[robot],
                        self._robot_pairs(robot)))
                    u[k], status[k], slack[k] = sol.u, sol.status, sol.fcbf_slack
            return answers[len(answers) - len(extra):]

        if not detour.any():
            ladder(~ok)
        else:
            # the detours join the ladder's call; a robot whose detour fails goes down after
            d = detour.nonzero()[0]
            grad = (barrier.omega_gradient_of(terms) if grad_omega is None else grad_omega)[d]
            self._choose_senses(detector, ids[d], grad)
            tracking = detour_problem(grad, pa[d], detector.sense[ids[d]], close[ids[d]],
                                      lie[d], b[d], *hard.stacked(d), v.deadlock, l)
            ud, okd = tracking.solution(ladder(~ok & ~detour, tracking.rows()))
            hit = d[okd]
            u[hit], ok[hit] = ud[okd], True
            slack[hit] = row_slack(lie[hit], b[hit], u[hit])
            status[hit] = np.where(slack[hit] > ROW_TOLERANCE, int(QpStatus.FCBF_RELAXED),
                                   int(QpStatus.OPTIMAL))
            if not okd.all():
                failed = np.zeros(len(ids), dtype=bool)
                failed[d[~okd]] = True
                ladder(failed)
        return _fleet_result(n, ids, u, status, upsilon, lie, slack, phi_term, counts, deadlock)

    def _filter(self, rows: QpRows, nominal: np.ndarray, lie: np.ndarray, upsilon: np.ndarray,
                ra: np.ndarray, cos_phi: np.ndarray, sin_phi: np.ndarray, ids: np.ndarray):
        """
        Filter the nominal commands of robots ``ids``: ``u``, statuses, slacks, active rows.

        In ``w = u - u_nom`` the all-hard rung by the batched enumeration; with
        ``filter.keep_fcbf`` the FCBF-relaxed rung likewise; any robot left robot by robot
        (:meth:`~wpfcbf_ros.control.exact_qp.ExactQp.solve` with the nominal as reference).
        """
        keep = self.view.filter.keep_fcbf
        if not keep:
            rows = rows.lifted(RowKind.FCBF)
        k = len(ids)
        shifted = rows.h - (rows.g0 * nominal[:, 0] + rows.g1 * nominal[:, 1])
        w, ok = min_norm_2d_by_row(rows.g0, rows.g1, shifted)
        status = np.where(ok, int(QpStatus.OPTIMAL), int(QpStatus.STOPPED)).astype(np.int8)
        slack = np.zeros(k)
        rest = (~ok).nonzero()[0]
        if keep and rest.size:
            fcbf, hard = rows.split(RowKind.FCBF)
            b = fcbf.h[0, rest] - np.einsum('nd,nd->n', lie[rest], nominal[rest])
            hard_h = hard.h[:, rest] - (hard.g0[:, rest] * nominal[rest, 0]
                                        + hard.g1[:, rest] * nominal[rest, 1])
            w1, ok1 = min_penalised_2d_by_row(lie[rest], b, FCBF_WEIGHT, hard.g0[:, rest],
                                              hard.g1[:, rest], hard_h)
            hit = rest[ok1]
            w[hit], ok[hit], status[hit] = w1[ok1], True, QpStatus.FCBF_RELAXED
            slack[hit] = row_slack(lie[hit], b[ok1], w[hit])
        u = np.where(ok[:, None], w + nominal, 0.0)
        u[ok] = _within_actuators(u[ok], self._builder.actuators)
        for i in (~ok).nonzero()[0]:
            robot = int(ids[i])
            robot_rows = self._builder.build_robot(lie[i], upsilon[i], ra[i], cos_phi[robot],
                                                   sin_phi[robot], self._robot_pairs(robot))
            sol = self._fallback.solve(robot_rows if keep else robot_rows.lifted(RowKind.FCBF),
                                       nominal[i])
            u[i], status[i], slack[i] = sol.u, sol.status, sol.fcbf_slack
        norms = np.hypot(rows.g0, rows.g1)
        tight = (norms > 0.0) & (rows.g0 * u[:, 0] + rows.g1 * u[:, 1] - rows.h
                                 <= ACTIVE_TOLERANCE * norms)
        active = np.stack([(tight & (rows.kind == int(kind))).sum(axis=0) for kind in FAMILIES],
                          axis=-1)
        active[status == int(QpStatus.STOPPED)] = 0
        return u, status, slack, active

    def _choose_senses(self, detector: StallDetector, robots: np.ndarray,
                       grad: np.ndarray) -> None:
        """Pick the sense of the detours that start now (``deadlock.choose_senses``)."""
        started = detector.started[robots]
        if not started.any():
            return
        dx, dy, squared, _, src = self._pairs
        starting = robots[started]
        near = (np.isin(src, starting) & (squared <= self._reach**2)).nonzero()[0]
        diff = np.stack((dx[near], dy[near]), axis=-1)
        detector.sense[starting] = choose_senses(
            grad[started], detector.sense[starting], self.view.deadlock.outward,
            np.searchsorted(starting, src[near]), diff / np.sqrt(squared[near])[:, None])


class _RelaxedRung:
    """
    The FCBF-relaxed rung of robots ``guess`` (sorted), built before it is known who needs it.

    ``lie`` (k, 2) and ``b`` (k,) are every robot's FCBF row, ``hard`` the other rows.
    :meth:`rows` gives the guessed robots' problems, to join the all-hard rung's call
    (:func:`~wpfcbf_ros.control.exact2d.min_norm_2d_joint`); :meth:`solutions` the answers of
    the robots that turn out to need the rung: the guessed ones from that call, any other from
    a call of its own. Either way a robot's answer is
    :func:`~wpfcbf_ros.control.exact2d.min_penalised_2d_by_row`'s.
    """

    def __init__(self, lie: np.ndarray, b: np.ndarray, hard: QpRows, guess: np.ndarray) -> None:
        self.lie, self.b, self.hard, self.guess = lie, b, hard, guess
        self.problem = PenalisedRows.of(lie[guess], b[guess], FCBF_WEIGHT, hard.g0[:, guess],
                                        hard.g1[:, guess], hard.h[:, guess]) \
            if guess.size else None

    def rows(self) -> List[Problem]:
        """Return the guessed robots' problems as min-norm rows, or none without a guess."""
        return [] if self.problem is None else [self.problem[:3]]

    def solutions(self, answers: Sequence[Answer], robots: np.ndarray) -> Answer:
        """Return ``u`` and ``feasible`` of ``robots`` (sorted), from the answers to ``rows()``."""
        k = len(self.b)
        u, ok, known = np.zeros((k, 2)), np.zeros(k, dtype=bool), np.zeros(k, dtype=bool)
        if self.problem is not None:
            (z, feasible), = answers
            u[self.guess], ok[self.guess] = self.problem.solution(z), feasible
            known[self.guess] = True
        missed = robots[~known[robots]]
        if missed.size:
            hard = self.hard
            u[missed], ok[missed] = min_penalised_2d_by_row(
                self.lie[missed], self.b[missed], FCBF_WEIGHT, hard.g0[:, missed],
                hard.g1[:, missed], hard.h[:, missed])
        return u[robots], ok[robots]


def _within_actuators(u: np.ndarray, actuators: ActuatorLimits) -> np.ndarray:
    """
    Return commands ``u`` (k, 2), those a hair outside the actuator rows scaled onto them.

    What :class:`~wpfcbf_ros.control.exact_qp.ExactQp` does to one robot's answer.
    """
    over = np.max((u @ actuators.g.T) / actuators.h, axis=1, initial=0.0)
    scale = np.where(over > 1.0, over * (1.0 + 1e-12), 1.0)
    return u / scale[:, None]


def _fleet_result(n: int, ids: np.ndarray, u: np.ndarray, status: np.ndarray,
                  upsilon: np.ndarray, lie: np.ndarray, slack: np.ndarray, phi_term: np.ndarray,
                  counts: np.ndarray, deadlock: np.ndarray,
                  active: Optional[np.ndarray] = None) -> FleetResult:
    """Return the answers of robots ``ids`` of n as a :class:`FleetResult` (the others stopped)."""
    if len(ids) == n:                    # every robot's answer is in place already
        return FleetResult(u[:, 0], u[:, 1], status, upsilon, np.hypot(lie[:, 0], lie[:, 1]),
                           slack, phi_term, counts, deadlock, active)
    out_u = np.zeros((n, 2))
    out_u[ids] = u
    out_status = np.full(n, int(QpStatus.STOPPED), dtype=np.int8)
    out_status[ids] = status
    full = {name: np.zeros(n) for name in ('upsilon', 'lie', 'slack')}
    full['upsilon'][ids] = upsilon
    full['lie'][ids] = np.hypot(lie[:, 0], lie[:, 1])
    full['slack'][ids] = slack
    out_active = None
    if active is not None:
        out_active = np.zeros((n, len(FAMILIES)), dtype=int)
        out_active[ids] = active
    return FleetResult(out_u[:, 0], out_u[:, 1], out_status, full['upsilon'], full['lie'],
                       full['slack'], phi_term, counts, deadlock, out_active)


def _of_robots(values: Any, n: int, ids: np.ndarray) -> np.ndarray:
    """Return the values of robots ``ids`` of n from ``values``, one number or one per robot."""
    values = np.asarray(values)
    return values[ids] if values.shape == (n,) else np.broadcast_to(values, (n,))[ids]


def _owned_by(pairs: Pairs, ids: np.ndarray, n: int) -> Pairs:
    """Return the pairs of robots ``ids`` (sorted) of n, each owner numbered by its place there."""
    if len(ids) == n:
        return pairs
    place = np.full(n, -1)
    place[ids] = np.arange(len(ids))
    owner = place[pairs.owner]
    mine = owner >= 0
    return Pairs(pairs.dx[mine], pairs.dy[mine], pairs.squared[mine], pairs.distance,
                 owner[mine])
