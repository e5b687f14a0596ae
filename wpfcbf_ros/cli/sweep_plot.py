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

"""The figure of a parameter sweep: arrival rate against the swept value."""

from pathlib import Path
from typing import Any, Dict

from matplotlib.figure import Figure

__all__ = ['plot_sweep']


def plot_sweep(result: Dict[str, Any], path: Path) -> None:
    """
    Write ``path`` (PNG): the arrival rate against the first swept parameter.

    With a second parameter, one line per value of it; further parameters are listed in the
    legend's labels with the second.
    """
    first, *others = result['parameters']
    lines: Dict[tuple, list] = {}
    for row in result['rows']:
        lines.setdefault(tuple(row[name] for name in others), []).append(
            (row[first], 100.0 * row['all_converged_rate']))
    fig = Figure(figsize=(5.0, 3.5), layout='constrained')
    ax = fig.add_subplot()
    for key, points in lines.items():
        label = ', '.join(f'{n} = {v}' for n, v in zip(others, key, strict=True)) or None
        x, y = zip(*points, strict=True)
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in x)
        ax.plot(x if numeric else [str(v) for v in x], y, marker='o', label=label)
    ax.set_xlabel(first)
    ax.set_ylabel('layouts where the fleet arrived (%)')
    ax.set_ylim(-5.0, 105.0)
    ax.set_title(f'{result["robots"]} robots, {result["layouts"]} layouts, seed '
                 f'{result["seed"]}, {result["duration"]:g} s')
    ax.grid(alpha=0.3)
    if others:
        ax.legend()
    fig.savefig(path, dpi=120)
