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

"""quadprog as the independent oracle of the exact solvers' tests (skips without it)."""

import pytest

quadprog = pytest.importorskip('quadprog', reason='quadprog is the independent QP oracle')


def reference(hess, lin, g, h):
    """Return quadprog's minimiser of 1/2 u^T H u + lin^T u, g u >= h; None if it gives up."""
    try:
        return quadprog.solve_qp(hess, -lin, g.T, h, 0)[0]
    except ValueError:
        return None
