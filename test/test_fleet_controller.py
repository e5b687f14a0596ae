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

"""The fleet controller publishes what one controller per robot publishes, on the same inputs."""

from collections import defaultdict
import dataclasses
from pathlib import Path
import random
import subprocess
import sys

import pytest

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes import (ControllerLogic, FleetControllerLogic, InProcessBus,
                              SimulatorLogic, SupervisorLogic)
from wpfcbf_ros.nodes.controller import share_odometry
from wpfcbf_ros.nodes.messages import Odometry
from wpfcbf_ros.nodes.topics import cmd_vel_topic, odom_topic, route, status_topic
from wpfcbf_ros.params.yaml_file import load_parameter_file
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.launch_plan import controller_values, fleet_nodes

from ros_support import require_rclpy

CONFIG = Path(__file__).resolve().parents[1] / 'config'


class Tap:
    """Every command and status of the robots, with the time it was published."""

    def __init__(self, robots):
        self.robots = robots
        self.log = defaultdict(list)

    def subscriptions(self):
        return {topic: self._store(topic) for r in self.robots
                for topic in (cmd_vel_topic(r), status_topic(r))}

    def timers(self):
        return []

    def _store(self, topic):
        def callback(msg, now):
            self.log[topic].append((now, msg))
            return []
        return callback


class FaultySimulator:
    """The simulator, with ``robot``'s odometry lost in ``gap`` and one of ``bad``'s non-finite."""

    def __init__(self, simulator, robot='robot_3', gap=(3.0, 4.5), bad=('robot_2', 2.0)):
        self.simulator = simulator
        self.robot, self.gap, self.bad = robot, gap, bad

    def subscriptions(self):
        return self.simulator.subscriptions()

    def timers(self):
        return [(period, self._filtered(handler)) for period, handler in self.simulator.timers()]

    def _filtered(self, handler):
        def callback(now):
            out = []
            for topic, msg in handler(now):
                if topic == odom_topic(self.robot) and self.gap[0] <= now < self.gap[1]:
                    continue
                bad = topic == odom_topic(self.bad[0]) and abs(now - self.bad[1]) < 0.02
                out.append((topic, dataclasses.replace(msg, x=float('nan')) if bad else msg))
            return out
        return callback


def run(path, fleet, duration, faults=False, **overrides):
    """Run a fleet file on the bus; return the tap and the controller node(s)."""
    cfg = load_fleet_config(path)
    bus = InProcessBus()
    simulator = SimulatorLogic(cfg.simulator)
    members = [ControllerLogic({**p, **overrides}) for p in cfg.controllers.values()]
    controllers = [FleetControllerLogic(members)] if fleet else members
    tap = Tap(cfg.robots)
    for node in (FaultySimulator(simulator) if faults else simulator, *controllers,
                 SupervisorLogic(cfg.supervisor), tap):
        bus.add(node)
    for topic, msg in simulator.odometry(0.0):
        bus.publish(topic, msg)
    bus.run_until(duration)
    return tap, controllers


def assert_same(a, b):
    """Assert that two runs published the same commands and statuses (solve times aside)."""
    assert set(a.log) == set(b.log)
    for topic, published in a.log.items():
        assert len(published) == len(b.log[topic]), topic
        for (t_a, m_a), (t_b, m_b) in zip(published, b.log[topic], strict=True):
            assert t_a == t_b, topic
            fields_a, fields_b = dataclasses.asdict(m_a), dataclasses.asdict(m_b)
            fields_a.pop('solve_time', None)
            fields_b.pop('solve_time', None)
            assert fields_a.keys() == fields_b.keys()
            for name, value in fields_a.items():
                if isinstance(value, float):
                    assert fields_b[name] == pytest.approx(value, rel=1e-9, abs=1e-9), \
                        (topic, t_a, name)
                else:
                    assert fields_b[name] == value, (topic, t_a, name)


@pytest.mark.parametrize('poses', ['odometry', 'fleet_poses'])
@pytest.mark.parametrize('trigger', ['timer', 'odometry'])
def test_the_case_study_is_the_same_with_one_fleet_controller(trigger, poses):
    overrides = {'qp.solver': 'exact', 'control.trigger': trigger, 'pose_source': poses}
    per_robot, _ = run(CONFIG / 'case_study.yaml', False, 8.0, **overrides)
    fleet, (node,) = run(CONFIG / 'case_study.yaml', True, 8.0, **overrides)
    assert_same(per_robot, fleet)
    stages = {m.stage for topic, log in fleet.log.items() if topic.endswith('status')
              for _, m in log}
    assert len(stages) > 1, 'the supervisor switched no stage'
    assert node.batches >= 8.0 * 30 - 2 and node.alone == 0


