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
``wpfcbf fleet --transport dds``: every node of a fleet as its own process.

The simulator, one controller per robot and the supervisor run as separate processes, recorded
by a listening participant in the launching process.

Controllers and the supervisor start first; the simulator starts once every controller is heard
from, so that simulated time 0 finds the fleet ready, as a launch file's ordering would. The
run ends when the supervisor reports every robot converged (plus ``hold`` s), when ``duration``
simulated seconds pass, or when a node dies unasked. Every process is stopped with SIGTERM (then
SIGKILL after a grace period) whatever happens, and dies with its parent on Linux.
"""

from dataclasses import dataclass, field
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

from wpfcbf_ros.dds.channels import reliable_qos
from wpfcbf_ros.dds.observer import FleetObserver
from wpfcbf_ros.dds.node_process import PARENT_ENV
from wpfcbf_ros.dds.participant import open_participant
from wpfcbf_ros.dds.runtime import DdsNode
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.metrics import FleetOutcome
from wpfcbf_ros.runs.run import Tee

__all__ = ['DdsFleetRun', 'FleetProcesses', 'LaunchError', 'ScheduledAction', 'run_fleet_dds']

SIMULATOR = 'unicycle_sim'
SUPERVISOR = 'supervisor'
#: Seconds a process is given to exit on SIGTERM before SIGKILL.
GRACE = 5.0


class LaunchError(RuntimeError):
    """A node did not start, or died while the fleet ran."""


class FleetProcesses:
    """
    The node processes of one fleet, by key: ``unicycle_sim``, ``supervisor`` or a robot name.

    Output of each process goes to ``<log_dir>/<key>.log`` (appended across restarts).
    """

    def __init__(self, params_file: Path, log_dir: Path, *, loopback: bool = False,
                 faults: Optional[Mapping[str, Sequence[str]]] = None,
                 env: Optional[Mapping[str, str]] = None) -> None:
        self.params_file = Path(params_file)
        self.log_dir = Path(log_dir)
        self.loopback = loopback
        self.faults = dict(faults or {})
        self.env = dict(os.environ if env is None else env)
        self.env[PARENT_ENV] = str(os.getpid())
        self.processes: Dict[str, subprocess.Popen] = {}
        self.pids: Dict[str, List[int]] = {}
        self.robots = load_fleet_config(self.params_file).robots
        unknown = sorted(set(self.faults) - {SIMULATOR, SUPERVISOR, *self.robots})
        if unknown:
            raise LaunchError(f'faults for {unknown}: not nodes of this fleet (expected '
                              f'{SIMULATOR}, {SUPERVISOR} or one of {list(self.robots)})')

    def command(self, key: str) -> List[str]:
        """Return the command line that starts node ``key``."""
        kind = key if key in (SIMULATOR, SUPERVISOR) else 'controller'
        cmd = [sys.executable, '-m', 'wpfcbf_ros', 'node', kind, '--transport', 'dds',
               '--params', str(self.params_file)]
        if kind == 'controller':
            cmd += ['--name', key]
        if self.loopback:
            cmd.append('--loopback')
        for rule in self.faults.get(key, ()):
            cmd += ['--inject', rule]
        return cmd

    def start(self, key: str) -> None:
        """Start node ``key`` (again, if it was stopped)."""
        if key in self.processes and self.processes[key].poll() is None:
            raise LaunchError(f'{key} is already running')
        self.log_dir.mkdir(parents=True, exist_ok=True)
        with (self.log_dir / f'{key}.log').open('ab') as out:
            self.processes[key] = subprocess.Popen(
                self.command(key), stdin=subprocess.DEVNULL, stdout=out,
                stderr=subprocess.STDOUT, env=self.env)
        self.pids.setdefault(key, []).append(self.processes[key].pid)

    def kill(self, key: str, sig: int = signal.SIGKILL) -> None:
        """Send ``sig`` to node ``key`` and wait for it to exit."""
        proc = self.processes[key]
        proc.send_signal(sig)
        proc.wait(GRACE)

    def dead(self) -> List[Tuple[str, int]]:
        """Return the (key, exit code) of the nodes that exited."""
        return [(k, p.returncode) for k, p in self.processes.items() if p.poll() is not None]

    def log_tail(self, key: str, lines: int = 20) -> str:
        """Return the end of node ``key``'s log."""
        path = self.log_dir / f'{key}.log'
        text = path.read_text(errors='replace') if path.exists() else ''
        return '\n'.join(text.splitlines()[-lines:])

    def stop_all(self) -> Dict[str, int]:
        """SIGTERM every running node, SIGKILL what is left after the grace period."""
        running = [p for p in self.processes.values() if p.poll() is None]
        for proc in running:
            proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + GRACE
        for proc in running:
            try:
                proc.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        return {k: p.returncode for k, p in self.processes.items()}

    def __enter__(self) -> 'FleetProcesses':
        return self

    def __exit__(self, *exc) -> None:
        self.stop_all()


