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

"""The safety filter (``mode: filter``) and the enable switch, without ROS."""

import math

import numpy as np
import pytest

from wpfcbf_ros.control.controller import FcbfController
from wpfcbf_ros.control.exact_qp import ExactQp
from wpfcbf_ros.control.rows import RowKind
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.fleet.batch import FleetController
from wpfcbf_ros.nodes.bus import InProcessBus
from wpfcbf_ros.nodes.controller import ControllerLogic, DISABLED
from wpfcbf_ros.nodes.diagnostics import OK, WARN
from wpfcbf_ros.nodes.fleet_controller import FleetControllerLogic
from wpfcbf_ros.nodes.goal_planner import GoalPlannerLogic
from wpfcbf_ros.nodes.messages import (ControllerStatus, Odometry, SetBoolRequest, Velocity)
from wpfcbf_ros.nodes.simulator import SimulatorLogic
from wpfcbf_ros.nodes.status_codec import status_from_pairs, status_to_pairs
from wpfcbf_ros.nodes.topics import (cmd_vel_nominal_topic, cmd_vel_topic, odom_topic,
                                     status_topic)

FILTER = {'mode': 'filter'}
#: Two robots on the x axis, facing each other, 1 m apart.
HEAD_ON = {'a': (-0.5, 0.0, 0.0), 'b': (0.5, 0.0, math.pi)}


def _virtual_points(poses, l=0.05):  # noqa: E741
    poses = np.asarray(poses, dtype=float)
    return poses[:, :2] + l * np.stack((np.cos(poses[:, 2]), np.sin(poses[:, 2])), axis=-1)


class _Recorder:
    """Take every message on some topics, with the time it was published."""

    def __init__(self, bus, topics):
        self.messages = {topic: [] for topic in topics}
        for topic in topics:
            bus.subscribe(topic, self._take(topic))

    def _take(self, topic):
        def callback(msg, now):
            self.messages[topic].append((now, msg))
            return []
        return callback


def _fleet_bus(poses, nominal, controller=None, extra=None, period=0.1):
    """
    Return a bus with a simulator, a controller per robot in mode filter and a nominal source.

    The source publishes at 1 / ``period``.

    ``nominal(robot, now)`` is each robot's nominal command (None: nothing sent).
    """
    names = list(poses)
    bus = InProcessBus()
    sim = SimulatorLogic({'robots': names, 'initial_poses': [c for n in names for c in poses[n]]})
    bus.add(sim)
    logics = {}
    for name in names:
        params = {'robot_name': name, 'neighbours': [n for n in names if n != name], **FILTER,
                  **(extra or {})}
        logics[name] = (controller or ControllerLogic)(params)
    for logic in logics.values():
        bus.add(logic)

    def source(now):
        out = []
        for name in names:
            cmd = nominal(name, now)
            if cmd is not None:
                out.append((cmd_vel_nominal_topic(name), Velocity(now, *cmd)))
        return out
    bus.add_timer(period, source)
    return bus, sim, logics


def test_two_robots_driven_head_on_never_come_closer_than_the_safety_distance():
    bus, sim, logics = _fleet_bus(HEAD_ON, lambda robot, now: (0.15, 0.0))
    rec = _Recorder(bus, [status_topic(n) for n in HEAD_ON])
    closest = math.inf
    for k in range(1, 301):                       # 10 s: the nominal alone would collide at 3 s
        bus.run_until(k * sim.fleet.view.dt)
        r = _virtual_points(sim.fleet.poses)
        closest = min(closest, float(np.hypot(*(r[0] - r[1]))))
    distance = logics['a'].view.safety.distance
    assert distance - 1e-3 <= closest < distance + 0.05      # it came close, and stopped there
    assert sim.min_pair_distance > sim.fleet.view.collision.distance
    last = rec.messages[status_topic('a')][-1][1]
    assert last.mode == 'filter' and last.qp_status == 'optimal'
    assert dict(last.active_rows)['safety'] == 1                 # held back by the neighbour
    assert last.nominal_v == 0.15 and last.correction > 0.1
    assert math.isclose(last.correction, math.hypot(last.correction_v, last.correction_omega))


