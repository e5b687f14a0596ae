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

"""The fleet: simulator rules, Algorithm 1, the bus, configuration files and the case study."""

import math
from pathlib import Path
import warnings

import numpy as np
import pytest

from case_study_claims import assert_case_study_claims
from wpfcbf_ros import ParameterError, WeightedPolarBarrier
from wpfcbf_ros.cli.main import main as wpfcbf
from wpfcbf_ros.core.analysis import mu_bounds
from wpfcbf_ros.fleet.algorithm1 import Algorithm1, resolve_mu_safe
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.metrics import fleet_metrics
from wpfcbf_ros.runs.run import perturbed, run_fleet
from wpfcbf_ros.fleet.simulator import UnicycleFleet
from wpfcbf_ros.nodes import ControllerLogic, InProcessBus, SupervisorLogic
from wpfcbf_ros.nodes.messages import (ControllerStatus, FleetEvents, FleetStatus, Odometry,
                                       ParameterChange)
from wpfcbf_ros.nodes.status_codec import (events_diagnostic, events_from_pairs,
                                           fleet_status_diagnostic, fleet_status_from_pairs,
                                           status_diagnostic, status_from_pairs)
from wpfcbf_ros.nodes.topics import cmd_vel_topic, odom_topic, parameter_topic, status_topic
from wpfcbf_ros.params.schema import SUPERVISOR
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import SupervisorParameters

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'case_study.yaml'


def fleet(poses, **params):
    names = [f'r{i}' for i in range(len(poses))]
    return UnicycleFleet({'robots': names, 'initial_poses': [v for p in poses for v in p],
                          **params})


# -- simulator --------------------------------------------------------------------------------
def test_forward_euler_and_heading_wrap():
    f = fleet([(0.0, 0.0, math.pi - 0.01)])
    f.set_command(0, 0.1, 1.0, 0.0)
    f.step()
    assert f.poses[0, 0] == pytest.approx(0.1 * math.cos(math.pi - 0.01) * 0.033)
    assert f.poses[0, 2] == pytest.approx(math.pi - 0.01 + 0.033 - 2 * math.pi)


def test_wheel_saturation_keeps_the_turn_ratio():
    f = fleet([(0.0, 0.0, 0.0)])
    f.set_command(0, 0.3, 3.0, 0.0)
    report = f.step()
    assert report.saturated == (0,)
    v, w = f.applied[0]
    assert abs(v) + 0.055 * abs(w) == pytest.approx(0.2)
    assert w / v == pytest.approx(10.0)


def test_a_command_beyond_the_float_range_stops_the_robot_without_a_warning():
    f = fleet([(0.0, 0.0, 0.0)])
    f.set_command(0, 1.79e308, 1.79e308, 0.0)           # |v| + |w| b / 2 overflows
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        f.step()
    assert tuple(f.applied[0]) == (0.0, 0.0) and np.isfinite(f.poses).all()


def test_command_timeout_stops_the_robot():
    f = fleet([(0.0, 0.0, 0.0)], cmd_timeout=0.1)
    f.set_command(0, 0.1, 0.0, 0.0)
    for _ in range(4):      # command ages 0, 0.033, 0.066, 0.099 s at the start of each step
        assert f.step().timed_out == ()
    x = f.poses[0, 0]
    report = f.step()
    assert report.timed_out == (0,) and f.poses[0, 0] == x


def test_collision_detected_between_collision_centres():
    # centres 0.18 apart, collision centres 0.025 ahead facing each other: 0.13 < 0.135
    f = fleet([(0.0, 0.0, 0.0), (0.18, 0.0, math.pi)])
    report = f.step()
    assert report.collisions == ((0, 1),)
    assert report.min_pair_distance == pytest.approx(0.13)
    assert fleet([(0.0, 0.0, math.pi), (0.18, 0.0, 0.0)]).step().collisions == ()


