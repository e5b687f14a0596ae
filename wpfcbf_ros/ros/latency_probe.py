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
Odometry-to-command latency of the real rclpy nodes, in the eight-process case study.

``python -m wpfcbf_ros.ros.latency_probe [SECONDS]`` starts the fleet of the launch file
(``fleet_nodes``) as rclpy processes on loopback, and a probe node that subscribes to every
robot's ``odom`` and ``cmd_vel`` (reliable, depth 10): for each command it takes the time
since the latest odometry of that robot arrived. Both arrive at the probe as they arrive at the
controller and the simulator, so this is the age of the pose a command acts on, transport
included. It prints one JSON line: median, p99 and the number of commands. Needs rclpy.
"""

import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import Dict, List

import numpy as np

from wpfcbf_ros.fleet.config import default_params_file
from wpfcbf_ros.fleet.launch_plan import fleet_nodes
from wpfcbf_ros.params.yaml_file import load_parameter_file

__all__ = ['measure_latency']


def measure_latency(seconds: float = 20.0, warmup: float = 3.0) -> Dict[str, float]:
    """Run the fleet for ``seconds`` after ``warmup`` and return the latency figures (ms)."""
    import rclpy  # noqa: PLC0415 (rclpy is optional)
    from geometry_msgs.msg import Twist  # noqa: PLC0415
    from nav_msgs.msg import Odometry  # noqa: PLC0415

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    config = default_params_file()
    plan = fleet_nodes(load_parameter_file(config), str(config))
    robots = [spec.namespace for spec in plan if spec.namespace]
    latest: Dict[str, float] = {}
    latencies: List[float] = []
    recording = [False]
    with tempfile.TemporaryDirectory() as folder:
        procs = [subprocess.Popen(spec.command(config, Path(folder)),
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                 for spec in plan]
        rclpy.init()
        node = rclpy.create_node('latency_probe')
        try:
            for robot in robots:
                def odom(msg, robot=robot):
                    latest[robot] = time.perf_counter()

                def cmd(msg, robot=robot):
                    if recording[0] and robot in latest:
                        latencies.append(time.perf_counter() - latest[robot])
                node.create_subscription(Odometry, f'/{robot}/odom', odom, 10)
                node.create_subscription(Twist, f'/{robot}/cmd_vel', cmd, 10)
            end = time.monotonic() + warmup + seconds
            while time.monotonic() < end:
                recording[0] = time.monotonic() > end - seconds
                rclpy.spin_once(node, timeout_sec=0.01)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            for proc in procs:
                proc.terminate()
            for proc in procs:
                proc.wait(15)
    ms = 1e3 * np.asarray(latencies)
    return {'median_ms': float(np.median(ms)), 'p99_ms': float(np.percentile(ms, 99)),
            'commands': len(ms), 'robots': len(robots), 'seconds': seconds}


if __name__ == '__main__':
    print(json.dumps(measure_latency(float(sys.argv[1]) if len(sys.argv) > 1 else 20.0)))