@dataclass(order=True)
class ScheduledAction:
    """Something to do to the processes at a simulated time (fault tests: kill, restart)."""

    time: float
    action: Callable[[FleetProcesses], None] = field(compare=False)


@dataclass(frozen=True)
class DdsFleetRun:
    """What a fleet run over DDS produced."""

    outcome: FleetOutcome
    observer: FleetObserver
    #: Each node's exit code (its last run's, for a restarted node); 0 is a clean stop.
    exit_codes: Dict[str, int]
    #: Each node's process ids, one per start.
    pids: Dict[str, List[int]]


def _wait_for_controllers(node: DdsNode, observer: FleetObserver, procs: FleetProcesses,
                          timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while set(observer.robots) - observer.heard:
        if time.monotonic() > deadline:
            missing = sorted(set(observer.robots) - observer.heard)
            raise LaunchError(f'controllers not heard from within {timeout:g} s: {missing}')
        _check_alive(procs)
        node.spin_once(0.05)


def _check_alive(procs: FleetProcesses, expected: Sequence[str] = ()) -> None:
    for key, code in procs.dead():
        if key not in expected:
            raise LaunchError(f'{key} exited with code {code}:\n{procs.log_tail(key)}')


def run_fleet_dds(params_file: Path, log_dir: Path, duration: float, *,
                  loopback: bool = False, hold: float = 1.0,
                  faults: Optional[Mapping[str, Sequence[str]]] = None,
                  schedule: Sequence[ScheduledAction] = (), startup_timeout: float = 60.0,
                  progress: Optional[Callable[[float, int, int], None]] = None,
                  listeners: Sequence[Any] = ()) -> DdsFleetRun:
    """
    Run the fleet of ``params_file`` as separate processes over DDS; return what was recorded.

    ``schedule`` runs actions on the processes at simulated times; a node an action stopped is
    not an error. ``progress(t, converged, robots)`` is called about once per simulated second.
    ``listeners`` (a bag writer) hear what the observer hears, when it hears it, on the
    observer's simulated time (that of the latest odometry).

    Raises
    ------
    LaunchError
        A controller was not heard from within ``startup_timeout`` s, or a node died.

    """
    config = load_fleet_config(params_file)
    observer = FleetObserver(config)
    logic = Tee(observer, *listeners, clock=lambda: observer.sim_time) if listeners else observer
    node = DdsNode(logic, open_participant(loopback), reader_qos=reliable_qos(depth=200))
    pending = sorted(schedule)
    acted: List[str] = []
    rtf = config.simulator['real_time_factor']
    procs = FleetProcesses(params_file, log_dir, loopback=loopback, faults=faults)
    with procs:
        for key in (SUPERVISOR, *config.robots):
            procs.start(key)
        _wait_for_controllers(node, observer, procs, startup_timeout)
        procs.start(SIMULATOR)
        start = time.monotonic()
        converged_at: Optional[float] = None
        reported = 0.0
        # A stalled simulator must not hang the launcher: wall time is bounded too.
        wall_limit = duration / rtf + startup_timeout
        while observer.sim_time < duration and time.monotonic() - start < wall_limit:
            node.spin_once(0.05)
            while pending and observer.sim_time >= pending[0].time:
                before = {k for k, _ in procs.dead()}
                pending.pop(0).action(procs)
                acted += [k for k, _ in procs.dead() if k not in before]
            _check_alive(procs, acted)
            if progress is not None and observer.sim_time >= reported + 1.0:
                reported = observer.sim_time
                done = sum(h[-1][1] == 'converged' for h in observer.history.values())
                progress(observer.sim_time, done, len(config.robots))
            if observer.all_converged and converged_at is None:
                converged_at = observer.sim_time
            if converged_at is not None and observer.sim_time >= converged_at + hold:
                break
        wall = time.monotonic() - start
    node.close()
    return DdsFleetRun(observer.outcome(wall), observer, procs.stop_all(), procs.pids)
