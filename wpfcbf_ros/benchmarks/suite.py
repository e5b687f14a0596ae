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
The benchmark suite behind ``wpfcbf bench``.

Every figure is a median and a p99 after a warm-up, every comparison is measured in the same
run, and the goals of the benchmark issue are reported as ratios.
"""

import importlib.util
import json
import os
from pathlib import Path
import platform
import subprocess
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import osqp
import scipy

from wpfcbf_ros.benchmarks.campaigns import campaign_speedup, swept_campaign
from wpfcbf_ros.benchmarks.centralised import centralised_certificate
from wpfcbf_ros.benchmarks.fleet_step import fleet_layout
from wpfcbf_ros.benchmarks.per_robot import per_robot_benchmark
from wpfcbf_ros.benchmarks.timing import measure

__all__ = ['format_table', 'machine', 'run_suite']


def machine() -> Dict[str, Any]:
    """Describe the machine, its load as the run starts, and the libraries measured."""
    cpu = platform.processor()
    try:
        with open('/proc/cpuinfo') as f:
            cpu = next(line.split(':', 1)[1].strip() for line in f
                       if line.startswith('model name'))
    except (OSError, StopIteration):
        pass
    return {'cpu': cpu, 'cores': os.cpu_count(), 'system': platform.platform(),
            'python': platform.python_version(), 'numpy': np.__version__,
            'scipy': scipy.__version__, 'osqp': osqp.__version__,
            'load_average_1min': os.getloadavg()[0]}


def _json_line(module: str, args: Sequence[str], what: str) -> Dict[str, Any]:
    """Run ``python -m module args`` in a fresh process; return the JSON line it prints last."""
    out = subprocess.run([sys.executable, '-m', module, *args], check=False,
                         capture_output=True, text=True, timeout=600)
    if out.returncode:
        raise RuntimeError(f'{what} failed with exit code {out.returncode}:\n'
                           f'{out.stderr[-4000:]}')
    return json.loads(out.stdout.strip().splitlines()[-1])


def _fleet_row(robots: int, steps: int) -> Dict[str, float]:
    """Measure one fleet size in a fresh process (its peak RSS is then its own)."""
    return _json_line('wpfcbf_ros.benchmarks.fleet_step', [str(robots), str(steps)],
                      f'the fleet step ({robots} robots)')


def _fleet_steps(robots: int, quick: bool) -> int:
    """Return the steps timed at a fleet size (fewer for large fleets and with ``quick``)."""
    if robots >= 5000:
        return 5 if quick else 20
    if robots >= 1000:
        return 10 if quick else 40
    return 30 if quick else 200


def _centralised_row(robots: int, calls: int) -> Dict[str, float]:
    poses, _ = fleet_layout(robots)
    positions = poses[:, :2] + 0.05 * np.stack((np.cos(poses[:, 2]), np.sin(poses[:, 2])), -1)
    heading = -positions / np.maximum(np.linalg.norm(positions, axis=1, keepdims=True), 1e-9)
    nominal = 0.1 * heading
    t = measure(lambda: centralised_certificate(positions, nominal), calls, warmup=2)
    return {'robots': robots, 'median_ms': 1e3 * t['median_s'], 'p99_ms': 1e3 * t['p99_s']}


#: The real-node runs, (deployment, robots[, pose_source]), where rclpy is installed: each
#: with the controllers' defaults (``control.trigger: odometry``, ``executor: events``,
#: ``pose_source: odometry`` unless the run names another).
NODE_RUNS = (('per_robot', 6), ('per_robot', 20), ('per_robot', 20, 'fleet_poses'),
             ('fleet', 6), ('fleet', 20), ('fleet', 20, 'fleet_poses'), ('fleet', 50),
             ('fleet', 50, 'fleet_poses'))

#: The campaign stage: robots, and (layouts, simulated seconds) for a full and a quick run.
CAMPAIGN_ROBOTS = 6
CAMPAIGN_SIZE = {False: (16, 300.0), True: (6, 150.0)}

#: The swept campaign: a controller parameter and its values.
SWEEP = ('fcbf.gamma', (0.5, 1.0, 2.0))


def rclpy_available() -> bool:
    """Return whether rclpy (ROS 2) can be imported here, without importing it."""
    return importlib.util.find_spec('rclpy') is not None


def _node_row(deployment: str, robots: int, seconds: float,
              pose_source: str = 'odometry') -> Dict[str, Any]:
    """Measure the real rclpy nodes in a fresh process (``wpfcbf_ros.ros.latency_probe``)."""
    return _json_line('wpfcbf_ros.ros.latency_probe',
                      ['--deployment', deployment, '--robots', str(robots),
                       '--seconds', str(seconds), '--pose-source', pose_source],
                      f'the node benchmark ({deployment}, {robots} robots)')


def _floor_row(topics: int, seconds: float) -> Dict[str, Any]:
    """Measure rclpy's CPU per received message in a fresh process (``receive_floor``)."""
    return _json_line('wpfcbf_ros.ros.receive_floor',
                      ['--topics', str(topics), '--seconds', str(seconds)],
                      f'the receive floor ({topics} topics)')


