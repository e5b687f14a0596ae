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
Kinematic unicycle fleet with the Robotarium's rules, vectorised over robots.

The simulator only integrates and checks: forward Euler with the heading wrapped, commands
saturated to the actuator limits, a robot whose last command is older than ``cmd_timeout``
stopped, and per step the collisions (collision centres ``collision.offset`` ahead of each robot
closer than ``collision.distance``) and wall violations (a robot centre outside the arena).
"""

from dataclasses import dataclass
from typing import Any, Mapping, Tuple, TYPE_CHECKING

import numpy as np

from wpfcbf_ros.core.angles import wrap_angle
from wpfcbf_ros.params.schema import SIMULATOR
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import SimulatorParameters

if TYPE_CHECKING:
    from scipy.spatial import cKDTree

__all__ = ['StepReport', 'UnicycleFleet', 'collision_centres']

#: Above this many robots, pairs are found with a k-d tree instead of all pairs.
ALL_PAIRS_LIMIT = 64


@dataclass(frozen=True)
class StepReport:
    """
    What one step found.

    Attributes
    ----------
    time : float
        Simulated time after the step (s).
    collisions : tuple of (int, int)
        Index pairs ``i < j`` in collision after the step.
    wall_violations : tuple of int
        Robots whose centre is outside the arena after the step.
    timed_out : tuple of int
        Robots stopped because their last command is too old (robots that never had a
        command are stopped too, but not reported).
    saturated : tuple of int
        Robots whose command was saturated.
    min_pair_distance : float
        Smallest distance between collision centres (inf for one robot).

    """

    time: float
    collisions: Tuple[Tuple[int, int], ...]
    wall_violations: Tuple[int, ...]
    timed_out: Tuple[int, ...]
    saturated: Tuple[int, ...]
    min_pair_distance: float


def collision_centres(poses: np.ndarray, offset: float) -> np.ndarray:
    """Return the points ``offset`` ahead of each robot centre, (N, 2), of poses (N, 3)."""
    phi = poses[:, 2]
    return poses[:, :2] + offset * np.stack((np.cos(phi), np.sin(phi)), axis=-1)


class UnicycleFleet:
    """
    N unicycles integrated together.

    Parameters
    ----------
    params : mapping
        Simulator parameters (``robots``, ``initial_poses``, ``dt``, ``cmd_timeout``,
        ``actuator.*``, ``arena.*``, ``collision.*``); validated.

    """

    def __init__(self, params: Mapping[str, Any]) -> None:
        self.params = validate_parameters(SIMULATOR, params)
        #: The parameters, typed.
        self.view = SimulatorParameters.from_values(self.params)
        self.names: Tuple[str, ...] = self.view.robots
        n = len(self.names)
        self.poses = np.asarray(self.view.initial_poses, dtype=float).reshape(n, 3).copy()
        self.poses[:, 2] = wrap_angle(self.poses[:, 2])
        self.commands = np.zeros((n, 2))
        self.command_time = np.full(n, -np.inf)
        self.applied = np.zeros((n, 2))
        self.time = 0.0
        self._pairs = np.triu_indices(n, k=1) if n <= ALL_PAIRS_LIMIT else None
        self._nearest_hint = np.inf

    def set_command(self, index: int, v: float, omega: float, stamp: float) -> None:
        """Store robot ``index``'s command, received at simulated time ``stamp``."""
        if not (np.isfinite(v) and np.isfinite(omega)):
            v, omega = 0.0, 0.0
        self.commands[index] = (v, omega)
        self.command_time[index] = stamp

    def set_pose(self, index: int, x: float, y: float, phi: float) -> None:
        """Put robot ``index`` at ``(x, y, phi)``, at rest until its next command."""
        self.poses[index] = (x, y, wrap_angle(phi))
        self.commands[index] = 0.0
        self.applied[index] = 0.0

    def placement_error(self, index: int, x: float, y: float, phi: float) -> str:
        """
        Return why robot ``index`` may not be put at ``(x, y, phi)``, or ''.

        The centre must be inside the arena (when it is enabled), and the collision centre at
        least ``collision.distance`` from every other robot's.
        """
        arena, collision = self.view.arena, self.view.collision
        if arena.enabled:
            xmin, xmax, ymin, ymax = arena.bounds
            if not (xmin <= x <= xmax and ymin <= y <= ymax):
                return f'outside the arena {list(arena.bounds)}'
        others = np.delete(self.collision_centres(), index, axis=0)
        centre = collision_centres(np.array([[x, y, phi]]), collision.offset)[0]
        if len(others) and np.hypot(*(others - centre).T).min() < collision.distance:
            return 'in collision with another robot'
        return ''

    def set_commands(self, v: np.ndarray, omega: np.ndarray, stamp: float) -> None:
        """Store every robot's command at once (non-finite commands become zero)."""
        commands = np.stack((v, omega), axis=-1)
        self.commands[:] = np.where(np.isfinite(commands).all(axis=1)[:, None], commands, 0.0)
        self.command_time[:] = stamp

    def saturate(self, commands: np.ndarray) -> np.ndarray:
        """Apply the actuator limits to commands (N, 2); the wheel model keeps the turn ratio."""
        actuator = self.view.actuator
        vmax = actuator.max_linear_speed
        v, w = commands[:, 0], commands[:, 1]
        if actuator.model == 'wheel':
            half = 0.5 * actuator.base_length
            with np.errstate(over='ignore'):    # a command beyond the float range: scale 0
                need = np.abs(v) + half * np.abs(w)
            scale = np.where(need > vmax, vmax / np.maximum(need, 1e-300), 1.0)
            return commands * scale[:, None]
        wmax = actuator.max_angular_speed
        return np.stack((np.clip(v, -vmax, vmax), np.clip(w, -wmax, wmax)), axis=-1)

    def step(self) -> StepReport:
        """Advance one ``dt`` with forward Euler and report what the rules found."""
        dt = self.view.dt
        stale = (self.time - self.command_time) > self.view.cmd_timeout
        commands = np.where(stale[:, None], 0.0, self.commands)
        applied = self.saturate(commands)
        saturated = np.any(np.abs(applied - commands) > 1e-12, axis=1)
        phi = self.poses[:, 2]
        self.poses[:, 0] += applied[:, 0] * np.cos(phi) * dt
        self.poses[:, 1] += applied[:, 0] * np.sin(phi) * dt
        self.poses[:, 2] = wrap_angle(phi + applied[:, 1] * dt)
        self.applied = applied
        self.time += dt
        collisions, distance = self.collisions()
        lost = stale & np.isfinite(self.command_time)
        return StepReport(self.time, collisions, self.wall_violations(),
                          tuple(np.flatnonzero(lost).tolist()),
                          tuple(np.flatnonzero(saturated).tolist()), distance)

    def collision_centres(self) -> np.ndarray:
        """Points ``collision.offset`` ahead of each robot centre, (N, 2)."""
        return collision_centres(self.poses, self.view.collision.offset)

    def collisions(self) -> Tuple[Tuple[Tuple[int, int], ...], float]:
        """
        Pairs closer than ``collision.distance`` and the smallest pair distance.

        In a large fleet the pairs are searched only when the smallest distance is not clearly
        above the limit.
        """
        if len(self.names) < 2:
            return (), float('inf')
        c = self.collision_centres()
        limit = self.view.collision.distance
        if self._pairs is None:
            # scipy.spatial is imported only by fleets this large: it is a third of a node's
            # start-up (every node imports this module, which small fleets do not need).
            from scipy.spatial import cKDTree  # noqa: PLC0415
            tree = cKDTree(c)
            nearest = self._nearest_pair(tree, c)
            if nearest > limit * (1.0 + 1e-9):           # far beyond rounding: no pair closer
                return (), nearest
            close = tree.query_pairs(np.nextafter(limit, 0.0), output_type='ndarray')
            return tuple(map(tuple, close.tolist())), nearest
        i, j = self._pairs
        d = np.hypot(*(c[i] - c[j]).T)
        hit = d < limit
        return tuple(zip(i[hit].tolist(), j[hit].tolist(), strict=True)), float(d.min())

    def _nearest_pair(self, tree: 'cKDTree', c: np.ndarray) -> float:
        """
        Return the smallest distance between points ``c`` of ``tree``.

        The pairs within a little more than the last step's smallest distance are searched
        first (robots move a few mm per step); only when there are none is every point's
        nearest neighbour queried. The distance is computed as the tree computes it.
        """
        if np.isfinite(self._nearest_hint):
            pairs = tree.query_pairs(1.1 * self._nearest_hint + 0.01, output_type='ndarray')
            if len(pairs):
                d = c[pairs[:, 0]] - c[pairs[:, 1]]
                self._nearest_hint = float(np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]).min())
                return self._nearest_hint
        distances, _ = tree.query(c, k=2)
        self._nearest_hint = float(np.asarray(distances)[:, 1].min())
        return self._nearest_hint

    def wall_violations(self) -> Tuple[int, ...]:
        """Robots whose centre is outside the arena bounds."""
        if not self.view.arena.enabled:
            return ()
        xmin, xmax, ymin, ymax = self.view.arena.bounds
        x, y = self.poses[:, 0], self.poses[:, 1]
        out = (x < xmin) | (x > xmax) | (y < ymin) | (y > ymax)
        return tuple(np.flatnonzero(out).tolist())

    def pose(self, index: int) -> Tuple[float, float, float]:
        """Return x, y and phi of robot ``index`` as floats."""
        x, y, phi = (float(v) for v in self.poses[index])
        return x, y, phi