def test_wall_violation_detected():
    f = fleet([(1.59, 0.0, 0.0), (0.0, 0.0, 0.0)])
    f.set_command(0, 0.2, 0.0, 0.0)
    assert f.step().wall_violations == ()
    assert f.step().wall_violations == (0,)
    assert fleet([(1.7, 0.0, 0.0)], **{'arena.enabled': False}).step().wall_violations == ()


def test_non_finite_command_is_not_applied():
    f = fleet([(0.0, 0.0, 0.0)])
    f.set_command(0, math.nan, 0.0, 0.0)
    f.step()
    assert np.all(np.isfinite(f.poses)) and f.poses[0, 0] == 0.0


# -- Algorithm 1 ------------------------------------------------------------------------------
def test_algorithm1_singular_branch_and_weights():
    a = Algorithm1(['r'], mu_large=100.0, mu_safe=1e-8, delta=1e-3)
    assert a.report('r', 'nominal', -1.0, 0.5, 0.1) is None
    s1 = a.report('r', 'nominal', -1.0, 1e-4, 0.2)
    assert (s1.stage, s1.mu1, s1.mu2) == ('stage1', 1.0, 1e-8)
    assert a.report('r', 'nominal', 1.0, 1.0, 0.3) is None     # stale report: old stage
    assert a.report('r', 'stage1', -0.5, 1e-5, 0.4) is None    # stage1 ignores delta
    s2 = a.report('r', 'stage1', 0.0, 1.0, 0.5)
    assert (s2.stage, s2.mu1, s2.mu2) == ('stage2', 0.0, 100.0)
    done = a.report('r', 'stage2', 0.01, 1.0, 0.6)
    assert done.stage == 'converged' and (done.mu1, done.mu2) == (0.0, 100.0)
    assert a.all_converged
    assert [s for _, s in a.history('r')] == ['nominal', 'stage1', 'stage2', 'converged']
    assert done.parameters() == {'stage': 'converged', 'barrier.mu1': 0.0, 'barrier.mu2': 100.0}


def test_mu_safe_from_eq14_when_not_given():
    params = validate_parameters(SUPERVISOR, {'mu_safe': 0.0})
    b = WeightedPolarBarrier(kappa=1.22, sigma1=0.7, sigma2=0.2, sigma3=math.pi / 20)
    view = SupervisorParameters.from_values(params)
    assert resolve_mu_safe(view) == pytest.approx(mu_bounds(b, 0.05, 3.0, 0.5, 2.0)['mu_safe'])
    assert resolve_mu_safe(SupervisorParameters.from_values(dict(params, mu_safe=0.5))) == 0.5


def test_singular_state_drives_nominal_stage1_stage2_converged_through_the_controllers():
    """Force |L_g U| < delta in nominal, then run the supervisor and a controller on the bus."""
    bus = InProcessBus()
    delta = 1e9      # every state is "singular": the nominal report triggers the branch
    sup = SupervisorLogic({'robots': ['r'], 'deadlock.delta': delta})
    # the toy integrator below answers each command with odometry: the timer drives the loop
    ctl = ControllerLogic({'robot_name': 'r', 'arena.enabled': False, 'control.trigger': 'timer'})
    seen = []
    bus.add(sup)
    bus.add(ctl)
    bus.subscribe(status_topic('r'), lambda msg, now: seen.append(msg) or [])
    bus.subscribe(parameter_topic('r'), lambda msg, now: [])
    pose = [0.6, 0.5, 0.0]

    def integrate(msg, now):
        pose[0] += msg.v * math.cos(pose[2]) * 0.033
        pose[1] += msg.v * math.sin(pose[2]) * 0.033
        pose[2] += msg.omega * 0.033
        return [(odom_topic('r'), Odometry(now, *pose))]
    bus.subscribe(cmd_vel_topic('r'), integrate)
    bus.publish(odom_topic('r'), Odometry(0.0, *pose))
    bus.run_until(60.0, stop=lambda: sup.done)
    stages = [s for _, s in sup.algorithm.history('r')]
    assert stages == ['nominal', 'stage1', 'stage2', 'converged']
    assert {m.stage for m in seen} >= {'nominal', 'stage1', 'stage2'}
    p = ctl.params
    assert (p['stage'], p['barrier.mu1'], p['barrier.mu2']) == ('converged', 0.0, 100.0)
    mu_safe = sup.algorithm.mu_safe
    assert 0 < mu_safe < 1e-6


