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
Figures of the real rclpy nodes: command rate and latency, CPU and memory of the controllers.

``python -m wpfcbf_ros.ros.latency_probe [--deployment per_robot|fleet] [--trigger timer|
odometry] [--executor events|single_threaded] [--pose-source odometry|fleet_poses]
[--robots N] [--seconds S]`` starts the launch file's fleet in one of its :data:`DEPLOYMENTS`
(``per_robot``: the simulator, one controller process per robot and the supervisor; ``fleet``:
one ``fleet_controller`` process for every robot) as rclpy processes on loopback, each node
with that ``executor`` and each controller with ``control.trigger`` and ``pose_source``,
and a probe node that subscribes to every robot's ``odom`` and ``cmd_vel``.

The latency is "pose published -> next cmd_vel received": for each odometry message (each
``/fleet/poses`` message, for every robot, with ``pose_source: fleet_poses``: the poses the
controllers read), the time from its publication to the reception of the first command that
robot's controller published after it, over every robot. Both times are the middleware's (the
message info's ``source_timestamp`` and ``received_timestamp``, on the system clock), so the
probe's own scheduling does not enter. Commands per second of wall time are counted per robot
(the slowest robot and the median), and the pose messages received per second (best effort: a
lost one is a sample less); the simulator's real-time factor is the simulated time over the
wall time between the first and the last of them, as they were stamped and published. The
node processes are read from ``/proc``: CPU seconds per wall second of the controllers, the
simulator and the supervisor; the controllers' CPU per command (all their CPU over all their
commands); the largest controller's peak RSS. ``machine_busy_cores`` is how many cores the whole
machine kept busy meanwhile (``/proc/stat``), ``others_busy_cores`` that minus the fleet and the
probe: the load of everything else. With more robots than the case study has, they start on a
random layout (campaign rules), or, beyond what its arena holds, on a grid in a grown arena.
Prints one JSON line; ``killed_at_stop`` names the nodes that did not end within ``STOP_GRACE``
s of SIGTERM. A node that exits during the run, or a robot whose controller never commands, ends
the probe with an error and that node's log. Needs rclpy (the ``ros`` extra).
"""

import argparse
import functools
import json
import math
import os
from pathlib import Path
import subprocess
import tempfile
import time
from typing import Any, Callable, cast, Dict, List, Mapping, Sequence, Tuple

import numpy as np
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.node import Node
import yaml

from wpfcbf_ros.benchmarks.fleet_step import fleet_layout
from wpfcbf_ros.benchmarks.timing import odometry_to_command
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.cdr_reader import read_stamp_cdr
from wpfcbf_ros.nodes.topics import CMD_VEL, FLEET_POSES, ODOM
from wpfcbf_ros.params.views import ControllerParameters
from wpfcbf_ros.params.yaml_file import load_parameter_file, ParameterFile
from wpfcbf_ros.ros.conversions import message_class
from wpfcbf_ros.runs.campaign import random_layout
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config
from wpfcbf_ros.runs.launch_plan import fleet_nodes, NodeLaunch, SIMULATOR_FQN, SUPERVISOR_FQN

__all__ = ['DEPLOYMENTS', 'node_figures']

#: The deployments the probe can start: the plan of the fleet's processes for a parameter file.
DEPLOYMENTS: Dict[str, Callable[[ParameterFile, str], List[NodeLaunch]]] = {
    'per_robot': fleet_nodes,
    'fleet': functools.partial(fleet_nodes, controllers='fleet'),
}

#: How long every controller is given to send its first command (s).
STARTUP_TIMEOUT = 120.0

#: How often the probe looks whether a node of the fleet has exited (s).
CHECK_PERIOD = 0.2

#: The probe's queue per topic: deep enough that a busy probe loses no sample.
QUEUE = 200

#: How long the nodes are given to end on SIGTERM before they are killed (s).
STOP_GRACE = 20.0


def _fleet_file(robots: int, folder: Path, trigger: str = 'odometry',
                pose_source: str = 'odometry') -> Path:
    """
    Return a copy of the case study's parameter file with ``robots`` robots and ``trigger``.

    ``control.trigger`` and ``pose_source`` go into the file's block of every controller
    node, which both deployments read, and ``pose_source`` into the supervisor's, as the launch
    line's ``pose_source`` sets it. Beyond the case study's six, the robots start on a
    random layout under the campaign rules; more robots than the case study's arena holds so
    start on the fleet-step benchmark's grid, in an arena grown to keep the density
    (:func:`~wpfcbf_ros.benchmarks.fleet_step.fleet_layout`).
    """
    base = default_params_file()
    tree = yaml.safe_load(base.read_text())
    tree['/**/controller']['ros__parameters']['control.trigger'] = trigger
    tree['/**/controller']['ros__parameters']['pose_source'] = pose_source
    tree['/supervisor']['ros__parameters']['pose_source'] = pose_source
    if robots != 6:
        config = load_fleet_config(base)
        try:
            poses = random_layout(np.random.default_rng([2026, robots]), robots,
                                  ControllerParameters.from_values(
                                      config.controllers['robot_1']))
        except ParameterError:
            poses, bounds = fleet_layout(robots)
            tree['/**']['ros__parameters']['arena.bounds'] = [float(b) for b in bounds]
        tree['/**']['ros__parameters']['robots'] = [f'robot_{i + 1}' for i in range(robots)]
        tree['/unicycle_sim']['ros__parameters']['initial_poses'] = poses.ravel().tolist()
    path = folder / f'fleet_{robots}.yaml'
    path.write_text(yaml.safe_dump(tree))
    return path


def _proc_figures(pid: int) -> Dict[str, float]:
    """Return a live process's CPU seconds and peak RSS (MiB), from ``/proc``."""
    ticks = os.sysconf('SC_CLK_TCK')
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    cpu = (int(fields[11]) + int(fields[12])) / ticks          # utime + stime
    status = Path(f'/proc/{pid}/status').read_text().splitlines()
    peak = [int(line.split()[1]) for line in status if line.startswith('VmHWM')]
    if not peak:                                               # a zombie has no memory lines
        raise RuntimeError(f'process {pid} has exited')
    return {'cpu_s': cpu, 'peak_rss_mib': peak[0] / 1024.0}


