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
Fuzzed inputs on every node's handlers and on the status codec (hypothesis).

Whatever arrives (NaN, inf, huge numbers, zero or non-unit quaternions, stamps out of order,
duplicated or from the future, empty and oversized strings, statuses with wrong keys, parameter
changes of the wrong types), no exception escapes a handler, every command is finite and within
the actuator limits, and an invalid input is counted, not used.
"""

import math

from hypothesis import given, HealthCheck, settings, strategies as st
import pytest

from wpfcbf_ros.nodes import ControllerLogic, SimulatorLogic, SupervisorLogic
from wpfcbf_ros.nodes.messages import ControllerStatus, Odometry, ParameterChange, Velocity
from wpfcbf_ros.nodes.status_codec import (events_from_pairs, fleet_status_from_pairs,
                                           status_from_pairs, status_to_pairs)
from wpfcbf_ros.nodes.topics import cmd_vel_topic, odom_topic, status_topic
from wpfcbf_ros.params.schema import CONTROLLER

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: Floats of every kind: NaN, inf, huge, tiny, ordinary.
ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)
#: Plausible numbers, so that fuzzed sequences also reach the solver.
NEAR = st.floats(-2.0, 2.0)
TEXT = st.one_of(st.text(max_size=20), st.just('é' * 5000),
                 st.sampled_from(['', 'r', 'n', 'nominal', 'stage1', 'converged', 'optimal',
                                  'stopped', 'detour', '1e999', 'nan', '-0']))


def odometry(numbers=ANY_FLOAT):
    return st.builds(Odometry, st.one_of(numbers, NEAR), st.one_of(numbers, NEAR),
                     st.one_of(numbers, NEAR), st.one_of(numbers, NEAR), numbers, numbers,
                     st.one_of(numbers, st.just(1.0), st.just(0.0)))


PARAM_VALUES = st.one_of(st.none(), st.booleans(), st.integers(), ANY_FLOAT, TEXT,
                         st.lists(ANY_FLOAT, max_size=6), st.lists(TEXT, max_size=3),
                         st.binary(max_size=8))
PARAM_NAMES = st.one_of(st.sampled_from(sorted(CONTROLLER)), TEXT)
CHANGE = st.builds(ParameterChange, ANY_FLOAT,
                   st.lists(st.tuples(PARAM_NAMES, PARAM_VALUES), max_size=4).map(tuple),
                   st.sampled_from(['/r/controller', '', '/x/controller']))
#: One controller event: own or neighbour odometry, a parameter change, or a timer tick.
CONTROLLER_EVENT = st.one_of(
    st.tuples(st.just('own'), odometry()), st.tuples(st.just('n'), odometry()),
    st.tuples(st.just('parameters'), CHANGE), st.tuples(st.just('timer'), st.none()))


def assert_command_within_limits(command, params):
    assert math.isfinite(command.v) and math.isfinite(command.omega)
    vmax = params['actuator.max_linear_speed']
    if params['actuator.model'] == 'wheel':
        assert abs(command.v) + 0.5 * params['actuator.base_length'] * abs(command.omega) <= \
            vmax * (1 + 1e-9)
    else:
        assert abs(command.v) <= vmax * (1 + 1e-9)
        assert abs(command.omega) <= params['actuator.max_angular_speed'] * (1 + 1e-9)


def valid(odom, now, timeout=0.5):
    norm = odom.quaternion_norm
    return all(math.isfinite(v) for v in (odom.stamp, odom.x, odom.y, odom.phi, norm)) and \
        norm != 0.0 and abs(norm * norm - 1.0) <= 1e-2 and odom.stamp <= now + timeout


def assert_outputs_valid(out, ctl):
    """Every command within the actuator limits; every status finite, counting what it refused."""
    if cmd_vel_topic('r') in out:
        assert_command_within_limits(out[cmd_vel_topic('r')], ctl.params)
    if status_topic('r') in out:
        status = out[status_topic('r')]
        assert status.rejected_inputs == sum(ctl.rejected.values())
        assert all(math.isfinite(getattr(status, k)) for k in ('upsilon', 'lie_norm', 'slack',
                                                               'phi_term'))


@FUZZ
@given(events=st.lists(st.tuples(CONTROLLER_EVENT, st.floats(0.0, 5.0)), max_size=25),
       solver=st.sampled_from(['exact', 'osqp']), trigger=st.sampled_from(['timer', 'odometry']))
def test_controller_handlers_survive_anything_and_command_within_limits(events, solver, trigger):
    ctl = ControllerLogic({'robot_name': 'r', 'neighbours': ['n'], 'qp.solver': solver,
                           'control.trigger': trigger})
    initial = ctl.params
    handlers = ctl.subscriptions()
    now = 0.0
    for (kind, msg), step in events:
        now += step
        before = sum(ctl.rejected.values())
        if kind == 'timer':
            out = dict(ctl.timer_callback(now))
            assert trigger == 'odometry' or cmd_vel_topic('r') in out
            assert_outputs_valid(out, ctl)
        elif kind == 'parameters':
            assert ctl.parameter_callback(msg, now) == []
        else:
            out = dict(handlers[odom_topic('r' if kind == 'own' else 'n')](msg, now))
            assert not out or (trigger == 'odometry' and kind == 'own')
            assert_outputs_valid(out, ctl)
            if not valid(msg, now):
                assert sum(ctl.rejected.values()) == before + 1
    # Nothing that arrived weakened safety, and the parameters are still a valid set.
    params = ctl.params
    assert params['safety.distance'] >= initial['safety.distance']
    assert params['arena.enabled'] and params['nid.l'] == initial['nid.l']
    assert params['actuator.max_linear_speed'] <= initial['actuator.max_linear_speed']
    assert ControllerLogic(params).params == params


@pytest.mark.parametrize('pose', [(0.0, 1.9e76, 0.0), (1e300, -1e300, 1.0)])
def test_a_pose_too_far_out_stops_instead_of_raising(pose):
    """Found by the fuzzing above: Omega^p overflowed and the exception left the timer."""
    ctl = ControllerLogic({'robot_name': 'r', 'control.trigger': 'timer'})
    ctl.odom_callback(Odometry(0.0, *pose), 0.0)
    out = dict(ctl.timer_callback(0.0))
    assert out[status_topic('r')].qp_status == 'stopped'
    assert 'too far out' in out[status_topic('r')].reason
    assert (out[cmd_vel_topic('r')].v, out[cmd_vel_topic('r')].omega) == (0.0, 0.0)


@FUZZ
@given(stamps=st.lists(st.floats(0.0, 3.0), min_size=2, max_size=10))
def test_odometry_out_of_order_or_duplicated_is_counted_not_used(stamps):
    ctl = ControllerLogic({'robot_name': 'r'})
    now, last = 10.0, -math.inf
    for k, stamp in enumerate(stamps):
        ctl.odom_callback(Odometry(stamp, 0.1 * k, 0.5, 0.0), now)
        if stamp > last:
            last = stamp
            assert ctl._poses['r'] == (0.1 * k, 0.5, 0.0)
    accepted = {s for i, s in enumerate(stamps) if s > max(stamps[:i], default=-1.0)}
    late = len(stamps) - len(accepted)
    assert sum(ctl.rejected.values()) == late


def test_each_kind_of_invalid_odometry_has_its_reason():
    ctl = ControllerLogic({'robot_name': 'r', 'neighbours': ['n'], 'control.trigger': 'timer'})
    logged = []
    ctl.log = logged.append
    neighbour = ctl.subscriptions()[odom_topic('n')]
    for msg in (Odometry(1.0, math.nan, 0.0, 0.0), Odometry(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
                Odometry(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0), Odometry(9.0, 0.5, 0.5, 0.0),
                Odometry(1.0, 0.5, 0.5, 0.0), Odometry(1.0, 0.5, 0.5, 0.0),
                Odometry(0.5, 0.5, 0.5, 0.0)):
        neighbour(msg, 2.0)
    assert dict(ctl.rejected) == {
        'non-finite odometry from n': 1, 'zero quaternion from n': 1,
        'non-unit quaternion from n': 1, 'odometry stamped in the future from n': 1,
        'duplicate odometry from n': 1, 'odometry out of order from n': 1}
    assert ctl._poses['n'] == (0.5, 0.5, 0.0) and len(logged) == 6
    ctl.odom_callback(Odometry(1.9, 0.6, 0.5, 0.0), 2.0)
    status = dict(ctl.timer_callback(2.0))[status_topic('r')]
    assert status.rejected_inputs == 6 and status.qp_status != 'stopped'
    # A clock that went back (a new simulation) restarts the order.
    neighbour(Odometry(0.1, 0.4, 0.5, 0.0), 0.2)
    assert ctl._poses['n'] == (0.4, 0.5, 0.0)


@FUZZ
@given(commands=st.lists(st.tuples(st.integers(0, 1), ANY_FLOAT, ANY_FLOAT), max_size=10),
       model=st.sampled_from(['wheel', 'box']))
def test_simulator_handlers_survive_anything_and_apply_commands_within_limits(commands, model):
    sim = SimulatorLogic({'robots': ['a', 'b'], 'initial_poses': [0.5, 0.0, 0.0, -0.5, 0.0, 1.0],
                          'actuator.model': model})
    handlers = sim.subscriptions()
    bad = 0
    for index, v, omega in commands:
        bad += not (math.isfinite(v) and math.isfinite(omega))
        assert handlers[cmd_vel_topic('ab'[index])](Velocity(0.0, v, omega), 0.0) == []
        out = sim.timer_callback(0.0)
        assert all(math.isfinite(m.x) and math.isfinite(m.y) and math.isfinite(m.phi)
                   for t, m in out if t.endswith('/odom'))
        for v_applied, w_applied in sim.fleet.applied:
            assert_command_within_limits(Velocity(0.0, v_applied, w_applied), sim.params)
    assert sum(sim.rejected.values()) == bad


STATUS = st.builds(ControllerStatus, ANY_FLOAT, st.one_of(st.sampled_from(['a', 'b']), TEXT),
                   st.one_of(st.sampled_from(['nominal', 'stage1', 'stage2', 'converged']),
                             TEXT),
                   st.one_of(ANY_FLOAT, NEAR), st.one_of(ANY_FLOAT, st.floats(0.0, 0.01)),
                   st.one_of(st.sampled_from(['optimal', 'stopped']), TEXT), ANY_FLOAT,
                   ANY_FLOAT, ANY_FLOAT, TEXT, st.one_of(st.just('none'), TEXT))


@settings(FUZZ, max_examples=60)
@given(statuses=st.lists(STATUS, max_size=15))
def test_supervisor_handlers_survive_anything_and_switch_to_real_stages(statuses):
    sup = SupervisorLogic({'robots': ['a', 'b'], 'mu_safe': 1e-3})   # no eq. 14 sampling
    for k, status in enumerate(statuses):
        for _, change in sup.status_callback(status, 0.1 * k):
            values = dict(change.values)
            assert values['stage'] in CONTROLLER['stage'].choices
            assert all(math.isfinite(values[w]) for w in ('barrier.mu1', 'barrier.mu2'))
        assert sup.timer_callback(0.1 * k)
    usable = [s for s in statuses if not sup.invalid_status(s)]
    assert sum(sup.rejected.values()) == len(statuses) - len(usable)


KEYS = st.sampled_from(['robot', 'stage', 'qp_status', 'upsilon', 'lie_norm', 'slack',
                        'solve_time', 'phi_term', 'reason', 'deadlock', 'rejected_inputs',
                        'collisions', 'wall_violations', 'timed_out', 'min_pair_distance',
                        'all_converged', 'stalled', ''])
PAIRS = st.lists(st.tuples(st.one_of(KEYS, TEXT), TEXT), max_size=30)


@FUZZ
@given(pairs=PAIRS, stamp=ANY_FLOAT)
def test_status_codecs_read_or_raise_value_error_only(pairs, stamp):
    for read in (status_from_pairs, events_from_pairs, fleet_status_from_pairs):
        for given_pairs in (pairs, pairs * 20):          # and an oversized array
            try:
                read(given_pairs, stamp)
            except ValueError:
                pass


@FUZZ
@given(status=STATUS)
def test_a_status_round_trips_whatever_it_holds(status):
    back = status_from_pairs(status_to_pairs(status), status.stamp)
    for name in ('robot', 'stage', 'qp_status', 'reason', 'deadlock', 'rejected_inputs'):
        assert getattr(back, name) == getattr(status, name)
    for name in ('upsilon', 'lie_norm', 'slack', 'solve_time', 'phi_term'):
        a, b = getattr(back, name), getattr(status, name)
        assert a == b or (math.isnan(a) and math.isnan(b))


def test_a_status_with_wrong_keys_or_numbers_is_a_value_error():
    good = dict(status_to_pairs(ControllerStatus(0.0, 'r', 'nominal', 0.0, 0.0, 'optimal', 0.0,
                                                 0.0, 0.0)))
    with pytest.raises(ValueError, match="without key 'upsilon'"):
        status_from_pairs([('robot', 'r')], 0.0)
    for key, value in (('upsilon', 'x'), ('rejected_inputs', '1.5')):
        with pytest.raises(ValueError):
            status_from_pairs(list({**good, key: value}.items()), 0.0)
