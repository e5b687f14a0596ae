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

"""pose_source: fleet_poses: every robot's pose from /fleet/poses, taken as odometry is."""

from dataclasses import replace

from hypothesis import given, settings, strategies as st
import pytest

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes import ControllerLogic
from wpfcbf_ros.nodes.fleet_controller import FleetControllerLogic
from wpfcbf_ros.nodes.messages import FleetPoses, Odometry
from wpfcbf_ros.nodes.simulator import SimulatorLogic
from wpfcbf_ros.nodes.topics import cmd_vel_topic, FLEET_POSES_TOPIC, odom_topic, status_topic

ORDER = ['a', 'r', 'b']
POSES = {'r': (0.5, 0.3, 0.0), 'a': (0.75, 0.35, 2.5), 'b': (0.2, 0.6, -1.0)}
TIMER = {'control.trigger': 'timer', 'robot_name': 'r', 'neighbours': ['a', 'b']}
FLEET = {**TIMER, 'pose_source': 'fleet_poses', 'fleet_order': ORDER}


def _step(ctl, now, fleet_poses, shift=0.0):
    """Give ``ctl`` every pose at ``now`` (moved by ``shift``), then step it."""
    poses = {name: (x + shift, y, phi) for name, (x, y, phi) in POSES.items()}
    subs = ctl.subscriptions()
    if fleet_poses:
        subs[FLEET_POSES_TOPIC](FleetPoses(now, tuple(Odometry(now, *poses[n])
                                                      for n in ORDER)), now)
    else:
        for name in ('a', 'b', 'r'):
            subs[odom_topic(name)](Odometry(now, *poses[name]), now)
    out = dict(ctl.timer_callback(now))
    return out[cmd_vel_topic('r')], out[status_topic('r')]


def test_the_controller_takes_one_topic_for_every_pose():
    subs = ControllerLogic(FLEET).subscriptions()
    assert FLEET_POSES_TOPIC in subs
    assert not {odom_topic(n) for n in ORDER} & set(subs)
    assert FLEET_POSES_TOPIC not in ControllerLogic(TIMER).subscriptions()


def test_under_the_odometry_trigger_the_poses_start_a_computation():
    ctl = ControllerLogic({**FLEET, 'control.trigger': 'odometry'})
    poses = FleetPoses(0.1, tuple(Odometry(0.1, *POSES[n]) for n in ORDER))
    out = dict(ctl.subscriptions()[FLEET_POSES_TOPIC](poses, 0.1))
    assert out[cmd_vel_topic('r')].stamp == 0.1 and out[status_topic('r')].qp_status != 'stopped'
    assert ctl.pose_of('r') == POSES['r'] and ctl.pose_of('b') == POSES['b']


def test_the_commands_are_those_of_the_neighbours_odometry():
    by_odometry, by_fleet = ControllerLogic(TIMER), ControllerLogic(FLEET)
    for k in range(6):
        cmd_a, status_a = _step(by_odometry, 0.1 * k, False, 0.01 * k)
        cmd_b, status_b = _step(by_fleet, 0.1 * k, True, 0.01 * k)
        assert cmd_a == cmd_b
        assert replace(status_a, solve_time=0.0) == replace(status_b, solve_time=0.0)
    assert status_b.qp_status != 'stopped'


@pytest.mark.parametrize('order, missing', [(['a', 'r'], 'b'), (['a', 'b'], 'r')])
def test_a_robot_missing_from_fleet_order_is_refused(order, missing):
    with pytest.raises(ParameterError, match=f'fleet_order.*missing {missing}'):
        ControllerLogic({**FLEET, 'fleet_order': order})


def test_poses_that_do_not_match_fleet_order_are_rejected_and_counted():
    ctl = ControllerLogic(FLEET)
    ctl.subscriptions()[FLEET_POSES_TOPIC](FleetPoses(0.1, (Odometry(0.1, 0.0, 0.0, 0.0),)), 0.1)
    assert ctl.pose_of('a') is None
    assert ctl.rejected == {'/fleet/poses with 1 poses for the 3 robots of fleet_order': 1}


def test_an_invalid_pose_is_rejected_as_invalid_odometry_is():
    ctl = ControllerLogic(FLEET)
    bad = Odometry(0.1, float('nan'), 0.0, 0.0)
    ctl.subscriptions()[FLEET_POSES_TOPIC](FleetPoses(0.1, (bad, Odometry(0.1, 0.5, 0.3, 0.0),
                                                            Odometry(0.1, 0.2, 0.6, 0.0))), 0.1)
    assert ctl.pose_of('a') is None and ctl.pose_of('b') == (0.2, 0.6, 0.0)
    assert sum(ctl.rejected.values()) == 1


