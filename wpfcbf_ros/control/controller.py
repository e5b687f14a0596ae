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

"""The per-robot FCBF controller: barrier, constraint rows and the QP (paper eq. 15, SPEC §3)."""

from dataclasses import dataclass
import math
import time
from typing import Any, Dict, Iterable, Mapping, Optional, Sequence

import numpy as np

from wpfcbf_ros.control.qp import FcbfQp, QpSolution
from wpfcbf_ros.control.rows import actuator_rows, fcbf_row, safety_rows, wall_rows
from wpfcbf_ros.core.barrier import virtual_point, WeightedPolarBarrier
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import validate_parameters

__all__ = ['ControlResult', 'FcbfController', 'barrier_from_parameters']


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
        Relaxation of the FCBF row (0 unless ``fcbf_relaxed`` or worse).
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


def barrier_from_parameters(params: Mapping[str, Any]) -> WeightedPolarBarrier:
    """Build the barrier from ``barrier.*`` parameters (SPEC §7 names)."""
    return WeightedPolarBarrier(kappa=params['barrier.kappa'], sigma1=params['barrier.sigma1'],
                                sigma2=params['barrier.sigma2'],
                                sigma3=params['barrier.sigma3'], p=params['barrier.p'],
                                mu1=params['barrier.mu1'], mu2=params['barrier.mu2'])


class FcbfController:
    """
    Decentralised QP controller of one robot.

    Parameters
    ----------
    params : mapping, optional
        Controller parameters by their SPEC §7 names; the others take their defaults.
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
        self._apply(self._params)
        self._qp = FcbfQp(capacity=max(4, len(self._params['neighbours'])))

    @property
    def params(self) -> Dict[str, Any]:
        """Return a copy of the current parameters."""
        return dict(self._params)

    @property
    def barrier(self) -> WeightedPolarBarrier:
        """Return the barrier with the current weights."""
        return self._barrier

    def set_parameters(self, updates: Mapping[str, Any], strict: bool = False) -> None:
        """Validate and apply ``updates`` atomically; on error nothing changes."""
        params = validate_parameters(CONTROLLER, updates, current=self._params, strict=strict)
        self._apply(params)
        self._params = params

    def _apply(self, p: Mapping[str, Any]) -> None:
        self._barrier = barrier_from_parameters(p)
        self._actuators = actuator_rows(p['actuator.model'], p['actuator.max_linear_speed'],
                                        p['actuator.base_length'],
                                        p['actuator.max_angular_speed'])
        self._bounds = np.asarray(p['arena.bounds'], dtype=float)

    def compute(self, pose: Sequence[float], neighbours: Iterable[Sequence[float]] = (),
                phi_term: Optional[float] = None) -> ControlResult:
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

        Returns
        -------
        ControlResult
            Never NaN: a non-finite pose, or one whose virtual point sits on the polar centre,
            gives a zero command with status ``stopped`` and a reason.

        """
        start = time.perf_counter()
        p = self._params
        x, y, phi = (float(v) for v in pose)
        if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(phi)):
            return self._stopped(start, f'non-finite pose {(x, y, phi)}')
        l = p['nid.l']  # noqa: E741
        r = np.array(virtual_point(x, y, phi, l))
        if not self._barrier.is_defined(r[0], r[1]):
            return self._stopped(start, 'virtual point on the polar centre, barrier undefined')
        if phi_term is None:
            phi_term = (float(self._barrier.outward_heading(r[0], r[1]))
                        if p['heading.mode'] == 'gradient' else p['heading.phi_term'])
        state = self._barrier.evaluate(r[0], r[1], phi, phi_term, l)
        upsilon = float(state.value)
        lie = np.asarray(state.lie, dtype=float)
        others, ignored = self._neighbour_points(neighbours, r, l)
        solution = self._qp.solve(
            fcbf_row(lie, upsilon, p['fcbf.gamma'], p['fcbf.rho']),
            safety_rows(r, phi, others, l, p['safety.distance'], p['safety.gamma']),
            wall_rows(r, phi, l, self._bounds, p['arena.margin'], p['arena.gamma'])
            if p['arena.enabled'] else None,
            self._actuators)
        return self._result(solution, upsilon, lie, float(phi_term), len(others), ignored,
                            start)

    def _neighbour_points(self, neighbours: Iterable[Sequence[float]], r: np.ndarray,
                          l: float):  # noqa: E741
        poses = np.asarray([tuple(n) for n in neighbours], dtype=float).reshape(-1, 3)
        finite = np.all(np.isfinite(poses), axis=1)
        poses = poses[finite]
        points = np.stack(virtual_point(poses[:, 0], poses[:, 1], poses[:, 2], l), axis=-1)
        near = np.hypot(*(points - r).T) <= self._params['safety.neighbour_radius']
        return points[near], int(np.count_nonzero(~finite))

    def _result(self, solution: QpSolution, upsilon: float, lie: np.ndarray, phi_term: float,
                used: int, ignored: int, start: float) -> ControlResult:
        reason = f'{ignored} non-finite neighbour(s) ignored' if ignored else ''
        if solution.status == 'stopped':
            reason = '; '.join(filter(None, ('no feasible QP rung', reason)))
        return ControlResult(float(solution.u[0]), float(solution.u[1]), solution.status,
                             upsilon, float(np.hypot(lie[0], lie[1])), solution.fcbf_slack,
                             phi_term, solution.safety_slack, used, ignored,
                             time.perf_counter() - start, reason)

    @staticmethod
    def _stopped(start: float, reason: str) -> ControlResult:
        return ControlResult(0.0, 0.0, 'stopped', 0.0, 0.0, 0.0, 0.0,
                             solve_time=time.perf_counter() - start, reason=reason)
