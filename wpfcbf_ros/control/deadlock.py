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
Multi-robot stall detection and its resolution: a detour along the level set.

The paper's Algorithm 1 handles the singular set, where ``L_g Upsilon`` vanishes. A fleet has a
second deadlock: several robots reach the same stretch of the boundary of G, the first ones
enter and stop, and the others sit at the safety distance behind them, where the
minimum-norm QP has no reason to move sideways. They can only turn, and their Upsilon stops
improving.

Detection (always on, reported in the status): a robot is *stalled* when
Upsilon < -``deadlock.progress`` (clearly outside G: a robot that has arrived and is nudged a
hair out of it is not stalled), its best Upsilon has not improved by ``deadlock.progress`` for
``deadlock.window`` seconds, and a neighbour's virtual point is within
``safety.distance + deadlock.activation``.

Resolution (``deadlock.resolution: true``): a stalled robot *detours* for
``deadlock.detour_time`` seconds. Its virtual point tracks a nominal velocity of
``deadlock.detour_speed`` in the direction ``s t + beta n`` (normalised): ``t`` the tangent of
the level set of Omega through it (grad Omega turned by +90 degrees), ``n`` the outward normal,
``beta = deadlock.outward`` while a neighbour is within the activation distance and 0 once
clear of it. The outward part leads around the robots already inside G. The sense ``s``
(+1 or -1) is kept from one detour to the next, so a robot circulates around G until it finds
room, unless it would lead straight at a blocker (:func:`choose_senses`). During the detour the
FCBF row is soft: the objective is ``|R L (u - u_nominal)|^2 + w dist(u, FCBF half-plane)^2``
(errors of the virtual point's velocity, so that turning to slide past a blocker costs no more
than driving) with
``w = deadlock.detour_weight``, i.e. the slack penalised by ``w / |L_g Upsilon|^2``
(scale-free, where the ladder's penalty is 1e4); the safety, wall and actuator rows stay hard.
When the detour ends the robot is back under the paper's FCBF, with its finite-time guarantee
from wherever it is. With
``deadlock.resolution: false`` nothing here changes a command.
"""

from typing import Tuple, Union

import numpy as np

from wpfcbf_ros.constants import StallState
from wpfcbf_ros.control.exact2d import SoftTracking
from wpfcbf_ros.control.ladder import row_slack
from wpfcbf_ros.core.arrays import stacked_pair
from wpfcbf_ros.params.views import ControllerDeadlock

__all__ = ['INTO_BLOCKER', 'StallDetector', 'activation_reach', 'choose_senses',
           'detour_commands', 'detour_direction', 'detour_problem', 'detour_velocity',
           'detour_weight']


class StallDetector:
    """
    Stall detection and detour timing for ``n`` robots, one update per control step.

    Parameters
    ----------
    n : int
        Number of robots.
    deadlock : ControllerDeadlock
        The ``deadlock.*`` parameters (``window``, ``detour_time``, ``progress``,
        ``resolution``).
    rate_hz : float
        Control rate (Hz): one update per step.

    """

    def __init__(self, n: int, deadlock: ControllerDeadlock, rate_hz: float) -> None:
        self.window = max(1, round(deadlock.window * rate_hz))
        self.detour_steps = max(1, round(deadlock.detour_time * rate_hz))
        self.progress = deadlock.progress
        self.resolution = deadlock.resolution
        self.best = np.full(n, -np.inf)
        self.since = np.zeros(n, dtype=np.int64)
        self.detour_left = np.zeros(n, dtype=np.int64)
        #: Sense of each robot's current detour (+1 or -1), and which detours just started.
        self.sense = np.ones(n)
        self.started = np.zeros(n, dtype=bool)

    def update(self, upsilon: np.ndarray, blocked: np.ndarray) -> np.ndarray:
        """
        Advance one step; return each robot's :class:`~wpfcbf_ros.constants.StallState` code.

        ``blocked`` says which robots have a neighbour within the activation distance.
        """
        improved = upsilon > self.best + self.progress
        self.best = np.where(improved, upsilon, self.best)
        self.since = np.where(improved, 0, self.since + 1)
        stalled = (upsilon < -self.progress) & blocked & (self.since >= self.window)
        # int(): numpy takes an IntEnum member several times slower than an int
        state = np.where(stalled, int(StallState.STALLED), int(StallState.NONE))
        if not self.resolution:
            self.started = np.zeros_like(stalled)
        else:
            start = stalled & (self.detour_left == 0)
            self.started = start
            self.detour_left = np.where(start, self.detour_steps, self.detour_left)
            detouring = self.detour_left > 0
            state = np.where(detouring, int(StallState.DETOUR), state)
            self.detour_left = np.maximum(self.detour_left - 1, 0)
            ended = detouring & (self.detour_left == 0)
            # a fresh window after each detour
            self.best = np.where(ended, upsilon, self.best)
            self.since = np.where(ended | detouring, 0, self.since)
        return state

    def update_one(self, upsilon: float, blocked: bool) -> StallState:
        """
        Advance a one-robot detector: :meth:`update` on Python scalars, for the per-robot step.

        Same rule and state as ``update(np.array([upsilon]), np.array([blocked]))[0]`` (tested),
        without a dozen array operations on length-1 arrays.
        """
        best, since, left = float(self.best[0]), int(self.since[0]), int(self.detour_left[0])
        if upsilon > best + self.progress:
            best, since = upsilon, 0
        else:
            since += 1
        stalled = upsilon < -self.progress and blocked and since >= self.window
        state = StallState.STALLED if stalled else StallState.NONE
        started = False
        if self.resolution:
            started = stalled and left == 0
            if started:
                left = self.detour_steps
            if left > 0:
                state = StallState.DETOUR
                left -= 1
                if left == 0:
                    best = upsilon
                since = 0
        self.best[0], self.since[0], self.detour_left[0] = best, since, left
        self.started[0] = started
        return state

    def restart(self, robots: Union[int, np.ndarray]) -> None:
        """Give ``robots`` (an index or a mask) a fresh window: Upsilon's best so far forgotten."""
        self.best[robots] = -np.inf


def detour_direction(grad_omega: np.ndarray, sense: np.ndarray,
                     outward: Union[float, np.ndarray]) -> np.ndarray:
    """Return the unit directions ``s t + beta n`` (normalised) of a detour; (..., 2)."""
    norm = np.maximum(np.hypot(grad_omega[..., 0], grad_omega[..., 1]), 1e-12)
    nx, ny = grad_omega[..., 0] / norm, grad_omega[..., 1] / norm
    dx, dy = -sense * ny + outward * nx, sense * nx + outward * ny
    size = np.hypot(dx, dy)
    return stacked_pair(dx / size, dy / size)


def detour_velocity(direction: np.ndarray, phi: np.ndarray, l: float,  # noqa: E741
                    speed: float) -> np.ndarray:
    """
    Commands (v, omega) that move the virtual point in ``direction`` at ``speed``.

    ``u = (R(phi) L)^-1 r_dot = (d . (cos, sin), d . (-sin, cos) / l) * speed``; (..., 2).
    """
    dx, dy = direction[..., 0], direction[..., 1]
    c, s = np.cos(phi), np.sin(phi)
    return speed * stacked_pair(dx * c + dy * s, (dy * c - dx * s) / l)


#: A sense whose direction has ``d . away`` below this for a blocker leads into it.
INTO_BLOCKER = -0.5


def choose_senses(grad_omega: np.ndarray, current: np.ndarray, outward: float,
                  owner: np.ndarray, away: np.ndarray) -> np.ndarray:
    """
    Senses (+1 or -1) of new detours: each robot's current one, unless it leads into a blocker.

    ``grad_omega`` (k, 2) and ``current`` (k,) per starting robot; ``away`` (m, 2) holds unit
    vectors from each blocking neighbour to its robot ``owner`` (m,). A sense leads into a
    blocker when ``d . away < INTO_BLOCKER`` for one of them; the other sense is then taken if it
    does better. A robot without blockers keeps its sense.
    """
    scores = []
    for sense in (current, -current):
        direction = detour_direction(grad_omega[owner], sense[owner], outward)
        worst = np.full(len(current), np.inf)
        np.minimum.at(worst, owner, np.einsum('ij,ij->i', direction, away))
        scores.append(worst)
    keep = (scores[0] >= INTO_BLOCKER) | (scores[0] >= scores[1])
    return np.where(keep, current, -current)


def detour_weight(lie: np.ndarray, weight: float, l: float) -> np.ndarray:  # noqa: E741
    """
    Slack penalty of a detour, ``weight / |L_g Upsilon S^-1|^2`` for rows ``lie`` (..., 2).

    The detour measures commands through ``S = diag(1, l)`` (the virtual point's velocity), so
    the distance to the FCBF half-plane is measured there too.
    """
    scaled = lie * np.array([1.0, 1.0 / l])
    return weight / np.maximum(np.einsum('...d,...d->...', scaled, scaled), 1e-12)


def activation_reach(safety_distance: float, deadlock: ControllerDeadlock) -> float:
    """Return the distance within which a neighbour blocks a robot (m)."""
    return safety_distance + deadlock.activation


def detour_problem(grad_omega: np.ndarray, phi: np.ndarray, sense: np.ndarray,
                   blocked: np.ndarray, lie: np.ndarray, b: np.ndarray, g: np.ndarray,
                   h: np.ndarray, deadlock: ControllerDeadlock, l: float  # noqa: E741
                   ) -> SoftTracking:
    """Return the detour QPs of :func:`detour_commands` (same arguments), to be solved."""
    outward = np.where(blocked, deadlock.outward, 0.0)
    direction = detour_direction(grad_omega, sense, outward)
    nominal = detour_velocity(direction, phi, l, deadlock.detour_speed)
    return SoftTracking.of(lie, b, detour_weight(lie, deadlock.detour_weight, l), g, h, nominal,
                           omega_scale=l)


def detour_commands(grad_omega: np.ndarray, phi: np.ndarray, sense: np.ndarray,
                    blocked: np.ndarray, lie: np.ndarray, b: np.ndarray, g: np.ndarray,
                    h: np.ndarray, deadlock: ControllerDeadlock, l: float  # noqa: E741
                    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Solve the detour QP of ``k`` robots (the per-robot controller passes ``k = 1``).

    ``lie`` (k, 2) and ``b`` (k,) are the FCBF rows, ``g`` (k, m, 2) and ``h`` (k, m) the other
    rows, one-sided and hard; ``deadlock`` the ``deadlock.*`` parameters and ``l`` the distance
    ``nid.l`` of the virtual point. Returns the commands (k, 2), whether the hard rows were
    feasible (k,) and the FCBF slack (k,); where infeasible the caller goes down the ordinary
    ladder.
    """
    u, ok = detour_problem(grad_omega, phi, sense, blocked, lie, b, g, h, deadlock, l).solve()
    return u, ok, row_slack(lie, b, u)
