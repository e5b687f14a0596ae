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
Figures of the real rclpy nodes: command latency, control rate, CPU and memory of a controller.

``python -m wpfcbf_ros.ros.latency_probe [--trigger timer|odometry] [--robots N] [--seconds S]``
starts the launch file's fleet (``fleet_nodes``: simulator, N controllers, supervisor) as rclpy
processes on loopback, each controller with ``control.trigger``, and a probe node that
subscribes to every robot's ``odom`` and ``cmd_vel`` (reliable, depth 10). For each command it
takes the time since the latest odometry of that robot arrived: both reach the probe as they
reach the controller and the simulator, so this is the age of the pose a command acts on,
transport included. It also counts robot_1's commands per second of wall time, and reads
robot_1's controller process from ``/proc``: CPU seconds per wall second and peak RSS. With
more robots than the case study has, they start on a random layout (campaign rules). Prints one
JSON line. Needs rclpy (the ``ros`` extra).
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import tempfile
import time
from typing import Any, Dict, List

import numpy as np
import rclpy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
import yaml

from wpfcbf_ros.runs.campaign import random_layout
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config
from wpfcbf_ros.runs.launch_plan import fleet_nodes
from wpfcbf_ros.params.yaml_file import load_parameter_file

__all__ = ['node_figures']

#: How long every controller is given to send its first command (s).
STARTUP_TIMEOUT = 120.0


def _fleet_file(robots: int, folder: Path) -> Path:
    """Return the case study's parameter file, or a copy of it with ``robots`` robots."""
    base = default_params_file()
    if robots == 6:
        return base
    tree = yaml.safe_load(base.read_text())
    config = load_fleet_config(base)
    poses = random_layout(np.random.default_rng([2026, robots]), robots,
                          config.controllers['robot_1'])
    tree['/**']['ros__parameters']['robots'] = [f'robot_{i + 1}' for i in range(robots)]
    tree['/unicycle_sim']['ros__parameters']['initial_poses'] = poses.ravel().tolist()
    path = folder / f'fleet_{robots}.yaml'
    path.write_text(yaml.safe_dump(tree))
    return path


def _proc_figures(pid: int) -> Dict[str, float]:
    ticks = os.sysconf('SC_CLK_TCK')
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    cpu = (int(fields[11]) + int(fields[12])) / ticks          # utime + stime
    status = Path(f'/proc/{pid}/status').read_text().splitlines()
    peak = next(int(line.split()[1]) for line in status if line.startswith('VmHWM'))
    return {'cpu_s': cpu, 'peak_rss_mib': peak / 1024.0}


def node_figures(trigger: str = 'timer', robots: int = 6, seconds: float = 20.0,
                 warmup: float = 2.0) -> Dict[str, Any]:
    """
    Run the fleet and return the figures of ``seconds`` s.

    They are taken once every controller has sent a command, and ``warmup`` s more.
    """
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        params = _fleet_file(robots, folder)
        plan = fleet_nodes(load_parameter_file(params), str(params))
        for spec in plan:
            if spec.executable == 'controller':
                spec.values['control.trigger'] = trigger
        names = [spec.namespace for spec in plan if spec.namespace]
        logs = {spec.fqn: (folder / f'{spec.name}_{spec.namespace}.log').open('wb')
                for spec in plan}
        procs = {spec.fqn: subprocess.Popen(spec.command(params, folder), stdout=logs[spec.fqn],
                                            stderr=subprocess.STDOUT)
                 for spec in plan}
        latest: Dict[str, float] = {}
        latencies: List[float] = []
        commands = [0]
        heard: set = set()
        recording = [False]
        rclpy.init()
        node = rclpy.create_node('latency_probe')
        try:
            for robot in names:
                def odom(msg: Odometry, robot: str = robot) -> None:
                    latest[robot] = time.perf_counter()

                def cmd(msg: Twist, robot: str = robot) -> None:
                    heard.add(robot)
                    if recording[0] and robot in latest:
                        latencies.append(time.perf_counter() - latest[robot])
                        commands[0] += robot == 'robot_1'
                node.create_subscription(Odometry, f'/{robot}/odom', odom, 10)
                node.create_subscription(Twist, f'/{robot}/cmd_vel', cmd, 10)
            deadline = time.monotonic() + STARTUP_TIMEOUT
            while len(heard) < len(names) and time.monotonic() < deadline:
                rclpy.spin_once(node, timeout_sec=0.01)
            start = time.monotonic()
            while time.monotonic() < start + warmup:
                rclpy.spin_once(node, timeout_sec=0.01)
            pid = procs['/robot_1/controller'].pid
            before = _proc_figures(pid)
            recording[0] = True
            begin = time.monotonic()
            while time.monotonic() < begin + seconds:
                rclpy.spin_once(node, timeout_sec=0.01)
            wall = time.monotonic() - begin
            after = _proc_figures(pid)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            for proc in procs.values():
                proc.terminate()
            for proc in procs.values():
                proc.wait(20)
            for log in logs.values():
                log.close()
            if not latencies:
                raise RuntimeError('no command heard from the fleet; robot_1 controller said:\n'
                                   + (folder / 'controller_robot_1.log').read_text()[-2000:])
    ms = 1e3 * np.asarray(latencies)
    return {'trigger': trigger, 'robots': robots, 'seconds': seconds, 'commands': len(ms),
            'latency_median_ms': float(np.median(ms)),
            'latency_p99_ms': float(np.percentile(ms, 99)),
            'control_rate_hz': commands[0] / wall,
            'controller_cpu_per_s': (after['cpu_s'] - before['cpu_s']) / wall,
            'controller_peak_rss_mib': after['peak_rss_mib']}


def main() -> None:
    """Print the figures of one run as a JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--trigger', choices=('timer', 'odometry'), default='timer')
    parser.add_argument('--robots', type=int, default=6)
    parser.add_argument('--seconds', type=float, default=20.0)
    args = parser.parse_args()
    print(json.dumps(node_figures(args.trigger, args.robots, args.seconds)))


if __name__ == '__main__':
    main()