def test_a_robot_with_no_active_row_passes_its_nominal_through():
    logic = ControllerLogic({'robot_name': 'a', **FILTER})
    logic.nominal_callback(Velocity(0.0, 0.1, 0.5), 0.0)
    out = logic.odom_callback(Odometry(0.01, 0.0, 0.0, 0.3), 0.01)
    (_, cmd), (_, status) = out
    assert (cmd.v, cmd.omega) == (0.1, 0.5)
    assert status.qp_status == 'optimal' and status.correction == 0.0
    assert status.active_rows == (('fcbf', 0), ('safety', 0), ('wall', 0), ('actuator', 0))
    # beyond the actuator limits, the nearest admissible command, on the limit
    logic.nominal_callback(Velocity(0.02, 1.0, 0.0), 0.02)
    (_, cmd), (_, status) = logic.odom_callback(Odometry(0.05, 0.0, 0.0, 0.3), 0.05)
    assert 0.19 < cmd.v < 0.2 and abs(cmd.omega) < 1e-12
    # both wheels at their limit
    assert status.active_rows == (('fcbf', 0), ('safety', 0), ('wall', 0), ('actuator', 2))
    assert math.isclose(status.correction, 1.0 - cmd.v)


def test_the_filter_is_the_nearest_command_in_the_qp_metric():
    c = FcbfController({**FILTER})
    pose, neighbours = (0.0, 0.0, 0.0), [(0.3, 0.02, math.pi)]
    nominal = np.array([0.18, -0.4])
    res = c.filter(pose, nominal, neighbours)
    u = np.array([res.v, res.omega])
    # any other command that holds the same rows is no nearer to the nominal
    a, lower, upper = c.qp_rows(pose, neighbours)
    a, lower, upper = a[1:], lower[1:], upper[1:]               # the FCBF row is not kept
    rng = np.random.default_rng(3)
    trials = rng.uniform((-0.2, -3.6), (0.2, 3.6), size=(20000, 2))
    ok = ((trials @ a.T >= lower - 1e-12) & (trials @ a.T <= upper + 1e-12)).all(axis=1)
    assert ok.sum() > 100
    assert np.linalg.norm(trials[ok] - nominal, axis=1).min() >= np.linalg.norm(u - nominal) - 1e-9
    assert ((a @ u >= lower - 1e-9) & (a @ u <= upper + 1e-9)).all()


def test_osqp_and_exact_filter_agree():
    pytest.importorskip('osqp')
    pose, neighbours = (0.0, 0.0, 0.0), [(0.3, 0.02, math.pi), (0.1, 0.3, -1.0)]
    for nominal in ([0.18, -0.4], [0.0, 2.0], [-0.1, 0.3], [0.05, 0.0]):
        exact = FcbfController({**FILTER}).filter(pose, nominal, neighbours)
        osqp = FcbfController({**FILTER, 'qp.solver': 'osqp'}).filter(pose, nominal, neighbours)
        assert exact.status == osqp.status
        assert math.isclose(exact.v, osqp.v, abs_tol=1e-6)
        assert math.isclose(exact.omega, osqp.omega, abs_tol=1e-6)


def test_keep_fcbf_keeps_the_fcbf_row():
    pose = (0.0, -0.3, -math.pi / 2)              # heading away from G's boundary... or not
    nominal = (-0.15, 0.0)
    free = FcbfController({**FILTER}).filter(pose, nominal)
    kept = FcbfController({**FILTER, 'filter.keep_fcbf': True}).filter(pose, nominal)
    assert (free.v, free.omega) == nominal
    assert dict(kept.active)['fcbf'] == 1 and (kept.v, kept.omega) != nominal


def test_an_infeasible_nominal_gets_the_ladders_honest_status():
    # a robot pressed into the corner of the arena by two neighbours closer than the safety
    # distance: no command holds every safety row
    params = {**FILTER}
    c = FcbfController(params)
    corner = (1.45, 0.85, 0.0)
    neighbours = [(1.30, 0.85, 0.0), (1.45, 0.70, math.pi / 2)]
    res = c.filter(corner, (0.2, 0.0), neighbours)
    assert res.status == 'safety_relaxed' and res.safety_slack > 0.0
    assert dict(res.active)['wall'] >= 1
    # walls the actuators cannot keep: the ladder stops, and the command is zero, not nominal
    outside = FcbfController({**FILTER, 'arena.gamma': 1e6}).filter((1.7, 0.0, 0.0), (0.1, 0.0))
    assert outside.status == 'stopped' and (outside.v, outside.omega) == (0.0, 0.0)
    assert 'no feasible QP rung' in outside.reason