@pytest.mark.slow
def test_coordinated_entry_is_the_same_with_one_fleet_controller():
    overrides = {'qp.solver': 'exact', 'control.trigger': 'timer'}
    per_robot, _ = run(CONFIG / 'admission.yaml', False, 25.0, **overrides)
    fleet, (node,) = run(CONFIG / 'admission.yaml', True, 25.0, **overrides)
    assert_same(per_robot, fleet)
    deadlock = {m.deadlock for _, m in fleet.log[status_topic('robot_1')]}
    assert 'hold' in deadlock and 'none' in deadlock, deadlock
    assert node.alone == 0


def test_a_lost_neighbour_and_an_invalid_pose_are_handled_as_by_each_controller():
    overrides = {'qp.solver': 'exact', 'control.trigger': 'timer'}
    per_robot, _ = run(CONFIG / 'case_study.yaml', False, 6.0, faults=True, **overrides)
    fleet, (node,) = run(CONFIG / 'case_study.yaml', True, 6.0, faults=True, **overrides)
    assert_same(per_robot, fleet)
    statuses = [m for _, m in fleet.log[status_topic('robot_1')]]
    assert any('robot_3' in m.stale_neighbours for m in statuses)
    assert any('older than neighbour_timeout: robot_3' in m.reason for m in statuses)
    assert statuses[-1].rejected_inputs >= 1 and statuses[-1].qp_status != 'stopped'
    own = [m.reason for _, m in fleet.log[status_topic('robot_3')]]
    assert any(reason.startswith('odometry stale') for reason in own)
    assert node.alone > 0 and node.batches > 0


def test_odometry_shared_with_the_fleet_is_taken_as_each_controller_takes_it():
    rng = random.Random(7)
    params = {'robot_name': 'robot_1', 'neighbours': ['robot_2', 'robot_3'],
              'odom_timeout': 0.5}
    shared, alone = ControllerLogic(params), ControllerLogic(params)
    now = 0.0
    for _ in range(400):
        now += rng.choice([0.0, 0.03, -1.0]) if now > 1.0 else 0.03
        source = rng.choice(['robot_2', 'robot_3'])
        stamp = now + rng.choice([0.0, -0.03, -0.06, 0.2, 0.6])    # late, early, future
        msg = Odometry(stamp, rng.random(), rng.random(), rng.random())
        share_odometry([shared], source, msg, now)
        alone.take_odometry(source, msg, now, checked=True)
        assert shared.pose_of(source) == alone.pose_of(source)
        shared.take_odometry('robot_1', Odometry(now, 0.0, 0.0, 0.0), now)
        alone.take_odometry('robot_1', Odometry(now, 0.0, 0.0, 0.0), now)
        heard = [n for n in ('robot_2', 'robot_3') if alone.pose_of(n) is not None]
        assert shared.neighbour_reach(heard) == alone.neighbour_reach(heard)
    assert shared.rejected == alone.rejected
    assert {'duplicate odometry from robot_2', 'odometry out of order from robot_3',
            'odometry stamped in the future from robot_2'} <= set(shared.rejected)


def test_robots_on_osqp_are_stepped_by_their_own_controller():
    overrides = {'qp.solver': 'osqp', 'control.trigger': 'timer'}
    per_robot, _ = run(CONFIG / 'case_study.yaml', False, 2.0, **overrides)
    fleet, (node,) = run(CONFIG / 'case_study.yaml', True, 2.0, **overrides)
    assert_same(per_robot, fleet)
    assert node.batches == 0 and node.alone > 0


def _fleet(**overrides):
    cfg = load_fleet_config(CONFIG / 'case_study.yaml')
    return FleetControllerLogic(ControllerLogic({**p, 'qp.solver': 'exact', **overrides})
                                for p in cfg.controllers.values())


