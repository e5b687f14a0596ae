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
The fleet as separate processes over Cyclone DDS (loopback only), and its faults.

Each run is bounded (``--duration`` of simulated time, a wall-clock limit in the launcher, SIGKILL
after a grace period) and checked to leave no node process behind.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

from case_study_claims import assert_case_study_claims
from dds_support import require

require('cyclonedds')
launcher = require('wpfcbf_ros.dds.fleet_launcher')

from wpfcbf_ros.cli.main import main as wpfcbf  # noqa: E402
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config  # noqa: E402

CONFIG = load_fleet_config()
CMD_TIMEOUT = CONFIG.simulator['cmd_timeout']
COLLISION = CONFIG.simulator['collision.distance']


def assert_all_gone(pids):
    """Every node process ever started has exited and been reaped."""
    for ids in pids.values():
        for pid in ids:
            with pytest.raises(ProcessLookupError):
                os.kill(pid, 0)


@pytest.mark.slow
def test_case_study_over_dds_meets_the_same_claims(tmp_path):
    out = tmp_path / 'fleet'
    code = wpfcbf(['fleet', '--transport', 'dds', '--loopback', '--out', str(out),
                   '--duration', '60'])
    assert code == 0, (out / 'logs' / 'unicycle_sim.log').read_text()
    metrics = assert_case_study_claims(out)
    assert 15.0 <= metrics['fleet']['max_converge_time'] <= 30.0     # the paper: about 20 s
    logs = sorted(p.name for p in (out / 'logs').iterdir())
    assert logs == sorted(['supervisor.log', 'unicycle_sim.log'] +
                          [f'robot_{i}.log' for i in range(1, 7)])
    for log in (out / 'logs').iterdir():
        assert 'stopped after' in log.read_text(), log.name


def _run(tmp_path: Path, **kwargs):
    return launcher.run_fleet_dds(default_params_file(), tmp_path / 'logs', 60.0, loopback=True,
                                  **kwargs)


@pytest.mark.slow
def test_a_killed_controller_stops_its_robot_and_a_restarted_one_rejoins(tmp_path):
    kill_at, restart_at = 4.0, 8.0
    run = _run(tmp_path, schedule=[
        launcher.ScheduledAction(kill_at, lambda p: p.kill('robot_3', signal.SIGKILL)),
        launcher.ScheduledAction(restart_at, lambda p: p.start('robot_3'))])
    track = run.observer.tracks['robot_3']
    # The simulator stops robot_3 once its last command is older than cmd_timeout ...
    stopped = [(t, x, y, v) for t, x, y, v in track
               if kill_at + CMD_TIMEOUT + 0.2 < t < restart_at]
    assert len(stopped) > 60 and all(v == 0.0 for *_, v in stopped)
    assert len({(x, y) for _, x, y, _ in stopped}) == 1
    assert run.observer.timeouts > 0
    # ... the others keep their distance, and the restarted controller brings it in.
    fleet_m = run.outcome
    assert run.observer.collisions == 0 and run.observer.wall_violations == 0
    assert fleet_m.min_pair_distance >= COLLISION
    assert all(r.converged for r in fleet_m.robots)
    assert len(run.pids['robot_3']) == 2
    assert run.exit_codes['robot_3'] == 0 and run.exit_codes['unicycle_sim'] == 0
    assert_all_gone(run.pids)


@pytest.mark.slow
def test_dropped_and_delayed_odometry_stop_the_robot_safely(tmp_path):
    drop = ('/robot_2/odom', 3.0, 6.0)
    faults = {'unicycle_sim': [f'drop:{drop[0]}:{drop[1]}:{drop[2]}',
                               'delay:/robot_5/odom:3.0:12.0:0.25']}
    run = _run(tmp_path, faults=faults)
    rows = [r for r in run.observer.rows if r[1] == 'robot_2']
    stopped = [r for r in rows if r[9] == 'stopped']
    # robot_2's controller sees its odometry go stale and commands zero until it is back.
    assert len(stopped) > 30 and all(r[5] == 0.0 and r[6] == 0.0 for r in stopped)
    assert run.observer.collisions == 0 and run.observer.wall_violations == 0
    assert run.outcome.min_pair_distance >= COLLISION
    assert all(r.converged for r in run.outcome.robots)
    assert_all_gone(run.pids)


