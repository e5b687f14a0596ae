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

"""Repeat-and-summarise timing: a median and a p99 after a warm-up."""

import time
from typing import Callable, Dict

import numpy as np

__all__ = ['measure']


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
