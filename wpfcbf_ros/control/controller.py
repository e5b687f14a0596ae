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

"""The per-robot FCBF controller: barrier, constraint rows and the QP (paper eq. 15)."""

from dataclasses import dataclass, replace
import math
import time
from typing import (Any, Dict, Iterable, Mapping, Optional, Sequence, Tuple, TYPE_CHECKING,
                    Union)

import numpy as np

from wpfcbf_ros.constants import (QP_STATUSES, QpStatus, ROW_TOLERANCE, STALL_STATES,
                                  StallState)
from wpfcbf_ros.control.deadlock import (activation_reach, choose_senses, detour_commands,
                                         StallDetector)
from wpfcbf_ros.control.exact_qp import ExactQp
from wpfcbf_ros.control.holding import hold_commands
from wpfcbf_ros.control.ladder import QpSolution
from wpfcbf_ros.control.rows import Pairs, RobotRows, RowBuilder, RowKind
from wpfcbf_ros.core.barrier import WeightedPolarBarrier
from wpfcbf_ros.core.entry_geometry import EntryGeometry
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import Barrier, ControllerParameters

if TYPE_CHECKING:                  # osqp is imported only with qp.solver: osqp
    from wpfcbf_ros.control.qp import FcbfQp

__all__ = ['ControlResult', 'FcbfController', 'barrier_from_parameters', 'row_builder']


@dataclass(frozen=True)
class ControlResult:
    """
    One control step's answer; every field is finite.

    Attributes
    ----------
    v, omega : float
        Command (m/s, rad/s); zero when ``status == 'stopped'``.
    status : str
        ``optimal``, ``fcbf_relaxed``, ``safety_relaxed`` or ``stopped``.
    upsilon : float
        Upsilon at the current state (0 when it could not be evaluated).
    lie_norm : float
        ``|L_g Upsilon|`` (Algorithm 1's deadlock test).
    slack : float
        Relaxation of the FCBF row (0 unless ``fcbf_relaxed`` or worse); for a held robot
        (``deadlock == 'hold'``), of the holding ring's keep-out row.
    phi_term : float
        Target heading used (rad).
    safety_slack : float
        Relaxation of the safety rows (0 unless ``safety_relaxed``).
    neighbours_used, neighbours_ignored : int
        Neighbours within ``safety.neighbour_radius``, and neighbours dropped as non-finite.
    solve_time : float
        Wall-clock time of the whole step (s).
    reason : str
        Why the robot is stopped, or what was ignored; empty otherwise.
    deadlock : str
        ``none``, ``stalled`` (a multi-robot stall detected), ``detour`` (being resolved;
        :mod:`~wpfcbf_ros.control.deadlock`) or ``hold`` (not yet admitted into G;
        :mod:`~wpfcbf_ros.control.holding`).
    active : tuple of (str, int)
        Safety filter (:meth:`FcbfController.filter`): how many rows of each family (``fcbf``,
        ``safety``, ``wall``, ``actuator``) hold with equality at the command; empty otherwise.

    """

    v: float
    omega: float
    status: str
    upsilon: float
    lie_norm: float
    slack: float
    phi_term: float
    safety_slack: float = 0.0
    neighbours_used: int = 0
    neighbours_ignored: int = 0
    solve_time: float = 0.0
    reason: str = ''
    deadlock: str = str(StallState.NONE)
    active: Tuple[Tuple[str, int], ...] = ()


def barrier_from_parameters(barrier: Barrier) -> WeightedPolarBarrier:
    """Build the barrier from the ``barrier.*`` parameters."""
    return WeightedPolarBarrier(kappa=barrier.kappa, sigma1=barrier.sigma1,
                                sigma2=barrier.sigma2, sigma3=barrier.sigma3, p=barrier.p,
                                mu1=barrier.mu1, mu2=barrier.mu2)


