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
The whole fleet's control step plus the simulator step, at N robots, in one process.

Robots start on a jittered grid (0.45 m spacing) around the target set, the arena grown with
the fleet so the density stays that of a Robotarium run; the controller is the fleet-scale
:class:`~wpfcbf_ros.fleet.batch.FleetController` (neighbours from a k-d tree). Run as a module
(``python -m wpfcbf_ros.benchmarks.fleet_step N STEPS``) it prints one JSON line with its own
peak resident memory, so that the figure is of that run alone.
"""

import json
import resource
import sys
from typing import Dict

import numpy as np

from wpfcbf_ros.benchmarks.timing import measure
from wpfcbf_ros.fleet.batch import FleetController
from wpfcbf_ros.fleet.simulator import UnicycleFleet

__all__ = ['fleet_layout', 'fleet_step_benchmark']

DT = 0.033


def fleet_layout(robots: int, seed: int = 0):
    """Return initial poses (N, 3) and arena bounds for a fleet of ``robots``."""
    rng = np.random.default_rng(seed)
    side = int(np.ceil(np.sqrt(robots)))
    grid = (np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)[:robots]
            - (side - 1) / 2.0) * 0.45
    grid += rng.uniform(-0.05, 0.05, grid.shape)
    grid[:, 1] += 0.2
    poses = np.column_stack([grid, rng.uniform(-np.pi, np.pi, robots)])
    half = max(1.6, 0.45 * side / 2.0 + 0.5)
    return poses, (-half, half, -half + 0.2, half + 0.2)


def fleet_step_benchmark(robots: int, steps: int, warmup: int = 5) -> Dict[str, float]:
    """Return the median and p99 of one fleet step (ms) and the real-time factor at dt."""
    poses, bounds = fleet_layout(robots)
    names = [f'r{i}' for i in range(robots)]
    sim = UnicycleFleet({'robots': names, 'initial_poses': poses.ravel().tolist(),
                         'arena.bounds': list(bounds), 'dt': DT})
    ctl = FleetController({'arena.bounds': list(bounds)})

    def step():
        res = ctl.compute(sim.poses)
        sim.set_commands(res.v, res.omega, sim.time)
        sim.step()
    t = measure(step, steps, warmup)
    return {'robots': robots, 'median_ms': 1e3 * t['median_s'], 'p99_ms': 1e3 * t['p99_s'],
            'realtime_factor': DT / t['median_s']}


def main() -> None:
    """Measure one fleet size and print JSON with the peak RSS (MiB) of this process."""
    robots, steps = int(sys.argv[1]), int(sys.argv[2])
    row = fleet_step_benchmark(robots, steps)
    row['peak_rss_mib'] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps(row))


if __name__ == '__main__':
    main()
