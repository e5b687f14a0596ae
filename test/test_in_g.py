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

"""The campaign's record of robots in G and of their heading over the whole time in G."""

import math

import numpy as np
import pytest

from wpfcbf_ros.runs.in_g import InGRecord

SIGMA3, P = math.pi / 20, 4
BOUND = SIGMA3 / 100.0 ** 0.25


def test_only_steps_in_g_count_and_the_worst_is_kept():
    record = InGRecord(3, SIGMA3, P)
    mu2 = np.full(3, 100.0)
    phi_term = np.zeros(3)
    record.update(np.array([0.1, -0.2, 0.0]), np.array([0.5, 2.0, -0.8]) * BOUND, phi_term, mu2)
    record.update(np.array([0.2, 0.1, -0.1]), np.array([0.2, 0.9, 3.0]) * BOUND, phi_term, mu2)
    np.testing.assert_allclose(record.worst, [0.5, 0.9, 0.8])
    assert record.worst_ratio == pytest.approx(0.9)
    assert record.robots_in_g == 2


def test_the_bound_is_that_of_each_robots_own_mu2_and_the_error_is_wrapped():
    record = InGRecord(2, SIGMA3, P)
    record.update(np.array([0.0, 0.0]), np.array([math.pi - 0.01, 0.1]),
                  np.array([-math.pi + 0.01, 0.0]), np.array([100.0, 1e-4]))
    np.testing.assert_allclose(record.worst, [0.02 / BOUND, 0.1 / (SIGMA3 / 1e-4 ** 0.25)])


def test_a_fleet_never_in_g_has_no_ratio():
    record = InGRecord(2, SIGMA3, P)
    record.update(np.array([-1.0, -0.5]), np.array([3.0, 3.0]), np.zeros(2), np.full(2, 100.0))
    assert record.worst_ratio == 0.0 and record.robots_in_g == 0
