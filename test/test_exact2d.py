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

"""The exact two-unknown QP solvers against quadprog on random instances."""

from hypothesis import example, given, settings, strategies as st
import numpy as np
import pytest

from wpfcbf_ros.control.exact2d import (min_norm_2d, min_norm_2d_batch, min_norm_2d_by_row,
                                        min_norm_2d_joint, min_penalised_2d,
                                        min_penalised_2d_batch, min_tracking_soft_2d_batch)

from qp_oracle import reference


def check_against(u, ref, g, h, atol):
    """
    Compare with quadprog; where it gives up, an answer must still be feasible.

    quadprog declares some thin but feasible strips (two nearly opposite rows) inconsistent;
    the enumeration then finds a point on them, which is checked row by row.
    """
    if ref is None or np.any(g @ ref < h - 1e-9):
        assert u is None or np.all(g @ u >= h - 1e-9)
    else:
        assert u is not None
        np.testing.assert_allclose(u, ref, atol=atol)


@settings(max_examples=400, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 25))
def test_min_norm_matches_quadprog(seed, rows):
    rng = np.random.default_rng(seed)
    g = rng.normal(size=(rows, 2))
    h = rng.normal(size=rows) - 0.3
    u = min_norm_2d(g, h)
    check_against(u, reference(2 * np.eye(2), np.zeros(2), g, h), g, h, 1e-7)


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 12))
@example(seed=1045104, rows=3)          # a thin strip quadprog calls inconsistent
def test_penalised_matches_quadprog(seed, rows):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=2) * 5
    b = abs(rng.normal()) + 0.1
    g = rng.normal(size=(rows, 2))
    h = rng.normal(size=rows) - 0.5
    w = 1e3
    u = min_penalised_2d(a, b, w, g, h)
    # |u|^2 + w (b - a u)^2 = u^T (I + w a a^T) u - 2 w b a u + const
    check_against(u, reference(2 * (np.eye(2) + w * np.outer(a, a)), -2 * w * b * a, g, h), g,
                  h, 1e-6)


def test_zero_rows_only_test_feasibility():
    assert min_norm_2d(np.zeros((1, 2)), np.array([1.0])) is None
    np.testing.assert_array_equal(min_norm_2d(np.zeros((1, 2)), np.array([-1.0])), [0.0, 0.0])


@pytest.mark.parametrize('seed, m', [(8, 9), (9, 5), (10, 16), (11, 28)])
def test_batch_solvers_equal_the_single_ones(seed, m):
    rng = np.random.default_rng(seed)
    n = 300
    g = rng.normal(size=(n, m, 2))
    h = rng.normal(size=(n, m)) - 0.4
    h[: n // 2] -= 1.5                 # a looser half: both feasible and infeasible instances
    g[:, -2:] = 0.0                    # padding rows
    h[:, -2:] = -1.0
    u, ok = min_norm_2d_batch(g, h)
    a = rng.normal(size=(n, 2)) * 3
    b = np.abs(rng.normal(size=n)) + 0.1
    up, okp = min_penalised_2d_batch(a, b, 1e3, g, h)
    for k in range(n):
        single = min_norm_2d(g[k], h[k])
        assert ok[k] == (single is not None)
        if single is not None:
            np.testing.assert_allclose(u[k], single, atol=1e-9)
        pen = min_penalised_2d(a[k], b[k], 1e3, g[k], h[k])
        assert okp[k] == (pen is not None)
        if pen is not None:
            np.testing.assert_allclose(up[k], pen, atol=1e-9)
    assert ok.any() and (~ok).any()


def test_problems_solved_in_one_call_get_the_answers_they_get_alone():
    rng = np.random.default_rng(12)
    problems = []
    for m, n, shift in [(7, 40, 0.0), (12, 25, -1.5), (3, 1, 0.5), (12, 0, 0.0), (9, 30, -0.4)]:
        g0, g1 = rng.normal(size=(m, n)), rng.normal(size=(m, n))
        problems.append((g0, g1, rng.normal(size=(m, n)) + shift))
    joint = min_norm_2d_joint(problems)
    assert len(joint) == len(problems)
    for (u, ok), problem in zip(joint, problems, strict=True):
        alone_u, alone_ok = min_norm_2d_by_row(*problem)
        np.testing.assert_array_equal(ok, alone_ok)
        np.testing.assert_array_equal(u, alone_u)
    feasible = np.concatenate([ok for _, ok in joint])
    assert feasible.any() and (~feasible).any()


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 10))
def test_tracking_soft_matches_quadprog_on_the_slack_form(seed, rows):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=2) * 4
    b = rng.normal()
    g = rng.normal(size=(rows, 2))
    h = rng.normal(size=rows) - 0.5
    nominal = rng.normal(size=2) * 0.3
    w = 2.0

    def tracking(scale):
        u, ok = min_tracking_soft_2d_batch(a[None], np.array([b]), w, g[None], h[None],
                                           nominal[None], omega_scale=scale)
        return u[0] if ok[0] else None

    # variables (u, delta): |S (u - nominal)|^2 + w delta^2, a u + delta >= b, delta >= 0,
    # g u >= h, with S = diag(1, scale)
    big_g = np.vstack((np.append(a, 1.0), [0.0, 0.0, 1.0], np.column_stack((g, np.zeros(rows)))))
    big_h = np.concatenate(([b, 0.0], h))
    for scale, atol in ((1.0, 1e-6), (0.05, 1e-5)):   # 0.05: the virtual point's metric
        metric = np.array([1.0, scale * scale])
        ref = reference(2 * np.diag([*metric, w]), np.concatenate((-2 * metric * nominal, [0.0])),
                        big_g, big_h)
        u = tracking(scale)
        if ref is None or np.any(big_g @ ref < big_h - 1e-9):
            assert u is None
        else:
            np.testing.assert_allclose(u, ref[:2], atol=atol)