def test_no_nominal_or_a_stale_one_gives_a_zero_command():
    logic = ControllerLogic({'robot_name': 'a', **FILTER, 'control.trigger': 'timer'})
    logic.odom_callback(Odometry(0.0, 0.0, 0.0, 0.0), 0.0)
    (_, cmd), (_, status) = logic.timer_callback(0.03)
    assert (cmd.v, cmd.omega) == (0.0, 0.0) and status.qp_status == 'stopped'
    assert status.reason == 'no nominal command yet on cmd_vel_nominal'
    assert status.nominal_age == math.inf
    record, = logic.diagnostics(0.03)              # waiting for a planner: a warning only
    assert (record.level, record.message) == (WARN, 'no nominal command yet on cmd_vel_nominal')
    logic.nominal_callback(Velocity(0.04, 0.1, 0.0), 0.04)
    logic.odom_callback(Odometry(0.05, 0.0, 0.0, 0.0), 0.05)
    (_, cmd), _ = logic.timer_callback(0.06)
    assert cmd.v == 0.1
    logic.odom_callback(Odometry(0.6, 0.0, 0.0, 0.0), 0.6)
    (_, cmd), (_, status) = logic.timer_callback(0.6)               # 0.56 s old
    assert (cmd.v, cmd.omega) == (0.0, 0.0)
    assert status.reason.startswith('nominal command stale (0.560 s')
    assert status.nominal_v == 0.0 and status.correction == 0.0
    logic.nominal_callback(Velocity(0.0, math.nan, 0.0), 0.61)
    assert logic.rejected['non-finite nominal command'] == 1


def test_enable_off_gives_zero_and_on_resumes():
    bus, sim, logics = _fleet_bus({'a': (-0.5, 0.0, 0.0)}, lambda robot, now: (0.1, 0.0))
    controller = logics['a']
    rec = _Recorder(bus, [cmd_vel_topic('a'), status_topic('a')])
    bus.run_until(1.0)
    assert rec.messages[cmd_vel_topic('a')][-1][1].v == 0.1
    response = bus.call('/a/controller/enable', SetBoolRequest(False))
    assert response.success and response.message == 'disabled'
    now, cmd = rec.messages[cmd_vel_topic('a')][-1]
    assert now == 1.0 and (cmd.v, cmd.omega) == (0.0, 0.0)             # at once
    bus.run_until(2.0)
    commands = [msg for t, msg in rec.messages[cmd_vel_topic('a')] if t > 1.0]
    assert commands and all((m.v, m.omega) == (0.0, 0.0) for m in commands)
    status = rec.messages[status_topic('a')][-1][1]
    assert not status.enabled and status.reason == DISABLED and status.qp_status == 'stopped'
    record, = controller.diagnostics(bus.time)    # disabled on purpose: not an error
    assert (record.level, record.message) == (OK, DISABLED)
    x = sim.fleet.poses[0, 0]
    assert bus.call('/a/controller/enable', SetBoolRequest(False)).message == 'already disabled'
    assert bus.call('/a/controller/enable', SetBoolRequest(True)).message == 'enabled'
    bus.run_until(3.0)
    assert rec.messages[cmd_vel_topic('a')][-1][1].v == 0.1
    assert rec.messages[status_topic('a')][-1][1].enabled
    assert sim.fleet.poses[0, 0] > x + 0.05
    with pytest.raises(ValueError, match='no service /b/controller/enable'):
        bus.call('/b/controller/enable', SetBoolRequest(True))


def test_enable_off_stops_an_fcbf_controller_too_and_restarts_its_stall_window():
    logic = ControllerLogic({'robot_name': 'a', 'control.trigger': 'timer'})
    logic.odom_callback(Odometry(0.0, 0.9, 0.2, 1.0), 0.0)
    (_, moving), _ = logic.timer_callback(0.03)
    assert moving.v != 0.0
    _, out = logic.enable_callback(SetBoolRequest(False), 0.04)
    assert [(m.v, m.omega) for t, m in out if t == cmd_vel_topic('a')] == [(0.0, 0.0)]
    logic.enable_callback(SetBoolRequest(True), 0.05)
    assert logic.controller._detector.best[0] == -math.inf
    assert logic.resumes == 1
    logic.odom_callback(Odometry(0.06, 0.9, 0.2, 1.0), 0.06)
    (_, cmd), _ = logic.timer_callback(0.06)
    assert (cmd.v, cmd.omega) == (moving.v, moving.omega)