def _lookup(rows, **match):
    return next(r for r in rows if all(r[k] == v for k, v in match.items()))


def run_suite(quick: bool = False, out: Optional[Path] = None,
              progress: Callable[[int, int, str], None] = lambda done, total, text: None,
              per_robot_calls: Optional[int] = None,
              fleet_sizes: Sequence[int] = (6, 20, 100, 1000, 5000),
              baseline_sizes: Sequence[int] = (6, 20, 100),
              node_runs: Optional[Sequence[Tuple[Any, ...]]] = None,
              node_seconds: Optional[float] = None,
              campaign_size: Optional[Tuple[int, float]] = None) -> Dict[str, Any]:
    """
    Run every benchmark; write ``out/bench.json`` when ``out`` is given; return the result.

    Where rclpy is installed, ``node_runs`` (default :data:`NODE_RUNS`) also measure the real
    nodes, each for ``node_seconds``: commands per second (the slowest robot and the median),
    command latency, the controllers' CPU per command and peak RSS, and the load the rest of
    the machine put on it meanwhile (``nodes`` in the result). ``campaign_size`` (layouts,
    simulated seconds; default :data:`CAMPAIGN_SIZE`) sizes the campaign run with 1 job and
    with every core, and the campaign swept over :data:`SWEEP` (``campaigns`` in the result).

    ``progress(done, total, text)`` is called as each stage starts (``done`` stages finished,
    ``text`` naming the one starting) and once at the end (``done == total``).
    """
    calls = per_robot_calls or (300 if quick else 3000)
    runs = (NODE_RUNS if node_runs is None else tuple(node_runs)) if rclpy_available() else ()
    seconds = node_seconds or (10.0 if quick else 30.0)
    layouts, duration = campaign_size or CAMPAIGN_SIZE[quick]
    # The floor under the largest per-robot run on odometry: its neighbours' messages a command.
    floor_topics = max((robots - 1 for deployment, robots, *source in runs
                        if deployment == 'per_robot' and not source), default=0)
    total = 3 + len(fleet_sizes) + len(baseline_sizes) + len(runs) + bool(floor_topics)
    progress(0, total, f'per-robot step: {calls} calls per solver and neighbour count')
    per_robot = per_robot_benchmark(calls)
    fleet: List[Dict[str, float]] = []
    for n in fleet_sizes:
        steps = _fleet_steps(n, quick)
        progress(1 + len(fleet), total, f'fleet step: {n} robots, {steps} steps')
        fleet.append(_fleet_row(n, steps))
    central: List[Dict[str, float]] = []
    for n in baseline_sizes:
        reps = max(3, (5 if quick else 30) // max(1, n // 20))
        progress(1 + len(fleet) + len(central), total,
                 f'centralised cvxopt certificate: {n} robots, {reps} calls')
        central.append(_centralised_row(n, reps))
    nodes: List[Dict[str, Any]] = []
    for deployment, robots, *source in runs:
        progress(total - 2 - bool(floor_topics) - len(runs) + len(nodes), total,
                 f'rclpy nodes: {deployment}, {robots} robots, {seconds:g} s'
                 + (f', poses from {source[0]}' if source else ''))
        nodes.append(_node_row(deployment, robots, seconds, *source))
    receive: Optional[Dict[str, Any]] = None
    if floor_topics:
        progress(total - 3, total, f'rclpy receive floor: {floor_topics} topics, {seconds:g} s')
        receive = _floor_row(floor_topics, seconds)
    progress(total - 2, total, f'campaign: {CAMPAIGN_ROBOTS} robots, {layouts} layouts, '
                               f'1 job and {os.cpu_count()}')
    speedup = campaign_speedup(CAMPAIGN_ROBOTS, layouts, duration)
    progress(total - 1, total, f'swept campaign: {SWEEP[0]} in {list(SWEEP[1])}')
    swept = swept_campaign(*SWEEP, CAMPAIGN_ROBOTS, layouts, duration)
    progress(total, total, 'done')
    columns = ('robots', 'median_ms', 'p99_ms', 'realtime_factor')
    result: Dict[str, Any] = {'machine': machine(), 'per_robot': per_robot,
                              'fleet': [{k: r[k] for k in columns} for r in fleet],
                              'baselines': {'centralised_cvxopt': central}}
    goals: Dict[str, Any] = {}
    top = max(r['neighbours'] for r in per_robot)
    if any(r['solver'] == 'daqp' for r in per_robot):
        floor = _lookup(per_robot, neighbours=top, solver='daqp')['median_us']
        for solver in ('compute/exact', 'compute/osqp'):
            ours = _lookup(per_robot, neighbours=top, solver=solver)['median_us']
            goals[f'{solver}_over_daqp_at_{top}_neighbours'] = ours / floor
    common = sorted(set(fleet_sizes) & set(baseline_sizes))
    if common:
        n = common[-1]
        goals[f'centralised_over_fleet_at_{n}'] = (
            _lookup(central, robots=n)['median_ms'] / _lookup(fleet, robots=n)['median_ms'])
    for row in fleet:
        goals[f'fleet_ms_at_{row["robots"]}'] = row['median_ms']
    result['goals'] = goals
    result['memory'] = {'peak_rss_mib': {str(r['robots']): r['peak_rss_mib'] for r in fleet}}
    result['nodes'] = nodes if rclpy_available() else {'skipped': 'rclpy is not installed'}
    for row in nodes:
        poses = '_fleet_poses' if row.get('pose_source') == 'fleet_poses' else ''
        at = f'{row["deployment"]}{poses}_at_{row["robots"]}'
        goals[f'node_commands_per_s_slowest_{at}'] = row['commands_per_s_slowest']
        goals[f'node_latency_p99_ms_{at}'] = row['latency_p99_ms']
        goals[f'node_cpu_per_command_ms_{at}'] = row['controller_cpu_per_command_ms']
    if receive is not None:
        result['receive_floor'] = receive
        goals['rclpy_receive_cpu_us_per_message'] = receive['cpu_us_per_message']
    result['campaigns'] = {'jobs': speedup, 'sweep': swept}
    goals[f'campaign_speedup_at_{speedup["jobs"]}_jobs'] = speedup['speedup']
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / 'bench.json').write_text(json.dumps(result, indent=2) + '\n')
    return result


