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
``wpfcbf soak``: the DDS fleet on loopback through a seeded schedule of faults, for minutes.

The fleet of a parameter file runs as in ``wpfcbf fleet --transport dds`` (one process per
node, :class:`~wpfcbf_ros.dds.fleet_launcher.FleetProcesses`) for ``minutes`` of wall time
after start-up, through the faults of :func:`~wpfcbf_ros.dds.soak_plan.plan_faults`, planned
for as many simulated minutes: on a loaded machine simulated time runs slower, and the faults
it does not reach are not injected. A fault is *survived* when, within a bound (simulated
time) after it ends, the fleet works again where it was hit:

- a controller killed, or one whose own or neighbour's odometry was dropped or delayed: that
  controller commands its robot again (a status that is not ``stopped``) within
  :data:`RECOVER` s;
- the supervisor restarted: its fleet status is heard again within :data:`RECOVER` s;
- a reset: the supervisor restarts Algorithm 1 for the robot (a switch to ``nominal``) and the
  robot converges again (a switch to ``converged``) within :data:`RECONVERGE` s.

A fault whose bound runs past the end is ``open``, neither survived nor failed. Survival is
counted, not checked: a robot that stays stopped is safe, and on a loaded machine a restarted
node can take longer than the bound to start. The checks: no collision (the simulator's,
collision centres closer than ``collision.distance``), no wall violation, no node that exited
unasked, every process ever started gone at the end (by PID), and every node process's RSS
growth after :data:`RSS_WARMUP` s under :data:`RSS_LIMIT_MIB`.
"""

from dataclasses import asdict
import json
import math
import os
from pathlib import Path
import signal
import time
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

from wpfcbf_ros.dds.channels import reliable_qos
from wpfcbf_ros.dds.fleet_launcher import (FleetProcesses, LaunchError, SIMULATOR,
                                           SUPERVISOR)
from wpfcbf_ros.dds.node_process import PARENT_ENV
from wpfcbf_ros.dds.participant import open_participant
from wpfcbf_ros.dds.runtime import DdsNode
from wpfcbf_ros.dds.soak_plan import CLASSES, draw_pose, Fault, fault_rules, plan_faults
from wpfcbf_ros.dds.soak_watch import RssSampler, SoakWatch
from wpfcbf_ros.nodes.messages import PoseReset
from wpfcbf_ros.nodes.topics import RESET_TOPIC
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config

__all__ = ['RECONVERGE', 'RECOVER', 'RSS_LIMIT_MIB', 'RSS_WARMUP', 'judge', 'run_soak']

#: Simulated seconds after a fault ends within which the robot must be commanded again.
RECOVER = 20.0
#: Simulated seconds after a reset within which the robot must converge again.
RECONVERGE = 60.0
#: Wall seconds of each process's life before its RSS is taken as the baseline (a node
#: starts in a few seconds idle, up to a minute on a loaded machine).
RSS_WARMUP = 60.0
#: The goal on each node process's RSS growth after warm-up (MiB).
RSS_LIMIT_MIB = 5.0
#: Wall seconds between RSS samples.
RSS_PERIOD = 2.0
#: Reset poses: this far inside the walls, this far from every other robot and from the
#: barrier's polar centre (m).
WALL_MARGIN, CLEARANCE, POLE_CLEARANCE = 0.3, 0.5, 0.35


class _ResetPublisher:
    """A node logic that only publishes pose resets."""

    def subscriptions(self) -> Dict[str, Callable]:
        return {}

    def publications(self) -> List[str]:
        return [RESET_TOPIC]

    def timers(self) -> List:
        return []


def _first_after(entries: List[Tuple[float, str]], since: float, stage: str) -> float:
    """Return the time of the first ``stage`` switch at or after ``since`` (inf if none)."""
    return next((t for t, s in entries if t >= since and s == stage), math.inf)


def judge(fault: Fault, watch: SoakWatch, now: float) -> Tuple[str, Optional[float]]:
    """
    Return a fault's outcome at simulated time ``now``, and how long recovery took (s).

    ``survived``, ``failed`` (the bound passed), ``open`` (the bound has not passed yet), or
    for a reset the simulator did not apply, ``refused``. The watch keeps only the latest
    command and fleet status, so this is called as the soak runs, until it is not ``open``.
    """
    if fault.kind == 'supervisor_restart':
        back, bound = watch.fleet_status_time, fault.end + RECOVER
        done = back if back > fault.end else math.inf
    elif fault.kind == 'reset':
        applied = [t for t, robot in watch.resets if robot == fault.robot and t >= fault.start]
        if not applied:
            return ('refused' if now > fault.start + RECOVER else 'open'), None
        nominal = _first_after(watch.switches[fault.robot], applied[0], 'nominal')
        done = _first_after(watch.switches[fault.robot], nominal, 'converged')
        bound = applied[0] + RECONVERGE
    else:
        back = watch.commanded.get(fault.robot, -math.inf)
        done, bound = (back if back > fault.end else math.inf), fault.end + RECOVER
    if done <= bound:
        return 'survived', done - fault.end
    return ('failed' if now > bound else 'open'), None


class _Soak:
    """The state of one soak run: processes, listener, schedule, samples."""

    def __init__(self, params_file: Path, out: Path, seed: int, minutes: float,
                 loopback: bool) -> None:
        self.config = load_fleet_config(params_file)
        self.duration = 60.0 * minutes
        self.faults = plan_faults(seed, self.config.robots, self.duration)
        self.watch = SoakWatch(self.config)
        participant = open_participant(loopback)
        self.listener = DdsNode(self.watch, participant, reader_qos=reliable_qos(depth=200))
        self.resetter = DdsNode(_ResetPublisher(), participant)
        self.procs = FleetProcesses(params_file, out / 'logs', loopback=loopback,
                                    faults=fault_rules(self.faults))
        self.rss = RssSampler(RSS_WARMUP)
        self.rng = np.random.default_rng([seed, 1])
        self.actions = sorted(self._actions(), key=lambda a: a[0])
        self.unexpected: List[Dict[str, Any]] = []
        #: The outcome of each fault, by index, once it is no longer open.
        self.outcomes: Dict[int, Tuple[str, Optional[float]]] = {}
        self.asked: set = set()
        p = next(iter(self.config.controllers.values()))
        self.pole = (0.0, -1.0 / p['barrier.kappa'])

    def _actions(self):
        for fault in self.faults:
            key = fault.robot or SUPERVISOR
            if fault.kind in ('controller_kill', 'supervisor_restart'):
                yield fault.start, lambda k=key: self.kill(k)
                yield fault.end, lambda k=key: self.restart(k)
            elif fault.kind == 'reset':
                yield fault.start, lambda r=fault.robot: self.reset(r)

    def kill(self, key: str) -> None:
        self.asked.add(key)
        self.procs.kill(key, signal.SIGKILL)

    def restart(self, key: str) -> None:
        self.procs.start(key)
        self.asked.discard(key)

    def reset(self, robot: str) -> None:
        bounds = self.config.simulator['arena.bounds']
        pose = draw_pose(self.rng, bounds, self.watch.positions(robot), wall_margin=WALL_MARGIN,
                         clearance=CLEARANCE, avoid=self.pole, avoid_radius=POLE_CLEARANCE)
        if pose is not None:
            self.resetter.publish([(RESET_TOPIC, PoseReset(self.watch.sim_time, robot, *pose))])

    def start(self, timeout: float) -> None:
        for key in (SUPERVISOR, *self.config.robots):
            self.procs.start(key)
        deadline = time.monotonic() + timeout
        while set(self.config.robots) - self.watch.heard:
            if time.monotonic() > deadline:
                missing = sorted(set(self.config.robots) - self.watch.heard)
                raise LaunchError(f'controllers not heard from within {timeout:g} s: {missing}')
            self.revive()
            self.listener.spin_once(0.05)
        self.procs.start(SIMULATOR)

    def revive(self) -> None:
        """Record and restart a node that exited unasked (the soak goes on)."""
        for key, code in self.procs.dead():
            if key in self.asked:
                continue
            self.unexpected.append({'node': key, 'exit_code': code,
                                    'sim_time': self.watch.sim_time,
                                    'log': self.procs.log_tail(key, 5)})
            self.procs.start(key)

    def judge_faults(self) -> None:
        """Settle the outcome of every fault that has started and is still open."""
        now = self.watch.sim_time
        for i, fault in enumerate(self.faults):
            if fault.start <= now and i not in self.outcomes:
                outcome = judge(fault, self.watch, now)
                if outcome[0] != 'open':
                    self.outcomes[i] = outcome

    def running(self) -> Dict[str, int]:
        return {k: p.pid for k, p in self.procs.processes.items() if p.poll() is None}

    def run(self, progress: Optional[Callable[[float], None]], startup_timeout: float) -> float:
        """Run the schedule for ``minutes`` of wall time; return the wall time it ran."""
        self.start(startup_timeout)
        started = time.monotonic()
        sampled = -math.inf
        pending = list(self.actions)
        while time.monotonic() - started < self.duration:
            self.listener.spin_once(0.05)
            while pending and self.watch.sim_time >= pending[0][0]:
                pending.pop(0)[1]()
            self.revive()
            self.judge_faults()
            if time.monotonic() - sampled >= RSS_PERIOD:
                sampled = time.monotonic()
                self.rss.sample(self.running(), sampled)
            if progress is not None:
                progress(time.monotonic() - started)
        return time.monotonic() - started


def _leaked(pids: Dict[str, List[int]]) -> List[int]:
    """Return the pids still alive that are node processes of this launcher."""
    mark = f'{PARENT_ENV}={os.getpid()}'.encode()
    leaked = []
    for ids in pids.values():
        for pid in ids:
            try:
                environ = Path(f'/proc/{pid}/environ').read_bytes().split(b'\0')
            except OSError:
                continue
            if mark in environ:
                leaked.append(pid)
    return leaked


def _report(soak: _Soak, exit_codes: Dict[str, int], wall: float, seed: int,
            minutes: float) -> Dict[str, Any]:
    watch, now = soak.watch, soak.watch.sim_time
    faults, by_class = [], {k: {'injected': 0, 'survived': 0, 'failed': 0, 'open': 0,
                                'refused': 0} for k in CLASSES}
    for i, fault in enumerate(soak.faults):
        if fault.start > now:
            continue
        outcome, after = soak.outcomes.get(i, ('open', None))
        by_class[fault.kind]['injected'] += 1
        by_class[fault.kind][outcome] += 1
        faults.append({**asdict(fault), 'outcome': outcome, 'recovered_after': after})
    processes: Dict[str, List[Dict[str, Any]]] = {}
    growth: Dict[str, Optional[float]] = {}
    for key, pids in soak.procs.pids.items():
        processes[key] = [{'pid': pid, **soak.rss.growth(pid)} for pid in pids]
        judged = [p['growth_mib'] for p in processes[key] if p['growth_mib'] is not None]
        growth[key] = max(judged) if judged else None
    leaked = _leaked(soak.procs.pids)
    limit = soak.config.simulator['collision.distance']
    checks = {
        'collisions': not watch.collisions and watch.min_pair_distance >= limit,
        'wall_violations': not watch.wall_violations,
        'leaked_processes': not leaked,
        'unexpected_exits': not soak.unexpected,
        'rss_growth': all(g is None or g < RSS_LIMIT_MIB for g in growth.values()),
    }
    return {
        'seed': seed, 'minutes': minutes, 'robots': list(soak.config.robots),
        'params_file': soak.config.source, 'sim_time': now, 'wall_time': wall,
        'bounds': {'recover_s': RECOVER, 'reconverge_s': RECONVERGE,
                   'rss_warmup_s': RSS_WARMUP, 'rss_limit_mib': RSS_LIMIT_MIB},
        'faults': faults, 'by_class': by_class,
        'collisions': len(watch.collisions),
        'collision_events': [[t, *pair] for t, pair in watch.collisions[:20]],
        'wall_violations': len(watch.wall_violations),
        'min_pair_distance': watch.min_pair_distance, 'collision_distance': limit,
        'resets_applied': len(watch.resets),
        'stale_neighbours_listed': sorted(f'{r}:{n}' for r, n in watch.stale_seen),
        'processes': processes, 'exit_codes': exit_codes, 'leaked': leaked,
        'unexpected_exits': soak.unexpected, 'rss_growth_mib': growth,
        'checks': checks, 'passed': all(checks.values()),
    }


def run_soak(minutes: float, seed: int, out: Path, *, params_file: Optional[Path] = None,
             loopback: bool = True, startup_timeout: float = 60.0,
             progress: Optional[Callable[[float], None]] = None) -> Dict[str, Any]:
    """
    Run the soak, write ``out/soak.json`` (and the nodes' logs in ``out/logs``); return it.

    ``progress(t)`` is called with the wall time since start-up as the soak goes.

    Raises
    ------
    ValueError
        ``minutes`` is not positive, or the fleet has fewer than two robots.
    LaunchError
        A controller was not heard from within ``startup_timeout`` s.

    """
    if not minutes > 0.0:
        raise ValueError(f'soak: expected minutes > 0, got {minutes}')
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    soak = _Soak(Path(params_file or default_params_file()), out, seed, minutes, loopback)
    with soak.procs:
        wall = soak.run(progress, startup_timeout)
    exit_codes = soak.procs.stop_all()
    soak.listener.close()
    soak.resetter.close()
    report = _report(soak, exit_codes, wall, seed, minutes)
    (out / 'soak.json').write_text(json.dumps(report, indent=1, default=str) + '\n')
    return report