class FleetStatusListener:
    """Keeps the stale pairs of every /fleet/status, robot_1's stale neighbours and stops."""

    def __init__(self):
        self.listed, self.reported = set(), set()
        self.stops = []             # (simulated time, reason) of robot_1's stopped statuses
        self.sim_time = 0.0         # the latest /clock: fault windows are in simulated time

    def subscriptions(self):
        return {'/fleet/status': self.fleet_callback, '/robot_1/fcbf_status': self.callback,
                '/clock': self.clock_callback}

    def clock_callback(self, msg, now):
        self.sim_time = msg.stamp
        return []

    def timers(self):
        return []

    def fleet_callback(self, msg, now):
        self.listed.update(msg.stale_neighbours)
        return []

    def callback(self, msg, now):
        self.reported.update(msg.stale_neighbours)
        if msg.qp_status == 'stopped':
            self.stops.append((self.sim_time, msg.reason))
        return []


def params_with(tmp_path: Path, **controller) -> Path:
    """Return the case study's parameter file with controller values added to /**/controller."""
    text = default_params_file().read_text()
    lines = ''.join(f'    {k}: {v}\n' for k, v in controller.items())
    path = tmp_path / 'params.yaml'
    path.write_text(text.replace('/**/controller:\n  ros__parameters:\n',
                                 '/**/controller:\n  ros__parameters:\n' + lines, 1))
    return path


@pytest.mark.parametrize('action', ['stop', 'keep'])
@pytest.mark.slow
def test_a_neighbour_whose_odometry_one_reader_loses_drives_on_and_is_not_hit(tmp_path, action):
    """
    Lose robot_2's odometry at robot_1's controller only, from 3 to 9 s.

    robot_2, whose own controller hears it, drives on: robot_1 avoids robot_2's grown disc,
    and past neighbour_timeout stops (stop) or keeps the disc growing (keep).
    """
    listener = FleetStatusListener()
    params = params_with(tmp_path, neighbour_timeout_action=action)
    run = launcher.run_fleet_dds(params, tmp_path / 'logs', 60.0, loopback=True,
                                 faults={'robot_1': ['in:drop:/robot_2/odom:3:9']},
                                 listeners=[listener])
    moving = [v for t, _, _, v in run.observer.tracks['robot_2'] if 3.5 < t < 9.0]
    assert sum(v != 0.0 for v in moving) > 60              # robot_2 drove on
    assert ('robot_2',) == tuple(sorted(listener.reported))
    assert ('robot_1', 'robot_2') in listener.listed        # the supervisor lists it
    # Past neighbour_timeout (1 s into the fault) robot_1 stops for robot_2 only with stop.
    lost = [t for t, reason in listener.stops
            if 4.5 < t < 9.0 and 'older than neighbour_timeout' in reason]
    assert (len(lost) > 30) == (action == 'stop'), listener.stops
    assert run.observer.collisions == 0 and run.observer.wall_violations == 0
    assert run.outcome.min_pair_distance >= COLLISION
    assert all(r.converged for r in run.outcome.robots)
    assert_all_gone(run.pids)


def _children_of(launcher_pid, direct=False):
    """
    Pids whose environment names ``launcher_pid`` as their launcher (Linux /proc).

    With ``direct``, only the launcher's own children: a node may run a short-lived
    process of its own, which inherits the environment.
    """
    found = []
    for entry in Path('/proc').iterdir():
        if not entry.name.isdigit():
            continue
        try:
            environ = (entry / 'environ').read_bytes().split(b'\0')
            parent = int((entry / 'stat').read_text().rsplit(')', 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue
        if f'WPFCBF_PARENT_PID={launcher_pid}'.encode() in environ and (
                parent == launcher_pid or not direct):
            found.append(int(entry.name))
    return found


@pytest.mark.skipif(not sys.platform.startswith('linux'), reason='PR_SET_PDEATHSIG is Linux')
@pytest.mark.slow
def test_nodes_die_with_a_killed_launcher(tmp_path):
    launcher_proc = subprocess.Popen(
        [sys.executable, '-m', 'wpfcbf_ros', 'fleet', '--transport', 'dds', '--loopback',
         '--out', str(tmp_path), '--duration', '60', '--no-plot'],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60.0
        while len(_children_of(launcher_proc.pid, direct=True)) < 8 and (
                time.monotonic() < deadline):
            time.sleep(0.2)
        assert len(_children_of(launcher_proc.pid, direct=True)) == 8
    finally:
        launcher_proc.kill()
        launcher_proc.wait()
    deadline = time.monotonic() + 20.0
    while _children_of(launcher_proc.pid) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _children_of(launcher_proc.pid) == []