def test_the_status_of_the_filter_round_trips():
    status = ControllerStatus(1.0, 'a', 'nominal', -0.2, 1.0, 'optimal', 0.0, 1e-4, 0.3,
                              mode='filter', enabled=False, nominal_v=0.1, nominal_omega=-0.2,
                              nominal_age=0.05, correction_v=-0.01, correction_omega=0.02,
                              correction=math.hypot(0.01, 0.02),
                              active_rows=(('fcbf', 0), ('safety', 2)))
    assert status_from_pairs(status_to_pairs(status), 1.0) == status
    fcbf = ControllerStatus(1.0, 'a', 'nominal', -0.2, 1.0, 'optimal', 0.0, 1e-4, 0.3)
    keys = [k for k, _ in status_to_pairs(fcbf)]
    assert 'correction' not in keys and keys[-2:] == ['mode', 'enabled']
    assert status_from_pairs(status_to_pairs(fcbf), 1.0) == fcbf
    with pytest.raises(ValueError, match='enabled true or false'):
        status_from_pairs([*status_to_pairs(fcbf)[:-1], ('enabled', 'yes')], 1.0)


def test_the_filter_parameters_are_checked():
    with pytest.raises(ParameterError, match='mode'):
        ControllerLogic({'robot_name': 'a', 'mode': 'teleop'})
    with pytest.raises(ParameterError, match='filter.nominal_timeout'):
        ControllerLogic({'robot_name': 'a', 'filter.nominal_timeout': 0.0})
    logic = ControllerLogic({'robot_name': 'a', **FILTER})
    assert not logic.set_parameters({'mode': 'fcbf'}).successful            # read-only
    assert logic.set_parameters({'filter.keep_fcbf': True}).successful


def test_fleet_controller_equals_one_controller_per_robot_in_filter_mode():
    poses = {'a': (-0.5, 0.0, 0.0), 'b': (0.5, 0.05, math.pi), 'c': (0.0, 0.6, -1.4)}

    def nominal(robot, now):
        turn = {'a': 0.3, 'b': -0.2, 'c': 0.0}[robot]
        return None if robot == 'c' and now < 0.5 else (0.15, turn * math.sin(now))

    def run(fleet):
        bus, sim, logics = _fleet_bus(poses, nominal, extra={'control.trigger': 'timer'})
        node = None
        if fleet:
            bus = InProcessBus()
            bus.add(sim)
            node = FleetControllerLogic(logics.values())
            bus.add(node)
            bus.add_timer(0.1, lambda now: [(cmd_vel_nominal_topic(n), Velocity(now, *cmd))
                                            for n in poses
                                            for cmd in [nominal(n, now)] if cmd is not None])
        rec = _Recorder(bus, [cmd_vel_topic(n) for n in poses] + [status_topic('c')])
        bus.run_until(4.0)
        return rec, sim, node
    alone, sim_alone, _ = run(False)
    together, sim_together, node = run(True)
    assert node.batches > 100 and node.alone >= 10       # c alone until its first nominal
    for n in poses:
        a = [(t, m.v, m.omega) for t, m in alone.messages[cmd_vel_topic(n)]]
        b = [(t, m.v, m.omega) for t, m in together.messages[cmd_vel_topic(n)]]
        assert len(a) == len(b) > 100
        np.testing.assert_allclose(np.array(a), np.array(b), atol=1e-9)
    np.testing.assert_allclose(sim_alone.fleet.poses, sim_together.fleet.poses, atol=1e-9)
    reasons = {m.reason for _, m in together.messages[status_topic('c')]}
    assert 'no nominal command yet on cmd_vel_nominal' in reasons


def test_the_fleet_controller_serves_every_robots_enable():
    members = [ControllerLogic({'robot_name': n, 'neighbours': ['b' if n == 'a' else 'a'],
                                **FILTER}) for n in 'ab']
    fleet = FleetControllerLogic(members)
    assert set(fleet.services()) == {'/a/controller/enable', '/b/controller/enable'}
    assert cmd_vel_nominal_topic('b') in fleet.subscriptions()
    assert odom_topic('a') in fleet.subscriptions()


