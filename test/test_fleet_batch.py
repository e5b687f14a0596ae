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

"""The fleet-scale controller computes what one exact controller per robot computes."""

import math

import numpy as np
import pytest

from wpfcbf_ros import FcbfController
from wpfcbf_ros.fleet.batch import FleetController


def per_robot(params, poses, mu1, mu2):
    out = []
    for i in range(len(poses)):
        c = FcbfController({**params, 'qp.solver': 'exact', 'barrier.mu1': float(mu1[i]),
                            'barrier.mu2': float(mu2[i])})
        out.append(c.compute(poses[i], [poses[j] for j in range(len(poses)) if j != i]))
    return out


@pytest.mark.parametrize('params', [{}, {'heading.mode': 'fixed', 'heading.phi_term': 0.7},
                                    {'arena.enabled': False, 'actuator.model': 'box'}])
def test_batch_equals_per_robot(params):
    rng = np.random.default_rng(5)
    n = 40
    poses = np.column_stack([rng.uniform(-1.5, 1.5, n), rng.uniform(-0.95, 0.95, n),
                             rng.uniform(-3, 3, n)])
    mu1 = rng.choice([0.0, 1.0], n)
    mu2 = rng.choice([1e-8, 100.0], n)
    batch = FleetController(params).compute(poses, mu1, mu2)
    names = batch.status_names()
    for i, ref in enumerate(per_robot(params, poses, mu1, mu2)):
        assert names[i] == ref.status, i
        np.testing.assert_allclose([batch.v[i], batch.omega[i]], [ref.v, ref.omega], atol=1e-7)
        assert batch.upsilon[i] == pytest.approx(ref.upsilon, abs=1e-12)
        assert batch.phi_term[i] == pytest.approx(ref.phi_term, abs=1e-12)
        assert batch.neighbours[i] == ref.neighbours_used
    assert len(set(names)) >= 3        # the instance exercises several rungs


def test_undefined_and_non_finite_robots_are_stopped():
    poses = np.array([[0.2, -0.5, 0.0], [math.nan, 0.0, 0.0], [-0.05, -1 / 1.22, 0.0]])
    res = FleetController().compute(poses)
    assert res.status_names()[1:] == ['stopped', 'stopped']
    assert res.v[1] == res.omega[1] == 0.0 and np.all(np.isfinite(res.v))
    assert res.neighbours[0] == 1      # the robot at the polar centre is still an obstacle
