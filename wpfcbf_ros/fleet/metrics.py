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

"""Metrics of a fleet run (the ``metrics.json`` of ``wpfcbf case-study``)."""

import csv
import json
import math
from pathlib import Path
from typing import Any, Dict

from wpfcbf_ros.core.analysis import heading_bound
from wpfcbf_ros.core.angles import wrap_angle
from wpfcbf_ros.fleet.run import COLUMNS, FleetRun

__all__ = ['fleet_metrics', 'write_metrics', 'write_trajectories']


def fleet_metrics(run: FleetRun) -> Dict[str, Any]:
    """
    Per-robot and fleet metrics; times in s, angles in rad.

    ``heading_error`` is ``|wrap(phi - phi_term)|`` at the end of the run, ``phi_term`` being the
    target the robot's controller last used; ``heading_bound`` is ``sigma3 / mu2^(1/p)`` with the
    heading weight the robot converged under (Prop. 2 and 3).
    """
    robots = []
    algorithm = run.supervisor.algorithm
    for index, name in enumerate(run.config.robots):
        history = algorithm.history(name)
        converged = algorithm.stage(name) == 'converged'
        params = run.controllers[name].params
        status = run.recorder.statuses.get(name)
        x, y, phi = run.simulator.fleet.pose(index)
        error = abs(float(wrap_angle(phi - status.phi_term))) if status else math.nan
        robots.append({
            'name': name,
            'converged': converged,
            'converge_time': history[-1][0] if converged else None,
            'heading_error': error,
            'heading_bound': heading_bound(params['barrier.sigma3'], params['barrier.mu2'],
                                           params['barrier.p']),
            'final_pose': [x, y, phi],
            'stages': [{'time': t, 'stage': s} for t, s in history],
        })
    times = [r['converge_time'] for r in robots if r['converged']]
    rec = run.recorder
    return {
        'robots': robots,
        'fleet': {
            'all_converged': all(r['converged'] for r in robots),
            'max_converge_time': max(times) if len(times) == len(robots) else None,
            'min_pair_distance': run.simulator.min_pair_distance,
            'collisions': rec.collisions,
            'wall_violations': rec.wall_violations,
            'qp_status_counts': dict(sorted(rec.status_counts.items())),
            'sim_time': run.sim_time,
            'wall_time': run.wall_time,
        },
    }


def write_metrics(metrics: Dict[str, Any], path: Path) -> None:
    """Write ``metrics.json`` (strict JSON: no NaN)."""
    path.write_text(json.dumps(metrics, indent=2, allow_nan=False) + '\n')


def write_trajectories(run: FleetRun, path: Path) -> None:
    """Write ``trajectories.csv``: one row per robot per simulator step."""
    with path.open('w', newline='') as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        for row in run.recorder.rows:
            writer.writerow([f'{v:.6g}' if isinstance(v, float) else v for v in row])