def _machine_busy_s() -> float:
    """Return the CPU seconds the whole machine has been busy (``/proc/stat``, all cores)."""
    fields = [int(v) for v in Path('/proc/stat').read_text().split('\n', 1)[0].split()[1:8]]
    idle = fields[3] + fields[4]                               # idle + iowait
    return (sum(fields) - idle) / os.sysconf('SC_CLK_TCK')


def _own_cpu_s() -> float:
    """Return the CPU seconds of this process (the probe)."""
    t = os.times()
    return t.user + t.system


def _log_tail(path: Path, chars: int = 2000) -> str:
    return path.read_text(errors='replace')[-chars:] if path.exists() else '(no log)'


def _check_alive(procs: Mapping[str, subprocess.Popen], logs: Mapping[str, Path]) -> None:
    """Raise, with its log, when a node of the fleet has exited during the run."""
    for fqn, proc in procs.items():
        if proc.poll() is not None:
            raise RuntimeError(f'{fqn} exited with code {proc.returncode} during the run; '
                               f'its log ends:\n{_log_tail(logs[fqn])}')


def _spin(executor: Executor, seconds: float, done: Callable[[], bool] = lambda: False,
          check: Callable[[], None] = lambda: None) -> None:
    """
    Spin for ``seconds`` or until ``done()``, calling ``check()`` every :data:`CHECK_PERIOD` s.

    One executor for the whole run, which waits once for every message ready together (rclpy's
    ``spin_once`` function rebuilds the wait set for each): the probe's own receiving takes
    less of the cores the fleet runs on. Not the EventsExecutor: in Jazzy's rclpy it fails on
    a callback that takes the message info, whose timestamps the probe needs.
    """
    now = time.monotonic()
    end, checked = now + seconds, now
    while now < end and not done():
        executor.spin_once(timeout_sec=0.01)
        now = time.monotonic()
        if now - checked >= CHECK_PERIOD:
            check()
            checked = now


def _subscribe(node: Node, ros_type: str, topic: str,
               callback: Callable[[Any, Dict[str, Any]], None]) -> None:
    """
    Subscribe the probe to ``topic``, raw, its callback given the message info too.

    Without rclpy's default QoS event handlers: the executor would go through each in Python
    at every wake-up, for every subscription.
    """
    node.create_subscription(message_class(ros_type), topic, cast(Any, callback), QUEUE,
                             raw=True, event_callbacks=SubscriptionEventCallbacks(
                                 use_default_callbacks=False))