def row_builder(view: ControllerParameters) -> RowBuilder:
    """Return the row builder of a controller's parameters."""
    return RowBuilder(view.nid.l, view.fcbf, view.safety, view.arena, view.actuator)


def _osqp_backend(neighbours: int) -> 'FcbfQp':
    """
    Return the OSQP backend (``qp.solver: osqp``).

    Imported here, not at the top: with ``qp.solver: exact`` the controller needs no osqp.
    """
    from wpfcbf_ros.control.qp import FcbfQp  # noqa: PLC0415

    return FcbfQp(capacity=max(4, neighbours))


class FcbfController:
    """
    Decentralised QP controller of one robot.

    Parameters
    ----------
    params : mapping, optional
        Controller parameters by their names; the others take their defaults.
        Unknown names and invalid values raise :class:`~wpfcbf_ros.errors.ParameterError`.
    strict : bool
        Reject integers for doubles, as ROS 2 does for YAML files.

    Examples
    --------
    >>> c = FcbfController({'barrier.kappa': 1.22, 'fcbf.gamma': 1.0})
    >>> res = c.compute(pose=(0.78, -0.56, -1.54), neighbours=[(0.83, 0.35, -0.35)])
    >>> res.status
    'optimal'

    """

    def __init__(self, params: Optional[Mapping[str, Any]] = None, strict: bool = False) -> None:
        self._params = validate_parameters(CONTROLLER, params or {}, strict=strict)
        self._apply(self._params, None)

    @property
    def params(self) -> Dict[str, Any]:
        """Return a copy of the current parameters."""
        return dict(self._params)

    @property
    def view(self) -> ControllerParameters:
        """Return the typed view of the current parameters."""
        return self._view

    @property
    def barrier(self) -> WeightedPolarBarrier:
        """Return the barrier with the current weights."""
        return self._barrier

    def set_parameters(self, updates: Mapping[str, Any], strict: bool = False) -> None:
        """Validate and apply ``updates`` atomically; on error nothing changes."""
        params = validate_parameters(CONTROLLER, updates, current=self._params, strict=strict)
        self._apply(params, self._view)
        self._params = params

    def _apply(self, params: Mapping[str, Any], old: Optional[ControllerParameters]) -> None:
        """Rebuild what the validated ``params`` determine; ``old`` is the view before, if any."""
        v = ControllerParameters.from_values(params)
        if old is None or v.deadlock != old.deadlock or v.rate_hz != old.rate_hz:
            self._detector = StallDetector(1, v.deadlock, v.rate_hz)
        if old is None or v.qp.solver != old.qp.solver:
            self._qp: Union[ExactQp, FcbfQp] = ExactQp() if v.qp.solver == 'exact' else \
                _osqp_backend(len(v.neighbours))
        self._barrier = barrier_from_parameters(v.barrier)
        self._entry = EntryGeometry(self._barrier, v.admission.hold_distance) \
            if v.deadlock.admission == 'supervisor' else None
        self._builder = row_builder(v)
        self._reach = activation_reach(v.safety.distance, v.deadlock)
        self._view = v

    def compute(self, pose: Sequence[float], neighbours: Iterable[Sequence[float]] = (),
                phi_term: Optional[float] = None,
                growth: Optional[Sequence[float]] = None,
                hold: Optional[Sequence[float]] = None) -> ControlResult:
        """
        Solve one control step.

        Parameters
        ----------
        pose : (x, y, phi)
            This robot's centre and heading (m, rad).
        neighbours : iterable of (x, y, phi)
            Other robots' centres and headings; non-finite ones are ignored and counted.
        phi_term : float, optional
            Overrides the target heading of ``heading.mode``.
        growth : sequence of float, optional
            Per neighbour, how much its safety distance grows (m): a stale pose's reachable
            set. Without it (or with zeros) the rows are exactly those of fresh poses.
        hold : (gate_x, gate_y, sense), optional
            With ``deadlock.admission: supervisor``, the robot is not admitted into G yet: it
            follows the holding rule towards this gate (:mod:`~wpfcbf_ros.control.holding`)
            instead of the FCBF. Ignored with ``deadlock.admission: off``.

        Returns
        -------
        ControlResult
            Never NaN: a non-finite pose, one too far out to evaluate the barrier, or one whose
            virtual point sits on the polar centre, gives a zero command with status
            ``stopped`` and a reason.

        """
        start = time.perf_counter()
        v = self._view
        x, y, phi = (float(v) for v in pose)
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(phi)):
            return self._stopped(start, f'non-finite pose {(x, y, phi)}')
        if phi_term is not None and not math.isfinite(phi_term):
            return self._stopped(start, f'non-finite phi_term {phi_term}')
        if phi_term is None and v.heading.mode == 'fixed':
            phi_term = v.heading.phi_term
        l = v.nid.l  # noqa: E741
        r = np.array((x + l * math.cos(phi), y + l * math.sin(phi)))
        try:
            state = self._barrier.point(r[0], r[1], phi, l, phi_term)
        except OverflowError:         # finite but absurd (e.g. 1e76 m): Omega^p overflows
            return self._stopped(start, f'pose {(x, y, phi)} too far out to evaluate the '
                                        f'barrier')
        if not state.defined:
            return self._stopped(start, 'virtual point on the polar centre, barrier undefined')
        upsilon, phi_term = state.value, state.phi_term
        lie = np.array((state.lie_v, state.lie_omega))
        diff, squared, ignored, grown = self._neighbour_offsets(neighbours, r, l, growth)
        rows = self._rows(lie, upsilon, r, phi, diff, squared, grown)
        near = squared <= self._reach ** 2
        blocked = bool(near.any())
        if hold is not None and self._entry is not None:
            self._detector.restart(0)      # a fresh window from admission on
            held = self._hold(self._entry, rows, r, phi, hold, blocked) or self._qp.solve(rows)
            return self._result(held, upsilon, lie, float(phi_term), len(squared), ignored,
                                start, StallState.HOLD)
        stall = self._detector.update_one(upsilon, blocked)
        solution = self._detour(rows, r, phi, np.array([blocked]), diff[near], squared[near]) \
            if stall == StallState.DETOUR else None
        if solution is None:
            solution = self._qp.solve(rows)
        return self._result(solution, upsilon, lie, float(phi_term), len(squared), ignored,
                            start, stall)

    def filter(self, pose: Sequence[float], nominal: Sequence[float],
               neighbours: Iterable[Sequence[float]] = (),
               growth: Optional[Sequence[float]] = None) -> ControlResult:
        """
        Return the command nearest to ``nominal`` that the hard rows allow (the safety filter).

        ``min (v - v_nom)^2 + (omega - omega_nom)^2``: the metric of :meth:`compute`'s QP,
        which minimises ``v^2 + omega^2``, on the same rows (safety with ``neighbours``, grown
        by ``growth``; walls; actuator limits) and the same ladder. The FCBF row is among them
        only with ``filter.keep_fcbf``; without it the barrier is still evaluated for the
        status (Upsilon 0 where it is undefined). No stall detection, detour or holding: the
        nominal command's author owns the goal. ``result.active`` counts the rows active at
        the command, by family. A non-finite pose or nominal gives ``stopped``.
        """
        start = time.perf_counter()
        v = self._view
        keep = v.filter.keep_fcbf
        x, y, phi = (float(c) for c in pose)
        reference = np.array(nominal, dtype=float).reshape(2)
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(phi)):
            return self._stopped(start, f'non-finite pose {(x, y, phi)}')
        if not np.isfinite(reference).all():
            return self._stopped(start, f'non-finite nominal command {tuple(reference)}')
        target = v.heading.phi_term if v.heading.mode == 'fixed' else None
        l = v.nid.l  # noqa: E741
        r = np.array((x + l * math.cos(phi), y + l * math.sin(phi)))
        try:
            state = self._barrier.point(r[0], r[1], phi, l, target)
        except OverflowError:
            if keep:
                return self._stopped(start, f'pose {(x, y, phi)} too far out to evaluate the '
                                            f'barrier')
            state = None
        if state is not None and state.defined:
            upsilon, phi_term = state.value, float(state.phi_term)
            lie = np.array((state.lie_v, state.lie_omega))
        elif keep:
            return self._stopped(start, 'virtual point on the polar centre, barrier undefined')
        else:
            upsilon, phi_term, lie = 0.0, 0.0, np.zeros(2)
        diff, squared, ignored, grown = self._neighbour_offsets(neighbours, r, l, growth)
        rows = self._rows(lie, upsilon, r, phi, diff, squared, grown)
        if not keep:
            rows = rows.lifted(RowKind.FCBF)
        solution = self._qp.solve(rows, reference)
        result = self._result(solution, upsilon, lie, phi_term, len(squared), ignored, start,
                              StallState.NONE)
        if solution.status == QpStatus.STOPPED:
            return result
        counts = rows.active(np.array((result.v, result.omega)))
        return replace(result, active=tuple((kind.name.lower(), n) for kind, n in counts.items()),
                       solve_time=time.perf_counter() - start)

    def restart_progress(self) -> None:
        """Forget the stall detector's progress so far (a controller re-enabled after a pause)."""
        self._detector.restart(0)

    def _detour(self, rows: RobotRows, r: np.ndarray, phi: float, blocked: np.ndarray,
                diff: np.ndarray, squared: np.ndarray) -> Optional[QpSolution]:
        """One detour step (:mod:`~wpfcbf_ros.control.deadlock`); None if its hard rows fail."""
        v, detector = self._view, self._detector
        grad = self._barrier.omega_gradient(r[0], r[1])[None, :]
        if detector.started[0]:
            detector.sense = choose_senses(grad, detector.sense, v.deadlock.outward,
                                           np.zeros(len(squared), dtype=int),
                                           diff / np.sqrt(squared)[:, None])
        fcbf, hard = rows.select(RowKind.FCBF), rows.without(RowKind.FCBF)
        u, ok, slack = detour_commands(grad, np.array([phi]), detector.sense, blocked, fcbf.g,
                                       fcbf.h, hard.g[None], hard.h[None], v.deadlock, v.nid.l)
        if not ok[0]:
            return None
        status = QpStatus.FCBF_RELAXED if slack[0] > ROW_TOLERANCE else QpStatus.OPTIMAL
        return QpSolution(u[0], status, float(slack[0]), 0.0, 0)

    def _hold(self, entry: EntryGeometry, rows: RobotRows, r: np.ndarray, phi: float,
              hold: Sequence[float], blocked: bool) -> Optional[QpSolution]:
        """One holding step (:mod:`~wpfcbf_ros.control.holding`); None if its hard rows fail."""
        v = self._view
        hard = rows.without(RowKind.FCBF)
        u, ok, slack = hold_commands(entry, r[None], np.array([phi]),
                                     np.array([hold[:2]], dtype=float),
                                     np.array([hold[2]], dtype=float), np.array([blocked]),
                                     hard.g[None], hard.h[None], v.admission,
                                     v.deadlock.outward, v.fcbf.gamma, v.nid.l)
        if not ok[0]:
            return None
        return QpSolution(u[0], QpStatus.OPTIMAL, float(slack[0]), 0.0, 0)

    def _rows(self, lie: np.ndarray, upsilon: float, r: np.ndarray, phi: float,
              diff: np.ndarray, squared: np.ndarray,
              growth: Optional[np.ndarray] = None) -> RobotRows:
        """Return this robot's rows of one step (:class:`~wpfcbf_ros.control.rows.RowBuilder`)."""
        safety = self._view.safety.distance
        distance = safety if growth is None else safety + growth
        return self._builder.build_robot(lie, upsilon, r, math.cos(phi), math.sin(phi),
                                         Pairs(diff[:, 0], diff[:, 1], squared, distance))

    def qp_rows(self, pose: Sequence[float], neighbours: Iterable[Sequence[float]] = ()):
        """
        Return the all-hard QP that :meth:`compute` solves at this state, as dense arrays.

        ``(A, lower, upper)`` with ``lower <= A u <= upper`` (infinite bounds where one-sided),
        rows in the order FCBF, safety, walls, actuators; the objective is ``|u|^2``. For
        inspection and for benchmarks against other solvers. Raises ValueError where
        :meth:`compute` would stop (non-finite pose, polar centre).
        """
        heading = self._view.heading
        x, y, phi = (float(v) for v in pose)
        l = self._view.nid.l  # noqa: E741
        r = np.array((x + l * math.cos(phi), y + l * math.sin(phi)))
        target = heading.phi_term if heading.mode == 'fixed' else None
        state = self._barrier.point(r[0], r[1], phi, l, target)
        if not (math.isfinite(x) and math.isfinite(y) and state.defined):
            raise ValueError(f'no QP at pose {(x, y, phi)}: the controller stops there')
        diff, squared, _, _ = self._neighbour_offsets(neighbours, r, l)
        a, lower, upper, _ = self._rows(np.array((state.lie_v, state.lie_omega)), state.value, r,
                                        phi, diff, squared).dense()
        return a, lower, upper

    def _neighbour_offsets(self, neighbours: Iterable[Sequence[float]], r: np.ndarray,
                           l: float, growth: Optional[Sequence[float]] = None):  # noqa: E741
        """
        Differences r - r_j to the neighbours in range, their squared norms, # ignored.

        With ``growth``, also each kept neighbour's growth (else None); a neighbour is in
        range when its grown disc reaches within ``safety.neighbour_radius``.
        """
        if not isinstance(neighbours, np.ndarray):
            neighbours = list(neighbours)
        poses = np.array(neighbours, dtype=float).reshape(-1, 3)
        finite = np.isfinite(poses).all(axis=1)
        grown = None if growth is None else np.asarray(growth, dtype=float).reshape(-1)
        ignored = len(poses) - int(np.count_nonzero(finite))
        if ignored:
            poses = poses[finite]
            grown = None if grown is None else grown[finite]
        phi = poses[:, 2]
        diff = np.empty((len(poses), 2))
        diff[:, 0] = r[0] - poses[:, 0] - l * np.cos(phi)
        diff[:, 1] = r[1] - poses[:, 1] - l * np.sin(phi)
        squared = np.einsum('ij,ij->i', diff, diff)
        radius = self._view.safety.neighbour_radius
        near = squared <= (radius if grown is None else radius + grown) ** 2
        if not near.all():
            diff, squared = diff[near], squared[near]
            grown = None if grown is None else grown[near]
        return diff, squared, ignored, grown

    def _result(self, solution: QpSolution, upsilon: float, lie: np.ndarray, phi_term: float,
                used: int, ignored: int, start: float, deadlock: StallState) -> ControlResult:
        reason = f'{ignored} non-finite neighbour(s) ignored' if ignored else ''
        if solution.status == QpStatus.STOPPED:
            reason = '; '.join(filter(None, ('no feasible QP rung', reason)))
        return ControlResult(float(solution.u[0]), float(solution.u[1]),
                             QP_STATUSES[solution.status], upsilon,
                             float(np.hypot(lie[0], lie[1])), solution.fcbf_slack, phi_term,
                             solution.safety_slack, used, ignored, time.perf_counter() - start,
                             reason, STALL_STATES[deadlock])

    @staticmethod
    def _stopped(start: float, reason: str) -> ControlResult:
        return ControlResult(0.0, 0.0, str(QpStatus.STOPPED), 0.0, 0.0, 0.0, 0.0,
                             solve_time=time.perf_counter() - start, reason=reason)
