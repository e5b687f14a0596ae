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

"""A short run of the benchmark suite (tiny sizes) so that it cannot rot; no timing asserted."""

import json

import pytest

from wpfcbf_ros.benchmarks.docs_table import markdown_report
from wpfcbf_ros.benchmarks.suite import format_table, rclpy_available, run_suite
from wpfcbf_ros.benchmarks.timing import odometry_to_command

from ros_support import require_rclpy

pytest.importorskip('cvxopt', reason='cvxopt runs the centralised baseline (bench extra)')


@pytest.mark.slow
def test_benchmark_suite_runs_and_writes_bench_json(tmp_path):
    result = run_suite(quick=True, out=tmp_path, per_robot_calls=5, fleet_sizes=(6, 30),
                       baseline_sizes=(6,),
                       node_runs=(('per_robot', 6), ('per_robot', 6, 'fleet_poses')),
                       node_seconds=2.0, campaign_size=(2, 3.0))
    written = json.loads((tmp_path / 'bench.json').read_text())
    assert written == json.loads(json.dumps(result))
    assert {'machine', 'per_robot', 'fleet', 'baselines', 'goals', 'memory'} <= set(written)
    solvers = {r['solver'] for r in written['per_robot']}
    assert {'compute/osqp', 'compute/exact', 'osqp_fresh', 'exact2d'} <= solvers
    assert {r['neighbours'] for r in written['per_robot']} == {0, 5, 19}
    assert [r['robots'] for r in written['fleet']] == [6, 30]
    for row in written['fleet']:
        assert row['median_ms'] > 0 and row['realtime_factor'] > 0
    assert written['baselines']['centralised_cvxopt'][0]['robots'] == 6
    assert 'centralised_over_fleet_at_6' in written['goals']
    assert 'fleet step' not in format_table(result) and 'goals' in format_table(result)
    jobs, sweep = written['campaigns']['jobs'], written['campaigns']['sweep']
    assert jobs['identical'] and jobs['layouts'] == 2 and jobs['speedup'] > 0
    assert [r['value'] for r in sweep['rows']] == [0.5, 1.0, 2.0]
    assert all(0.0 <= r['arrival_rate'] <= 1.0 and r['collisions'] == 0 for r in sweep['rows'])
    assert 'swept campaign' in format_table(result)
    page = markdown_report(result, 'wpfcbf bench --quick')
    assert 'Command: `wpfcbf bench --quick`' in page and written['machine']['cpu'] in page
    for heading in ('### Per robot', '### Fleet step', '### The rclpy nodes', '### Campaigns'):
        assert heading in page
    assert page.count('\n| 30 | ') == 1          # one fleet row per size
    if rclpy_available():                     # the real nodes, where ROS 2 is installed
        node = written['nodes'][0]
        assert (node['deployment'], node['robots'], node['processes']) == ('per_robot', 6, 8)
        assert (node['trigger'], node['executor']) == ('odometry', 'events')
        assert node['samples'] > 0 and node['killed_at_stop'] == []
        assert 0 < node['commands_per_s_slowest'] <= node['commands_per_s_median']
        assert 0 < node['latency_median_ms'] <= node['latency_p99_ms']
        assert node['controller_cpu_per_command_ms'] > 0 and node['controller_peak_rss_mib'] > 0
        assert node['odometry_per_s'] > 0 and node['others_busy_cores'] >= 0
        assert 0.5 < node['simulator_realtime_factor'] < 2.0
        assert 'node_cpu_per_command_ms_per_robot_at_6' in written['goals']
        assert page.count('\n| `per_robot` | `odometry` | 6 | 8 | ') == 1
        poses = written['nodes'][1]          # neighbours from /fleet/poses, under real rclpy
        assert (poses['pose_source'], node['pose_source']) == ('fleet_poses', 'odometry')
        assert poses['samples'] > 0 and poses['commands_per_s_slowest'] > 0
        assert 'node_cpu_per_command_ms_per_robot_fleet_poses_at_6' in written['goals']
        assert page.count('\n| `per_robot` | `fleet_poses` | 6 | 8 | ') == 1
        assert 'rclpy nodes' in format_table(result)
        floor = written['receive_floor']       # the largest per-robot run's neighbours: 5
        assert floor['topics'] == 5 and floor['messages_per_s'] > 0
        assert floor['cpu_us_per_message'] == written['goals']['rclpy_receive_cpu_us_per_message']
        assert floor['cpu_us_per_message'] > 0 and 'rclpy receive floor' in format_table(result)
        assert 'A per-robot controller on odometry in a fleet of 6 receives 5' in page
    else:
        assert written['nodes'] == {'skipped': 'rclpy is not installed'}


def test_odometry_to_command_pairs_each_odometry_with_the_next_command_published():
    # Commands (published, received) at 10/12, 40/41, 70/75; odometry published at 5, 10, 41, 80.
    commands = [(40, 41), (10, 12), (70, 75)]
    latencies = odometry_to_command([41, 5, 10, 80], commands)
    assert latencies.tolist() == [12 - 5, 12 - 10, 75 - 41]     # 80: no command after it
    assert odometry_to_command([1, 2], []).size == 0


@pytest.mark.parametrize('robots', [6, 20, 50])
def test_the_probe_places_a_large_fleet_in_an_arena_that_holds_it(tmp_path, robots):
    require_rclpy()                      # the probe runs rclpy nodes
    from wpfcbf_ros.ros.latency_probe import _fleet_file  # noqa: PLC0415
    from wpfcbf_ros.runs.config import load_fleet_config  # noqa: PLC0415

    config = load_fleet_config(_fleet_file(robots, tmp_path, 'timer'))
    assert len(config.robots) == robots
    assert {p['control.trigger'] for p in config.controllers.values()} == {'timer'}
    low_x, high_x, low_y, high_y = config.simulator['arena.bounds']
    poses = config.simulator['initial_poses']
    assert all(low_x < x < high_x and low_y < y < high_y
               for x, y in zip(poses[0::3], poses[1::3], strict=True))