def test_the_odometry_trigger_steps_the_fleet_once_the_instant_is_complete():
    fleet = _fleet()
    poses = load_fleet_config(CONFIG / 'case_study.yaml').simulator['initial_poses']
    handlers = fleet.subscriptions()
    robots = list(fleet.members)
    (period, timer), = fleet.timers()

    def odometry(k, robot, t):
        return handlers[odom_topic(robot)](Odometry(t, *poses[3 * k:3 * k + 3]), t)
    for k, robot in enumerate(robots):
        odometry(k, robot, 0.0)
    batches = fleet.batches
    for k, robot in enumerate(robots[:-1]):
        assert odometry(k, robot, period) == []
    out = odometry(len(robots) - 1, robots[-1], period)
    topics = [topic for topic, _ in out]
    assert topics == [cmd_vel_topic(r) for r in robots] + [status_topic(r) for r in robots]
    assert fleet.batches == batches + 1
    # the next instant without robot_6: the others wait for it, then the timer steps them
    for k, robot in enumerate(robots[:-1]):
        assert odometry(k, robot, 2 * period) == []
    assert timer(2.4 * period) == []
    late = timer(2.6 * period)
    assert {route(t).robot for t, _ in late} == set(robots[:-1])
    # robot_6's pose is a period older than theirs: its reach grows, each steps alone
    assert fleet.batches == batches + 1 and fleet.alone == len(robots) - 1


def test_a_parameter_change_of_one_robot_gives_it_a_batch_of_its_own():
    fleet = _fleet(**{'control.trigger': 'timer'})
    poses = load_fleet_config(CONFIG / 'case_study.yaml').simulator['initial_poses']
    handlers = fleet.subscriptions()
    for k, robot in enumerate(fleet.members):
        handlers[odom_topic(robot)](Odometry(0.1, *poses[3 * k:3 * k + 3]), 0.1)
    (_, timer), = fleet.timers()
    timer(0.1)
    assert fleet.batches == 1
    assert fleet.members['robot_2'].set_parameters({'fcbf.gamma': 2.0}).successful
    fleet.refresh('robot_2')
    timer(0.2)
    assert fleet.batches == 3 and fleet.alone == 0


def test_the_launch_plan_puts_every_controller_in_one_process_with_the_same_values():
    blocks = load_parameter_file(CONFIG / 'case_study.yaml')
    per_robot = fleet_nodes(blocks, 'case_study.yaml', 3)
    fleet = fleet_nodes(blocks, 'case_study.yaml', 3, controllers='fleet')
    assert [n.executable for n in fleet] == ['unicycle_sim', 'fleet_controller', 'supervisor']
    names = ['robot_1', 'robot_2', 'robot_3']
    assert fleet[1].fqn == '/fleet_controller'
    assert fleet[1].values == {'robots': names, 'use_sim_time': True}
    assert [n.values for n in per_robot[1:-1]] == \
        [controller_values(name, names, True) for name in names]
    with pytest.raises(ParameterError, match='controllers'):
        fleet_nodes(blocks, 'case_study.yaml', controllers='central')


def test_the_robots_nodes_take_the_command_line_without_the_process_node_name():
    require_rclpy()
    from wpfcbf_ros.ros.fleet_controller_node import robot_arguments  # noqa: PLC0415
    argv = ['fleet_controller', '--ros-args', '-r', '__node:=fleet_controller', '-r',
            '__ns:=/', '--params-file', 'a.yaml', '-r', '/robot_1/odom:=/mocap/1', '-p',
            'qp.solver:=exact', '--', 'other']
    assert robot_arguments(argv) == ['--ros-args', '--params-file', 'a.yaml', '-r',
                                     '/robot_1/odom:=/mocap/1', '-p', 'qp.solver:=exact']


def _loads_scipy_spatial(code: str) -> bool:
    out = subprocess.run([sys.executable, '-c', f'import sys\n{code}\n'
                          'print("SPATIAL", "scipy.spatial" in sys.modules)'],
                         capture_output=True, text=True, check=True).stdout
    assert 'SPATIAL' in out, out[-500:]
    return 'SPATIAL True' in out


def test_the_node_logics_start_without_scipy_spatial():
    """A node's start-up loads no k-d tree: only the fleet step does, built for a fleet."""
    assert not _loads_scipy_spatial('import wpfcbf_ros.nodes\nimport wpfcbf_ros.fleet.batch\n'
                                    'from wpfcbf_ros.nodes import ControllerLogic\n'
                                    'ControllerLogic({"robot_name": "a"})')


def test_a_fleet_controller_is_ready_to_step_once_built():
    """Its batch (and the k-d tree it loads) is built with it, not in its first step."""
    assert _loads_scipy_spatial(
        'from wpfcbf_ros.nodes import ControllerLogic\n'
        'from wpfcbf_ros.nodes.fleet_controller import FleetControllerLogic\n'
        'FleetControllerLogic([ControllerLogic({"robot_name": "a", "qp.solver": "exact"})])')
