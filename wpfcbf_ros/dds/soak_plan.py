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
The seeded fault schedule of ``wpfcbf soak``, and the poses its resets send robots to.

Faults follow one another every ``gap`` s of simulated time (uniform in :data:`GAP`), from
``warmup`` s to ``duration - cooldown`` s, each of a class drawn uniformly from
:data:`CLASSES`:

- ``controller_kill``: a robot's controller is killed (SIGKILL), and restarted 2 to 5 s later;
- ``supervisor_restart``: the supervisor is killed (SIGKILL), and restarted 1 to 3 s later;
- ``odometry_drop``: a controller receives none of its own odometry for 1 to 4 s;
- ``neighbour_drop``: a controller receives none of one neighbour's odometry for 1 to 4 s,
  while that neighbour drives on;
- ``odometry_delay``: a controller receives its own odometry 0.05 to 0.3 s late, for 2 to 5 s;
- ``reset``: the simulator puts a robot at a random pose (:func:`draw_pose`).

A fault lasts at most 5 s and the next starts at least 6 s after it, so no two overlap and
each recovery is the fault's own. The odometry faults are receiving-side rules
(:mod:`~wpfcbf_ros.dds.faults`) on the controllers, in simulated time, so they hold across a
controller's restarts.
"""

from dataclasses import dataclass
import math
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from wpfcbf_ros.nodes.topics import odom_topic

__all__ = ['CLASSES', 'GAP', 'Fault', 'draw_pose', 'fault_rules', 'plan_faults']

CLASSES = ('controller_kill', 'supervisor_restart', 'odometry_drop', 'neighbour_drop',
           'odometry_delay', 'reset')
#: Simulated seconds between the starts of two faults (uniform).
GAP = (6.0, 14.0)
_LENGTH = {'controller_kill': (2.0, 5.0), 'supervisor_restart': (1.0, 3.0),
           'odometry_drop': (1.0, 4.0), 'neighbour_drop': (1.0, 4.0),
           'odometry_delay': (2.0, 5.0), 'reset': (0.0, 0.0)}
_DELAY = (0.05, 0.3)


@dataclass(frozen=True)
class Fault:
    """
    One scheduled fault, from ``start`` to ``end`` (simulated s).

    ``robot`` is the robot whose controller it hits (none for the supervisor); ``other`` the
    neighbour whose odometry is lost (``neighbour_drop``); ``delay`` the odometry's lateness.
    """

    kind: str
    start: float
    end: float
    robot: str = ''
    other: str = ''
    delay: float = 0.0

    def rule(self) -> Optional[str]:
        """Return the receiving-side ``--inject`` rule of an odometry fault, else None."""
        window = f'{self.start:.3f}:{self.end:.3f}'
        if self.kind == 'odometry_drop':
            return f'in:drop:{odom_topic(self.robot)}:{window}'
        if self.kind == 'neighbour_drop':
            return f'in:drop:{odom_topic(self.other)}:{window}'
        if self.kind == 'odometry_delay':
            return f'in:delay:{odom_topic(self.robot)}:{window}:{self.delay:.3f}'
        return None


def plan_faults(seed: int, robots: Sequence[str], duration: float, *, warmup: float = 20.0,
                cooldown: float = 15.0) -> List[Fault]:
    """
    Return the faults of a soak of ``duration`` simulated s, in order of start.

    Raises
    ------
    ValueError
        Fewer than two robots (a neighbour is needed), or a negative window.

    """
    if len(robots) < 2:
        raise ValueError(f'soak: expected at least 2 robots, got {len(robots)}')
    if warmup < 0.0 or cooldown < 0.0:
        raise ValueError(f'soak: expected warmup, cooldown >= 0, got {warmup}, {cooldown}')
    rng = np.random.default_rng(seed)
    faults: List[Fault] = []
    t = warmup
    while True:
        t += float(rng.uniform(*GAP))
        kind = CLASSES[int(rng.integers(len(CLASSES)))]
        end = t + float(rng.uniform(*_LENGTH[kind]))
        if end > duration - cooldown:
            return faults
        robot, other = (str(r) for r in rng.choice(robots, size=2, replace=False))
        if kind == 'supervisor_restart':
            robot = ''
        faults.append(Fault(kind, t, end, robot, other if kind == 'neighbour_drop' else '',
                            float(rng.uniform(*_DELAY)) if kind == 'odometry_delay' else 0.0))


def fault_rules(faults: Sequence[Fault]) -> Dict[str, List[str]]:
    """Return each controller's ``--inject`` rules for the odometry faults."""
    rules: Dict[str, List[str]] = {}
    for fault in faults:
        rule = fault.rule()
        if rule is not None:
            rules.setdefault(fault.robot, []).append(rule)
    return rules


def draw_pose(rng: np.random.Generator, bounds: Sequence[float], others: np.ndarray, *,
              wall_margin: float, clearance: float, avoid: Tuple[float, float],
              avoid_radius: float, tries: int = 500) -> Optional[Tuple[float, float, float]]:
    """
    Return a random pose ``wall_margin`` inside ``bounds`` and ``clearance`` from ``others``.

    ``others`` are the other robots' (x, y), shape (N, 2). The point ``avoid`` (the barrier's
    polar centre, where Upsilon is undefined) is kept ``avoid_radius`` away. Returns None when
    ``tries`` draws find no such pose.
    """
    xmin, xmax, ymin, ymax = bounds
    lo = np.array((xmin + wall_margin, ymin + wall_margin))
    hi = np.array((xmax - wall_margin, ymax - wall_margin))
    points = rng.uniform(lo, hi, size=(tries, 2))
    ok = np.hypot(*(points - np.asarray(avoid)).T) >= avoid_radius
    if len(others):
        gaps = np.linalg.norm(points[:, None, :] - np.asarray(others)[None, :, :], axis=-1)
        ok &= gaps.min(axis=1) >= clearance
    found = np.flatnonzero(ok)
    if not len(found):
        return None
    x, y = points[found[0]]
    return float(x), float(y), float(rng.uniform(-math.pi, math.pi))