def test_supervisor_ignores_stopped_reports():
    sup = SupervisorLogic({'robots': ['r']})
    msg = ControllerStatus(0.0, 'r', 'nominal', 0.0, 0.0, 'stopped', 0.0, 0.0, 0.0, 'no odom')
    assert sup.status_callback(msg, 0.0) == [] and sup.algorithm.stage('r') == 'nominal'


def test_supervisor_resends_a_switch_the_controller_did_not_take():
    sup = SupervisorLogic({'robots': ['r'], 'switch_retry': 1.0})
    report = ControllerStatus(0.0, 'r', 'nominal', 0.5, 1.0, 'optimal', 0.0, 0.0, 0.0)
    (topic, change), = sup.status_callback(report, 0.0)
    assert topic == parameter_topic('r') and dict(change.values)['stage'] == 'converged'
    # Reports under the old stage (the change in flight, or lost): nothing until switch_retry.
    assert sup.status_callback(report, 0.5) == []
    (_, again), = sup.status_callback(report, 1.0)
    assert again.values == change.values and sup.status_callback(report, 1.5) == []
    # A controller that restarted reports its configured stage, stopped: it is sent the switch.
    restarted = ControllerStatus(0.0, 'r', 'nominal', 0.0, 0.0, 'stopped', 0.0, 0.0, 0.0,
                                 'no odometry yet')
    assert sup.status_callback(restarted, 2.1)[0][1].values == change.values
    assert len(sup.switches) == 1 and sup.algorithm.history('r')[-1] == (0.0, 'converged')


def test_status_messages_round_trip_through_their_key_value_pairs():
    status = ControllerStatus(1.0, 'r', 'stage1', -0.1, 2.0, 'stopped', 0.0, 1e-4, 0.2, 'why',
                              'detour')
    d = status_diagnostic(status)
    assert (d.level, d.message) == (2, 'stopped') and status_from_pairs(d.pairs, 1.0) == status
    events = FleetEvents(2.0, (('a', 'b'), ('a', 'c')), ('d',), ('e', 'f'), 0.1)
    d = events_diagnostic(events)
    assert d.level == 2 and events_from_pairs(d.pairs, 2.0) == events
    fleet = FleetStatus(3.0, (('a', 'converged'), ('b', 'nominal')), False, ('b',))
    d = fleet_status_diagnostic(fleet)
    assert d.level == 1 and fleet_status_from_pairs(d.pairs, 3.0) == fleet
    with pytest.raises(ValueError, match='all_converged'):
        fleet_status_from_pairs([('a', 'converged')], 0.0)
    with pytest.raises(ValueError, match='min_pair_distance'):
        events_from_pairs([('collisions', ''), ('wall_violations', ''), ('timed_out', '')], 0.0)


# -- controller node logic ----------------------------------------------------------------------
def test_controller_logic_stops_on_stale_or_missing_odometry():
    ctl = ControllerLogic({'robot_name': 'r', 'odom_timeout': 0.5, 'control.trigger': 'timer'})
    out = dict(ctl.timer_callback(0.0))
    assert out[cmd_vel_topic('r')].v == 0.0 and 'no odometry' in out[status_topic('r')].reason
    ctl.odom_callback(Odometry(0.0, 0.6, 0.5, 0.0), 1.0)
    assert dict(ctl.timer_callback(1.2))[status_topic('r')].qp_status != 'stopped'
    out = dict(ctl.timer_callback(1.6))
    status = out[status_topic('r')]
    assert status.qp_status == 'stopped' and 'stale' in status.reason
    assert (out[cmd_vel_topic('r')].v, out[cmd_vel_topic('r')].omega) == (0.0, 0.0)


