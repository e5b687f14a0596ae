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
Median and p99 time of one ``FcbfController.compute`` call with 0, 5 and 19 neighbours.

usage: python bench/controller_step.py [--calls N]
"""

import argparse
import math
import time

import numpy as np

from wpfcbf_ros import FcbfController


def neighbour_ring(pose, count, radius=0.45):
    """Neighbours on a ring around the robot, all within the default neighbour radius."""
    angles = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    return [(pose[0] + radius * math.cos(a) * (1 + 0.8 * (k % 2)),
             pose[1] + radius * math.sin(a) * (1 + 0.8 * (k % 2)), a)
            for k, a in enumerate(angles)]


def time_step(count, calls):
    """Return per-call times (s) of a controller with ``count`` neighbours, after a warm-up."""
    pose = (0.6, -0.5, -1.2)
    neighbours = neighbour_ring(pose, count)
    ctl = FcbfController({'safety.neighbour_radius': 1.0})
    rng = np.random.default_rng(0)
    jitter = rng.normal(scale=1e-3, size=(calls + 50, 3))
    times = []
    for k in range(calls + 50):
        p = (pose[0] + jitter[k, 0], pose[1] + jitter[k, 1], pose[2] + jitter[k, 2])
        start = time.perf_counter()
        ctl.compute(p, neighbours)
        if k >= 50:
            times.append(time.perf_counter() - start)
    return np.array(times)


def main():
    """Print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--calls', type=int, default=2000)
    args = parser.parse_args()
    print(f'{"neighbours":>10} {"median_us":>10} {"p99_us":>10}')
    for count in (0, 5, 19):
        t = time_step(count, args.calls) * 1e6
        print(f'{count:>10d} {np.median(t):>10.1f} {np.percentile(t, 99):>10.1f}')


if __name__ == '__main__':
    main()