def _stop(procs: Mapping[str, subprocess.Popen], grace: float = STOP_GRACE) -> List[str]:
    """SIGTERM every node, SIGKILL those still running after ``grace`` s; return those killed."""
    for proc in procs.values():
        if proc.poll() is None:
            proc.terminate()
    deadline = time.monotonic() + grace
    killed = []
    for fqn, proc in procs.items():
        try:
            proc.wait(max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            killed.append(fqn)
    return killed


def _controller_log(robot: str, controllers: Sequence[NodeLaunch],
                    logs: Mapping[str, Path]) -> Path:
    """Return the log of the process that controls ``robot``."""
    spec = next((s for s in controllers if s.namespace == robot), controllers[0])
    return logs[spec.fqn]


def _cpu(figures: Mapping[str, Dict[str, float]], fqns: Sequence[str]) -> float:
    return sum(figures[fqn]['cpu_s'] for fqn in fqns)


def _realtime_factor(clock: Sequence[Tuple[int, float]]) -> float:
    """
    Return the simulated seconds per second of ``clock``: (publication ns, stamp s) pairs.

    From the first and the last message received, so that messages lost on the way (the poses
    are best effort) do not count against the simulator; NaN with fewer than two.
    """
    if len(clock) < 2 or clock[-1][0] == clock[0][0]:
        return math.nan
    return (clock[-1][1] - clock[0][1]) / (1e-9 * (clock[-1][0] - clock[0][0]))


def node_figures(trigger: str = 'odometry', robots: int = 6, seconds: float = 20.0,
                 warmup: float = 2.0, executor: str = 'events',
                 deployment: str = 'per_robot',
                 pose_source: str = 'odometry') -> Dict[str, Any]:
    """
    Run the fleet and return the figures of ``seconds`` s.

    They are taken once every controller has sent a command, and ``warmup`` s more.
    """
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        params = _fleet_file(robots, folder, trigger, pose_source)
        plan = DEPLOYMENTS[deployment](load_parameter_file(params), str(params))
        controllers = [spec for spec in plan if spec.fqn not in (SIMULATOR_FQN, SUPERVISOR_FQN)]
        for spec in plan:
            spec.values['executor'] = executor
        names = list(next(s for s in plan if s.fqn == SIMULATOR_FQN).values['robots'])
        logs = {spec.fqn: folder / f'{spec.fqn.strip("/").replace("/", "_")}.log'
                for spec in plan}
        procs: Dict[str, subprocess.Popen] = {}
        odom_sent: Dict[str, List[int]] = {robot: [] for robot in names}
        cmd_times: Dict[str, List[Tuple[int, int]]] = {robot: [] for robot in names}
        heard: set = set()
        # (publication, simulated time) of the poses the controllers read (robot 1's odometry)
        sim_clock: List[Tuple[int, float]] = []
        recording = [False]
        rclpy.init()
        node = rclpy.create_node('latency_probe')
        spinner = SingleThreadedExecutor()
        try:
            for spec in plan:
                with logs[spec.fqn].open('wb') as log:
                    procs[spec.fqn] = subprocess.Popen(spec.command(params, folder), stdout=log,
                                                       stderr=subprocess.STDOUT)
            for robot in names:
                def odom(msg: Any, info: Dict[str, Any], robot: str = robot) -> None:
                    if recording[0]:
                        odom_sent[robot].append(info['source_timestamp'])
                        if robot == names[0]:
                            sim_clock.append((info['source_timestamp'], read_stamp_cdr(msg)))

                def cmd(msg: Any, info: Dict[str, Any], robot: str = robot) -> None:
                    heard.add(robot)
                    if recording[0]:
                        cmd_times[robot].append((info['source_timestamp'],
                                                 info['received_timestamp']))
                # rclpy hands a callback of two arguments the message info too; the probe
                # needs no message content, so it takes the bytes (raw) and decodes nothing
                if pose_source == 'odometry':
                    _subscribe(node, ODOM.ros_type, ODOM.name(robot), odom)
                _subscribe(node, CMD_VEL.ros_type, CMD_VEL.name(robot), cmd)
            if pose_source == 'fleet_poses':
                def poses(msg: Any, info: Dict[str, Any]) -> None:
                    if recording[0]:
                        for sent in odom_sent.values():
                            sent.append(info['source_timestamp'])
                        sim_clock.append((info['source_timestamp'], read_stamp_cdr(msg)))
                _subscribe(node, FLEET_POSES.ros_type, FLEET_POSES.name(), poses)
            spinner.add_node(node)
            _spin(spinner, STARTUP_TIMEOUT, lambda: len(heard) == len(names),
                  lambda: _check_alive(procs, logs))
            silent = sorted(set(names) - heard)
            if silent:
                raise RuntimeError(
                    f'no command from {", ".join(silent)} within {STARTUP_TIMEOUT:.0f} s; '
                    f'the log of {silent[0]}\'s controller ends:\n'
                    + _log_tail(_controller_log(silent[0], controllers, logs)))
            _spin(spinner, warmup)
            before = {fqn: _proc_figures(proc.pid) for fqn, proc in procs.items()}
            busy_before, own_before = _machine_busy_s(), _own_cpu_s()
            recording[0] = True
            begin = time.monotonic()
            _spin(spinner, seconds)
            wall = time.monotonic() - begin
            recording[0] = False
            busy, own = _machine_busy_s() - busy_before, _own_cpu_s() - own_before
            _check_alive(procs, logs)
            after = {fqn: _proc_figures(proc.pid) for fqn, proc in procs.items()}
        finally:
            spinner.shutdown()
            node.destroy_node()
            rclpy.try_shutdown()
            killed = _stop(procs)
        latencies = np.concatenate([odometry_to_command(odom_sent[r], cmd_times[r])
                                    for r in names])
        if not latencies.size:
            raise RuntimeError('no odometry followed by a command during the run; the log of '
                               f'{names[0]}\'s controller ends:\n'
                               + _log_tail(_controller_log(names[0], controllers, logs)))
    rates = np.array([len(cmd_times[r]) for r in names]) / wall
    commands = sum(len(cmd_times[r]) for r in names)
    fqns = [spec.fqn for spec in controllers]
    controller_cpu = _cpu(after, fqns) - _cpu(before, fqns)
    fleet_cpu = _cpu(after, list(procs)) - _cpu(before, list(procs))
    ms = 1e-6 * latencies
    return {'deployment': deployment, 'trigger': trigger, 'executor': executor,
            'pose_source': pose_source,
            'robots': robots, 'processes': len(plan), 'seconds': seconds, 'samples': len(ms),
            'commands_per_s_slowest': float(rates.min()),
            'commands_per_s_median': float(np.median(rates)),
            'odometry_per_s': float(np.median([len(odom_sent[r]) for r in names])) / wall,
            'simulator_realtime_factor': _realtime_factor(sim_clock),
            'latency_median_ms': float(np.median(ms)),
            'latency_p99_ms': float(np.percentile(ms, 99)),
            'controller_cpu_per_command_ms': 1e3 * controller_cpu / max(commands, 1),
            'controller_cpu_per_s': controller_cpu / wall,
            'simulator_cpu_per_s': (after[SIMULATOR_FQN]['cpu_s']
                                    - before[SIMULATOR_FQN]['cpu_s']) / wall,
            'supervisor_cpu_per_s': (after[SUPERVISOR_FQN]['cpu_s']
                                     - before[SUPERVISOR_FQN]['cpu_s']) / wall,
            'controller_peak_rss_mib': max(after[fqn]['peak_rss_mib'] for fqn in fqns),
            'probe_cpu_per_s': own / wall,
            'machine_busy_cores': busy / wall,
            'others_busy_cores': max(0.0, busy - fleet_cpu - own) / wall,
            'killed_at_stop': killed}


def main() -> None:
    """Print the figures of one run as a JSON line."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--deployment', choices=tuple(DEPLOYMENTS), default='per_robot')
    parser.add_argument('--trigger', choices=('timer', 'odometry'), default='odometry')
    parser.add_argument('--executor', choices=('events', 'single_threaded'), default='events')
    parser.add_argument('--pose-source', choices=('odometry', 'fleet_poses'),
                        default='odometry')
    parser.add_argument('--robots', type=int, default=6)
    parser.add_argument('--seconds', type=float, default=20.0)
    args = parser.parse_args()
    print(json.dumps(node_figures(args.trigger, args.robots, args.seconds,
                                  executor=args.executor, deployment=args.deployment,
                                  pose_source=args.pose_source)))


if __name__ == '__main__':
    main()