def test_the_odometry_trigger_commands_on_fresh_odometry_at_most_at_rate_hz():
    ctl = ControllerLogic({'robot_name': 'r', 'rate_hz': 30.0, 'odom_timeout': 0.5})
    assert ctl.params['control.trigger'] == 'odometry'                     # the default
    timer = ControllerLogic({'robot_name': 'r', 'control.trigger': 'timer'})
    assert dict(ctl.timer_callback(0.0))[cmd_vel_topic('r')].v == 0.0       # no odometry yet
    first = dict(ctl.odom_callback(Odometry(1.0, 0.6, 0.5, 0.0), 1.0))
    timer.odom_callback(Odometry(1.0, 0.6, 0.5, 0.0), 1.0)
    assert first[cmd_vel_topic('r')] == dict(timer.timer_callback(1.0))[cmd_vel_topic('r')]
    assert ctl.odom_callback(Odometry(1.01, 0.6, 0.5, 0.0), 1.01) == []     # sooner than 0.9/30
    assert ctl.odom_callback(Odometry(1.033, 0.6, 0.5, 0.0), 1.033) != []   # the next dt
    assert ctl.timer_callback(1.04) == []                  # fresh odometry: the timer waits
    out = dict(ctl.timer_callback(1.6))                    # stale: the watchdog stops it
    status = out[status_topic('r')]
    assert status.qp_status == 'stopped' and 'stale' in status.reason
    assert (out[cmd_vel_topic('r')].v, out[cmd_vel_topic('r')].omega) == (0.0, 0.0)


def test_the_case_study_converges_under_the_timer_trigger():
    config = load_fleet_config(robots=3)
    for params in config.controllers.values():
        params['control.trigger'] = 'timer'
    metrics = fleet_metrics(run_fleet(config, 40.0))
    assert metrics['fleet']['all_converged'] and metrics['fleet']['collisions'] == 0


def test_controller_logic_rejects_bad_parameters_and_keeps_the_old_ones():
    ctl = ControllerLogic({'robot_name': 'r'})
    result = ctl.set_parameters({'barrier.mu2': 5.0, 'fcbf.rho': 1.5})
    assert not result.successful and 'fcbf.rho' in result.reason
    assert ctl.params['barrier.mu2'] == 100.0
    with pytest.raises(ParameterError, match='robot_name'):
        ControllerLogic({})


def test_parameter_topic_changes_are_typed_as_ros_parameter_changes():
    ctl = ControllerLogic({'robot_name': 'r'})
    logged = []
    ctl.log = logged.append
    ctl.parameter_callback(ParameterChange(0.0, (('barrier.mu2', 5),), '/r/controller'),
                           0.0)   # int, not double
    assert not ctl.last_parameter_result.successful and ctl.params['barrier.mu2'] == 100.0
    assert 'barrier.mu2' in logged[0]
    ctl.parameter_callback(ParameterChange(0.0, (('stage', 'stage1'), ('barrier.mu2', 5.0)),
                                           '/r/controller'), 0.0)
    assert ctl.last_parameter_result.successful and ctl.params['stage'] == 'stage1'


@pytest.mark.parametrize('node', ['', '/robot_2/controller', '/r/supervisor'])
def test_parameter_topic_changes_for_another_node_are_refused(node):
    ctl = ControllerLogic({'robot_name': 'r'})
    logged = []
    ctl.log = logged.append
    ctl.parameter_callback(ParameterChange(0.0, (('stage', 'stage1'),), node), 0.0)
    assert not ctl.last_parameter_result.successful and ctl.params['stage'] == 'nominal'
    assert '/r/controller' in logged[0] and repr(node) in logged[0]