def test_the_simulator_publishes_every_pose_first_in_the_order_of_robots():
    sim = SimulatorLogic({'robots': ['r1', 'r2'],
                          'initial_poses': [0.1, 0.2, 0.3, -0.4, 0.5, 1.0]})
    out = sim.timer_callback(0.0)
    topic, poses = out[0]
    assert topic == FLEET_POSES_TOPIC and FLEET_POSES_TOPIC in sim.publications()
    odometry = dict(out)
    assert poses.poses == (odometry[odom_topic('r1')], odometry[odom_topic('r2')])
    assert [p.stamp for p in poses.poses] == [poses.stamp] * 2


def test_a_fleet_controller_refuses_two_orders_of_the_poses():
    fleet = FleetControllerLogic([ControllerLogic(FLEET)])
    other = ControllerLogic({**FLEET, 'robot_name': 'a', 'neighbours': ['r', 'b'],
                             'fleet_order': ['r', 'a', 'b']})
    with pytest.raises(ParameterError, match='fleet_order: expected the same order'):
        fleet.add(other)


def _member(name, others):
    return ControllerLogic({**FLEET, 'robot_name': name, 'neighbours': others})


def test_a_fleet_controllers_members_take_the_poses_as_their_own_controllers_would():
    names = {'a': ['r', 'b'], 'r': ['a', 'b'], 'b': ['a', 'r']}
    fleet = FleetControllerLogic([_member(n, others) for n, others in names.items()])
    alone = {n: _member(n, others) for n, others in names.items()}
    nan = float('nan')

    def poses(*stamps, bad=None):
        return FleetPoses(stamps[0], tuple(
            Odometry(stamp, nan if n == bad else POSES[n][0], *POSES[n][1:])
            for n, stamp in zip(ORDER, stamps, strict=True)))
    for msg, now in [(poses(0.1, 0.1, 0.1), 0.1),
                     (poses(0.1, 0.2, 0.2), 0.2),          # a duplicate of a's
                     (poses(0.3, 0.25, 0.1), 0.3),         # b's out of order
                     (poses(0.4, 0.4, 0.4, bad='r'), 0.4),  # r's not finite
                     (poses(5.0, 0.5, 0.5), 0.5)]:         # a's in the future
        fleet.subscriptions()[FLEET_POSES_TOPIC](msg, now)
        for ctl in alone.values():
            ctl.subscriptions()[FLEET_POSES_TOPIC](msg, now)
        for n, ctl in alone.items():
            member = fleet.members[n]
            assert member.rejected == ctl.rejected
            assert all(member.pose_of(m) == ctl.pose_of(m) for m in ORDER)
    assert {reason for ctl in alone.values() for reason in ctl.rejected} == {
        'duplicate odometry from a', 'odometry out of order from b',
        'non-finite odometry from r', 'odometry stamped in the future from a'}


_stamps = st.sampled_from([0.0, 0.1, 0.2, 0.3, 1.0, float('nan')])


@settings(max_examples=200, deadline=None)
@given(steps=st.lists(st.tuples(_stamps, st.sampled_from([0.05, 0.1, 0.2, 0.3]),
                                st.booleans(), st.lists(_stamps, min_size=3, max_size=3)),
                      min_size=1, max_size=8))
def test_the_poses_are_taken_as_each_robots_odometry_would_be(steps):
    # a message whose poses share one stamp is taken at once; any other pose by pose
    fleet, alone = ControllerLogic(FLEET), ControllerLogic(TIMER)
    heard = []                              # the neighbours, in the order first taken
    for stamp, now, uniform, own_stamps in steps:
        stamps = [stamp] * 3 if uniform else own_stamps
        odometry = {n: Odometry(s, *POSES[n]) for n, s in zip(ORDER, stamps, strict=True)}
        fleet.subscriptions()[FLEET_POSES_TOPIC](
            FleetPoses(stamps[0], tuple(odometry[n] for n in ORDER)), now)
        for name in ('a', 'b', 'r'):        # the neighbours, then the own
            alone.subscriptions()[odom_topic(name)](odometry[name], now)
        assert fleet.rejected == alone.rejected
        assert all(fleet.pose_of(n) == alone.pose_of(n) for n in ORDER)
        heard += [n for n in ('a', 'b') if n not in heard and alone.pose_of(n) is not None]
        if alone.pose_of('r') is not None:
            step = fleet.begin_step(now)
            assert step == alone.begin_step(now)
            assert step.names == tuple(heard)
            assert step.neighbours == tuple(alone.pose_of(n) for n in heard)
