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
Campaign figures for ``wpfcbf bench``: the speed-up of ``--jobs`` and a swept campaign.

Both run the case study's parameter file on the same random layouts as ``wpfcbf campaign``
(seed :data:`SEED`), so the bench shows them in the same run as the node and fleet figures.
"""

import os
from typing import Any, Dict, Sequence

from wpfcbf_ros.runs.campaign import run_campaign
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config
from wpfcbf_ros.runs.sweep import run_sweep

__all__ = ['SEED', 'campaign_speedup', 'swept_campaign']

#: The layouts' seed: the one the README's campaign tables use.
SEED = 2026

#: Summary fields compared between job counts: everything but the wall time.
_WALL = 'wall_time'


def campaign_speedup(robots: int, layouts: int, duration: float,
                     jobs: int = 0) -> Dict[str, Any]:
    """
    Run one campaign with 1 job, then with ``jobs`` (default: every core); time both.

    ``identical`` says whether the two ``campaign.json`` agree in every field but the wall
    time, as they must.
    """
    jobs = jobs or os.cpu_count() or 1
    config = load_fleet_config(default_params_file())
    one, many = (run_campaign(config, robots, layouts, SEED, duration, True, jobs=n)
                 for n in (1, jobs))
    same = ({k: v for k, v in one.items() if k != _WALL}
            == {k: v for k, v in many.items() if k != _WALL})
    return {'robots': robots, 'layouts': layouts, 'duration': duration, 'jobs': jobs,
            'wall_1_job_s': one[_WALL], 'wall_jobs_s': many[_WALL],
            'speedup': one[_WALL] / many[_WALL], 'identical': same,
            'arrival_rate': one['all_converged_rate']}


def swept_campaign(name: str, values: Sequence[Any], robots: int, layouts: int,
                   duration: float, jobs: int = 0) -> Dict[str, Any]:
    """Sweep controller parameter ``name`` over ``values``: one row per value (``sweep.json``)."""
    config = load_fleet_config(default_params_file())
    result = run_sweep(config, [(name, list(values))], robots, layouts, SEED, duration, True,
                       jobs=jobs or os.cpu_count() or 1)
    rows = [{'value': row[name], 'arrival_rate': row['all_converged_rate'],
             'median_s': row['converge_time']['median'], 'max_s': row['converge_time']['max'],
             'collisions': row['collisions'], 'worst_heading_ratio': row['worst_heading_ratio']}
            for row in result['rows']]
    return {'parameter': name, 'robots': robots, 'layouts': layouts, 'duration': duration,
            'rows': rows, 'wall_time_s': result['wall_time']}