# -- configuration files ------------------------------------------------------------------------
@pytest.mark.parametrize('extra, match', [
    ('/**/controller:\n  ros__parameters:\n    fcbf.gama: 1.0\n', r'^fcbf.gama: unknown'),
    ('/supervisor:\n  ros__parameters:\n    beta: 2\n', r'^beta: expected a double'),
    ('/unicycle_sim:\n  ros__parameters:\n    dt: -0.1\n', r'^dt: expected > 0'),
    ('barrier.p: 4|barrier.p: 3', r'^barrier.p: expected .*even'),
    ('nid.l: 0.05|nid.l: 0.05\n    colour: red', r'^colour: unknown parameter: no node'),
    ('/robot_2/controller:\n  ros__parameters:\n    heading.mode: up\n', r'^heading.mode: '),
])
def test_bad_config_is_an_error_naming_the_key(tmp_path, extra, match):
    text = CONFIG.read_text()
    if '|' in extra:
        old, new = extra.split('|')
        assert old in text
        text = text.replace(old, new, 1)
    else:
        text = text + '\n' + extra
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    with pytest.raises(ParameterError, match=match):
        load_fleet_config(path)


def test_cli_reports_a_bad_config_and_exits_2(tmp_path, capsys):
    path = tmp_path / 'bad.yaml'
    path.write_text(CONFIG.read_text().replace('fcbf.gamma: 1.0', 'fcbf.gamma: 1'))
    assert wpfcbf(['case-study', '--params', str(path), '--out', str(tmp_path)]) == 2
    assert 'fcbf.gamma: expected a double' in capsys.readouterr().err


def test_a_fully_qualified_block_wins(tmp_path):
    path = tmp_path / 'p.yaml'
    path.write_text(CONFIG.read_text() +
                    '\n/robot_3/controller:\n  ros__parameters:\n    fcbf.gamma: 2.5\n')
    config = load_fleet_config(path)
    assert config.controllers['robot_3']['fcbf.gamma'] == 2.5
    assert config.controllers['robot_2']['fcbf.gamma'] == 1.0


# -- the case study -----------------------------------------------------------------------------
@pytest.fixture(scope='module')
def case_study(tmp_path_factory):
    out = tmp_path_factory.mktemp('case')
    code = wpfcbf(['case-study', '--out', str(out), '--duration', '60'])
    return code, out


def test_case_study_meets_the_papers_claims(case_study):
    code, out = case_study
    assert code == 0
    assert_case_study_claims(out)


def test_same_seed_same_metrics():
    def metrics(seed):
        m = fleet_metrics(run_fleet(perturbed(load_fleet_config(robots=3), seed), 40.0))
        m['fleet'].pop('wall_time')
        return m
    first = metrics(4)
    assert first == metrics(4)
    assert first != metrics(5)


def test_large_fleets_find_the_same_collisions_with_a_tree():
    rng = np.random.default_rng(2)
    poses = np.column_stack([rng.uniform(0, 4, 200), rng.uniform(0, 4, 200),
                             rng.uniform(-3, 3, 200)])
    big = fleet(poses.tolist(), **{'arena.enabled': False})
    assert big._pairs is None
    pairs, distance = big.collisions()
    c = big.collision_centres()
    d = np.hypot(*(c[:, None] - c[None, :]).transpose(2, 0, 1))
    i, j = np.triu_indices(200, k=1)
    expected = {(a, b) for a, b in zip(i, j, strict=True) if d[a, b] < 0.135}
    assert set(pairs) == expected and expected
    assert distance == pytest.approx(d[i, j].min())


def test_commands_warn_when_the_fleet_exceeds_what_g_holds(capsys):
    # 0.5 s is too short to arrive: the campaign ran, but missed its goal (exit code 1)
    assert wpfcbf(['campaign', '--robots', '10', '--layouts', '1', '--duration', '0.5',
                   '--jobs', '1']) == 1
    err = capsys.readouterr().err
    assert 'wpfcbf: warning: 10 robots exceed what G reliably holds' in err
    config = load_fleet_config()
    assert config.capacity_warning() == ''
    supervisor = SupervisorLogic(dict(config.supervisor, robots=tuple(f'r{i}' for i in range(12))))
    assert supervisor.capacity_warning.startswith('12 robots exceed')