def test_lifted_and_shifted_rows_keep_their_layout():
    c = FcbfController({})
    qp = ExactQp()
    rows = c._rows(np.array((0.5, 0.1)), -0.3, np.zeros(2), 0.0, np.array([[-0.3, 0.0]]),
                   np.array([0.09]))
    lifted = rows.lifted(RowKind.FCBF)
    assert lifted.ends == rows.ends and (lifted.g[0] == 0.0).all() and lifted.h[0] < 0.0
    assert (lifted.g[1:] == rows.g[1:]).all() and (lifted.h[1:] == rows.h[1:]).all()
    np.testing.assert_array_equal(qp.solve(lifted).u, qp.solve(lifted, np.zeros(2)).u)
    reference = np.array([0.1, -0.5])
    shifted = rows.shifted(reference)
    assert shifted.ends == rows.ends
    np.testing.assert_allclose(shifted.h, rows.h - rows.g @ reference)
    u = qp.solve(rows, reference).u
    np.testing.assert_allclose(u, qp.solve(shifted).u + reference, atol=1e-15)


def test_the_goal_planner_drives_two_robots_across_each_others_path_through_the_filter():
    # the straight paths cross at the origin, where both would arrive together
    poses = {'a': (-0.7, 0.0, 0.0), 'b': (0.0, -0.7, math.pi / 2)}
    goals = {'a': (0.7, 0.0), 'b': (0.0, 0.7)}
    bus, sim, logics = _fleet_bus(poses, lambda robot, now: None)
    planners = {n: GoalPlannerLogic({'robot_name': n, 'goal': list(goals[n])}) for n in poses}
    for planner in planners.values():
        bus.add(planner)
    closest = math.inf
    for k in range(1, 1201):                                         # 40 s
        bus.run_until(k * sim.fleet.view.dt)
        r = _virtual_points(sim.fleet.poses)
        closest = min(closest, float(np.hypot(*(r[0] - r[1]))))
    assert closest >= logics['a'].view.safety.distance - 1e-3
    assert not sim.last_report.collisions
    for i, n in enumerate(poses):
        assert math.dist(sim.fleet.poses[i, :2], goals[n]) < 0.1, n


def test_the_goal_planner_turns_then_drives_and_stops_at_its_goal():
    planner = GoalPlannerLogic({'robot_name': 'a', 'goal': [1.0, 0.0]})
    assert planner.timer_callback(0.1) == []                       # no odometry yet
    planner.odom_callback(Odometry(0.1, 0.0, 0.0, math.pi / 2), 0.1)
    ((topic, cmd),) = planner.timer_callback(0.2)
    assert topic == cmd_vel_nominal_topic('a') and abs(cmd.v) < 1e-12 and cmd.omega == -2.0
    planner.odom_callback(Odometry(0.2, 0.0, 0.0, 0.0), 0.2)
    assert planner.timer_callback(0.3)[0][1].v == 0.15             # clipped
    planner.odom_callback(Odometry(0.3, 0.99, 0.0, 0.0), 0.3)
    cmd = planner.timer_callback(0.4)[0][1]
    assert (cmd.v, cmd.omega) == (0.0, 0.0)
    assert planner.set_parameters({'goal': [0.0, 0.0]}).successful
    assert planner.timer_callback(0.5)[0][1].omega != 0.0
    assert not planner.set_parameters({'robot_name': 'b'}).successful
    planner.odom_callback(Odometry(0.6, math.nan, 0.0, 0.0), 0.6)
    assert planner.rejected['non-finite odometry'] == 1
    with pytest.raises(ParameterError, match='robot_name'):
        GoalPlannerLogic({})


@pytest.mark.parametrize('keep', [False, True])
def test_the_batched_filter_is_each_robots_filter(keep):
    params = {**FILTER, 'filter.keep_fcbf': keep}
    fleet = FleetController(params)
    rng = np.random.default_rng(11 + keep)
    statuses = set()
    for _ in range(40):
        poses = np.column_stack((rng.uniform(-1.5, 1.5, 8), rng.uniform(-0.95, 0.95, 8),
                                 rng.uniform(-math.pi, math.pi, 8)))
        nominal = np.column_stack((rng.uniform(-0.3, 0.3, 8), rng.uniform(-4.0, 4.0, 8)))
        batch = fleet.compute(poses, nominal=nominal)
        for i in range(len(poses)):
            alone = FcbfController(params).filter(poses[i], nominal[i],
                                                  np.delete(poses, i, axis=0))
            statuses.add(alone.status)
            assert batch.status_names()[i] == alone.status
            np.testing.assert_allclose((batch.v[i], batch.omega[i]), (alone.v, alone.omega),
                                       atol=1e-9)
            assert tuple(batch.active[i]) == tuple(n for _, n in alone.active) or \
                alone.status == 'stopped'
    assert 'optimal' in statuses and len(statuses) > 1
    with pytest.raises(ValueError, match='nominal'):
        fleet.compute(poses)
