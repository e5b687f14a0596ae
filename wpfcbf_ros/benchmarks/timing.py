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

"""Repeat-and-summarise timing (a median and a p99 after a warm-up), and message latencies."""

import time
from typing import Callable, Dict, Sequence, Tuple

import numpy as np

__all__ = ['measure', 'odometry_to_command']


def measure(call: Callable[[], object], repeats: int, warmup: int) -> Dict[str, float]:
    """Return ``{'median_s', 'p99_s'}`` of ``repeats`` timed calls after ``warmup`` calls."""
    for _ in range(warmup):
        call()
    times = np.empty(repeats)
    clock = time.perf_counter
    for k in range(repeats):
        start = clock()
        call()
        times[k] = clock() - start
    return {'median_s': float(np.median(times)), 'p99_s': float(np.percentile(times, 99))}


def odometry_to_command(odom_sent: Sequence[int],
                        commands: Sequence[Tuple[int, int]]) -> np.ndarray:
    """
    Return, for each odometry publication, the time until the next command is received (ns).

    ``odom_sent`` are the odometry's publication times, ``commands`` the (publication,
    reception) times of the commands. The next command is the first one published at or after
    the odometry; odometry with no command after it is left out.
    """
    sent = np.sort(np.asarray(odom_sent, dtype=np.int64))
    if not len(commands):
        return np.empty(0, dtype=np.int64)
    pairs = np.asarray(sorted(commands), dtype=np.int64)
    nxt = np.searchsorted(pairs[:, 0], sent, side='left')
    kept = nxt < len(pairs)
    return pairs[nxt[kept], 1] - sent[kept]