def format_table(result: Dict[str, Any]) -> str:
    """Return the result as plain-text tables."""
    m = result['machine']
    lines = [f'machine: {m["cpu"]}, {m["cores"]} cores, Python {m["python"]}, numpy '
             f'{m["numpy"]}, osqp {m["osqp"]}', '',
             f'{"neighbours":>10} {"solver":<16} {"median_us":>10} {"p99_us":>10}']
    for r in result['per_robot']:
        lines.append(f'{r["neighbours"]:>10} {r["solver"]:<16} {r["median_us"]:>10.1f} '
                     f'{r["p99_us"]:>10.1f}')
    lines += ['', f'{"robots":>7} {"fleet_ms":>10} {"p99_ms":>8} {"rt_factor":>10} '
                  f'{"centralised_ms":>15} {"peak_rss_MiB":>13}']
    central = {r['robots']: r for r in result['baselines']['centralised_cvxopt']}
    rss = result['memory']['peak_rss_mib']
    for r in result['fleet']:
        c = central.get(r['robots'])
        c_text = f'{c["median_ms"]:.2f}' if c else '-'
        lines.append(f'{r["robots"]:>7} {r["median_ms"]:>10.2f} {r["p99_ms"]:>8.2f} '
                     f'{r["realtime_factor"]:>10.1f} {c_text:>15} {rss[str(r["robots"])]:>13.1f}')
    if isinstance(result.get('nodes'), list) and result['nodes']:
        lines += ['', f'{"deployment":<10} {"robots":>6} {"cmd/s_min":>9} {"cmd/s_med":>9} '
                      f'{"latency_ms":>10} {"p99_ms":>8} {"cpu_ms/cmd":>10} '
                      f'{"peak_rss_MiB":>12} {"others_cores":>12}   (rclpy nodes)']
        for r in result['nodes']:
            lines.append(f'{r["deployment"]:<10} {r["robots"]:>6} '
                         f'{r["commands_per_s_slowest"]:>9.1f} '
                         f'{r["commands_per_s_median"]:>9.1f} '
                         f'{r["latency_median_ms"]:>10.2f} {r["latency_p99_ms"]:>8.2f} '
                         f'{r["controller_cpu_per_command_ms"]:>10.2f} '
                         f'{r["controller_peak_rss_mib"]:>12.1f} '
                         f'{r["others_busy_cores"]:>12.2f}')
    if 'receive_floor' in result:
        floor = result['receive_floor']
        lines += ['', f'rclpy receive floor: {floor["cpu_us_per_message"]:.1f} us of CPU a '
                      f'message, {floor["topics"]} topics at {floor["messages_per_s"]:.0f} '
                      'messages/s, a callback that does nothing']
    jobs, sweep = result['campaigns']['jobs'], result['campaigns']['sweep']
    lines += ['', f'campaign, {jobs["robots"]} robots, {jobs["layouts"]} layouts of at most '
                  f'{jobs["duration"]:g} s: {jobs["wall_1_job_s"]:.1f} s with 1 job, '
                  f'{jobs["wall_jobs_s"]:.1f} s with {jobs["jobs"]} '
                  f'({jobs["speedup"]:.2f}x), same results: {jobs["identical"]}',
              f'{sweep["parameter"]:>12} {"arrived":>8} {"median_s":>9} {"max_s":>7} '
              f'{"collisions":>10}   (swept campaign)']
    for r in sweep['rows']:
        median, top = (('-' if v is None else f'{v:.1f}') for v in (r['median_s'], r['max_s']))
        lines.append(f'{r["value"]:>12g} {r["arrival_rate"]:>8.0%} {median:>9} {top:>7} '
                     f'{r["collisions"]:>10}')
    lines += ['', 'goals (ratios in this run):']
    lines += [f'  {k}: {v:.2f}' for k, v in result['goals'].items()]
    return '\n'.join(lines)
