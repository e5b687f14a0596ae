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
The benchmark results as Markdown, for the documentation's benchmark page.

``wpfcbf bench --docs-table FILE`` writes it: the machine and the command that reproduce the
run first, then one table per stage of the suite, from the same result as ``bench.json``.
"""

from typing import Any, Dict, List, Sequence

__all__ = ['markdown_report']


def _table(header: Sequence[str], rows: Sequence[Sequence[str]],
           right: Sequence[bool]) -> List[str]:
    lines = ['| ' + ' | '.join(header) + ' |',
             '| ' + ' | '.join('---:' if r else '---' for r in right) + ' |']
    lines += ['| ' + ' | '.join(row) + ' |' for row in rows]
    return lines


def _g(value: float) -> str:
    """Three significant figures, as the tables print them."""
    return f'{value:.3g}'


def _poses(row: Dict[str, Any]) -> str:
    """Return where a run's controllers took the poses, as the table says it."""
    return f'`{row.get("pose_source", "odometry")}`'


def _nodes_table(nodes: Sequence[Dict[str, Any]], cores: int) -> List[str]:
    """Return the table of the real-node runs: one row per deployment and size."""
    lines = ['The launch file\'s fleet as rclpy processes on loopback, simulator and supervisor '
             'included, on the case study\'s parameters (`rate_hz: 30`, the controllers\' '
             'default `control.trigger: odometry` and `executor: events`): commands per '
             'second of the slowest robot and the median robot, the latency from the '
             'publication of the pose a controller reads (its odometry, or `/fleet/poses`) to '
             'the reception of the next command, the controllers\' '
             'CPU per command (all their CPU over all their commands), the largest controller '
             'process\'s peak RSS and the simulator\'s real-time factor (simulated seconds per '
             'second, from the stamps of the poses). The '
             'last column is the load the rest of the machine put on its cores meanwhile. '
             'Poses: where the controllers and the supervisor take the poses (`pose_source`).',
             '']
    rows = [[f'`{r["deployment"]}`', _poses(r), str(r['robots']), str(r['processes']),
             f'{r["commands_per_s_slowest"]:.1f}', f'{r["commands_per_s_median"]:.1f}',
             _g(r['latency_median_ms']), _g(r['latency_p99_ms']),
             _g(r['controller_cpu_per_command_ms']), f'{r["controller_peak_rss_mib"]:.0f}',
             f'{r["simulator_realtime_factor"]:.2f}', f'{r["others_busy_cores"]:.2f} of {cores}']
            for r in nodes]
    return lines + _table(['deployment', 'poses', 'robots', 'processes', 'commands/s slowest',
                           'commands/s median', 'latency median ms', 'p99 ms',
                           'controller CPU ms per command', 'controller RSS MiB',
                           'simulator real-time factor', 'other load (cores)'],
                          rows, [False, False] + [True] * 10)


def _floor_text(floor: Dict[str, Any]) -> List[str]:
    """Return the paragraph on what rclpy takes to deliver one message."""
    topics, us = floor['topics'], floor['cpu_us_per_message']
    return [f'Receiving one robot\'s odometry in rclpy (`executor: {floor["executor"]}`, raw, '
            f'a callback that does nothing; {topics} topics at '
            f'{floor["messages_per_s"]:.0f} messages per second from another process): '
            f'{_g(us)} µs of CPU a message, all threads. A per-robot controller on odometry '
            f'in a fleet of {topics + 1} receives {topics} of them with each command: '
            f'{_g(topics * us / 1000)} ms of its CPU per command before it computes '
            'anything, which `pose_source: fleet_poses` (one message for the fleet) does not '
            'pay.']


def markdown_report(result: Dict[str, Any], command: str) -> str:
    """Return the tables of a :func:`~wpfcbf_ros.benchmarks.suite.run_suite` result as Markdown."""
    m = result['machine']
    lines = ['<!-- Written by wpfcbf bench --docs-table; do not edit by hand. -->', '',
             f'Machine: {m["cpu"]}, {m["cores"]} cores, {m["system"]}; Python {m["python"]}, '
             f'numpy {m["numpy"]}, scipy {m["scipy"]}, osqp {m["osqp"]}. Load average as the '
             f'run started: {m["load_average_1min"]:.1f}.', '',
             f'Command: `{command}`', '',
             '### Per robot', '',
             'One `FcbfController.compute` (barrier, rows, solve) with each backend, and bare '
             'solves of the same QP instance, in µs.', '']
    solvers = list(dict.fromkeys(r['solver'] for r in result['per_robot']))
    by_key = {(r['neighbours'], r['solver']): r for r in result['per_robot']}
    neighbours = sorted({r['neighbours'] for r in result['per_robot']})
    rows = [[str(n), *(_g(by_key[n, s]['median_us']) if (n, s) in by_key else '—'
                       for s in solvers)] for n in neighbours]
    lines += _table(['neighbours', *(f'{s} median' for s in solvers)], rows,
                    [True] * (1 + len(solvers)))
    central = {r['robots']: r for r in result['baselines']['centralised_cvxopt']}
    rss = result['memory']['peak_rss_mib']
    lines += ['', '### Fleet step', '',
              'Every robot\'s control and the simulator step (`FleetController`), beside the '
              'centralised cvxopt certificate; each size in its own process.', '']
    rows = [[str(r['robots']), f'{_g(r["median_ms"])} ({_g(r["p99_ms"])})',
             _g(r['realtime_factor']),
             _g(central[r['robots']]['median_ms']) if r['robots'] in central else '—',
             f'{rss[str(r["robots"])]:.0f}'] for r in result['fleet']]
    lines += _table(['robots', 'fleet step ms (p99)', 'real-time factor at dt = 0.033 s',
                     'centralised cvxopt ms', 'peak RSS MiB'], rows, [True] * 5)
    nodes = result.get('nodes')
    lines += ['', '### The rclpy nodes', '']
    if isinstance(nodes, list) and nodes:
        lines += _nodes_table(nodes, m['cores'])
        if 'receive_floor' in result:
            lines += ['', *_floor_text(result['receive_floor'])]
    else:
        lines.append('Not measured: rclpy is not installed where this run took place.')
    jobs, sweep = result['campaigns']['jobs'], result['campaigns']['sweep']
    lines += ['', '### Campaigns', '',
              f'{jobs["robots"]} robots, {jobs["layouts"]} layouts of at most '
              f'{jobs["duration"]:g} s: {jobs["wall_1_job_s"]:.1f} s with 1 job, '
              f'{jobs["wall_jobs_s"]:.1f} s with {jobs["jobs"]} ({jobs["speedup"]:.2f}×); '
              f'the same results: {"yes" if jobs["identical"] else "no"}.', '',
              f'The same layouts swept over `{sweep["parameter"]}`:', '']
    rows = [[f'{r["value"]:g}', f'{r["arrival_rate"]:.0%}',
             '—' if r['median_s'] is None else f'{r["median_s"]:.1f}',
             '—' if r['max_s'] is None else f'{r["max_s"]:.1f}', str(r['collisions'])]
            for r in sweep['rows']]
    lines += _table([f'`{sweep["parameter"]}`', 'all arrived', 'arrival median s', 'max s',
                     'collisions'], rows, [True] * 5)
    lines += ['', '### Summary of the run', '']
    lines += [f'- `{k}`: {v:.3g}' for k, v in result['goals'].items()]
    return '\n'.join(lines) + '\n'
