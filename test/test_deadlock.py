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

"""Multi-robot stalls: detection, the detour, the paper's behaviour when off, campaigns."""

import math
import pickle
import subprocess
import sys

from hypothesis import given, settings, strategies as st
import numpy as np
import pytest

from wpfcbf_ros import FcbfController
from wpfcbf_ros.cli.main import main as wpfcbf
from wpfcbf_ros.constants import StallState
from wpfcbf_ros.control.controller import barrier_from_parameters
from wpfcbf_ros.control.deadlock import StallDetector
from wpfcbf_ros.fleet.batch import FleetController
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.runs.campaign import (CENTRE_CLEARANCE, LAYOUT_KAPPA, MIN_SEPARATION,
                                      OMEGA_RANGE, random_layout, run_campaign, WALL_CLEARANCE)
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.fleet.simulator import UnicycleFleet
from wpfcbf_ros.nodes import SupervisorLogic
from wpfcbf_ros.nodes.messages import ControllerStatus
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import ControllerParameters

#: Robot a already in G at the top of the set, robot b above it: the gradient flow brings b
#: straight down onto a, where the minimum-norm QP has no reason to move sideways.
STALL = [(0.0, 0.12, math.pi / 2), (0.02, 0.55, -math.pi / 2)]

NONE, STALLED, DETOUR = StallState.NONE, StallState.STALLED, StallState.DETOUR


def detector(**params):
    view = ControllerParameters.from_values(
        validate_parameters(CONTROLLER, {'rate_hz': 10.0, **params}))
    return StallDetector(1, view.deadlock, view.rate_hz)


def test_a_blocked_robot_without_progress_is_stalled_after_the_window():
    d = detector(**{'deadlock.window': 1.0, 'deadlock.resolution': False})   # 10 steps
    states = [int(d.update(np.array([-0.5]), np.array([True]))[0]) for _ in range(12)]
    assert states[:10] == [NONE] * 10 and states[10:] == [STALLED] * 2
    d = detector(**{'deadlock.window': 1.0, 'deadlock.resolution': False})
    assert all(d.update(np.array([-0.5]), np.array([False]))[0] == NONE for _ in range(30))
    d = detector(**{'deadlock.window': 1.0, 'deadlock.resolution': False})
    assert all(d.update(np.array([0.1]), np.array([True]))[0] == NONE for _ in range(30))
    d = detector(**{'deadlock.window': 1.0, 'deadlock.resolution': False})
    rising = [d.update(np.array([-1.0 + 0.1 * k]), np.array([True]))[0] for k in range(9)]
    assert all(s == NONE for s in rising)      # progress of 0.1 per step is no stall


def test_with_resolution_a_stall_starts_a_detour_of_the_given_length():
    d = detector(**{'deadlock.window': 1.0, 'deadlock.detour_time': 0.5})   # 5 steps
    states = [int(d.update(np.array([-0.5]), np.array([True]))[0]) for _ in range(30)]
    assert states[10:15] == [DETOUR] * 5
    # a fresh window after the detour, counted from its last step as from a first report
    assert states[15:24] == [NONE] * 9
    assert states[24] == DETOUR


def run(controller_params, seconds):
    ctl = FleetController(controller_params)
    sim = UnicycleFleet({'robots': ['a', 'b'], 'initial_poses': [v for p in STALL for v in p]})
    seen = set()
    for _ in range(int(seconds / 0.033)):
        res = ctl.compute(sim.poses)
        seen |= set(res.deadlock_names())
        if np.all(res.upsilon >= 0.0):
            return sim.time, seen
        sim.set_commands(res.v, res.omega, sim.time)
        assert not sim.step().collisions
    return None, seen


@settings(max_examples=200, deadline=None)
@given(steps=st.lists(st.tuples(st.sampled_from([-1.0, -0.3, -0.06, -0.04, 0.0, 0.2]),
                                st.booleans()), min_size=1, max_size=120),
       resolution=st.booleans())
def test_the_scalar_update_is_the_vectorised_one(steps, resolution):
    vector = detector(**{'deadlock.resolution': resolution, 'deadlock.window': 0.5,
                         'deadlock.detour_time': 0.7})
    scalar = detector(**{'deadlock.resolution': resolution, 'deadlock.window': 0.5,
                         'deadlock.detour_time': 0.7})
    drift = 0.0
    for upsilon, blocked in steps:
        drift += 0.01                       # slow progress, so that both branches are taken
        u = upsilon + drift
        assert scalar.update_one(u, blocked) == vector.update(np.array([u]),
                                                              np.array([blocked]))[0]
        for name in ('best', 'since', 'detour_left', 'started'):
            np.testing.assert_array_equal(getattr(scalar, name), getattr(vector, name))


@pytest.mark.slow
def test_the_paper_stalls_and_the_detour_resolves_it():
    arrived, seen = run({'deadlock.resolution': False}, 200.0)
    assert arrived is None and 'stalled' in seen and 'detour' not in seen
    arrived, seen = run({'deadlock.resolution': True}, 200.0)
    assert arrived is not None and 'detour' in seen


def test_resolution_off_is_the_papers_controller_exactly():
    off = FcbfController({'deadlock.resolution': False})
    paper = FcbfController({'deadlock.resolution': False, 'deadlock.window': 1e9})
    pose, other = np.array(STALL[1]), np.array(STALL[0])
    seen = set()
    for _ in range(1500):
        a, b = off.compute(pose, [other]), paper.compute(pose, [other])
        assert (a.v, a.omega, a.status) == (b.v, b.omega, b.status)
        assert b.deadlock == 'none'
        seen.add(a.deadlock)
        pose = pose + 0.033 * np.array([a.v * math.cos(pose[2]), a.v * math.sin(pose[2]),
                                        a.omega])
    assert 'stalled' in seen and 'detour' not in seen


def test_per_robot_and_fleet_controllers_detour_alike():
    params = {'qp.solver': 'exact', 'deadlock.window': 1.0}
    fleet = FleetController(params)
    robots = [FcbfController(params), FcbfController(params)]
    sim = UnicycleFleet({'robots': ['a', 'b'], 'initial_poses': [v for p in STALL for v in p]})
    detours = 0
    for _ in range(1200):
        batch = fleet.compute(sim.poses)
        for i, ctl in enumerate(robots):
            one = ctl.compute(sim.poses[i], [sim.poses[1 - i]])
            assert one.deadlock == batch.deadlock_names()[i]
            np.testing.assert_allclose([one.v, one.omega], [batch.v[i], batch.omega[i]],
                                       atol=1e-7)
        detours += batch.deadlock_names().count('detour')
        sim.set_commands(batch.v, batch.omega, sim.time)
        sim.step()
    assert detours > 0


def test_a_detour_whose_hard_rows_fail_goes_down_the_ladder_as_alone():
    params = {'qp.solver': 'exact', 'deadlock.window': 1.0}
    fleet = FleetController(params)
    robots = [FcbfController(params) for _ in range(3)]
    start = [*STALL, (-1.2, -0.6, 0.0)]
    sim = UnicycleFleet({'robots': ['a', 'b', 'c'], 'initial_poses': np.ravel(start).tolist()})

    def both(poses):
        batch = fleet.compute(poses)
        for i, ctl in enumerate(robots):
            one = ctl.compute(poses[i], [poses[j] for j in range(3) if j != i])
            assert (one.status, one.deadlock) == (batch.status_names()[i],
                                                  batch.deadlock_names()[i])
            np.testing.assert_allclose([one.v, one.omega], [batch.v[i], batch.omega[i]],
                                       atol=1e-7)
        return batch
    for _ in range(1200):
        batch = both(sim.poses)
        if 'detour' in batch.deadlock_names():
            break
        sim.set_commands(batch.v, batch.omega, sim.time)
        sim.step()
    else:
        pytest.fail('the robots never detoured')
    i = batch.deadlock_names().index('detour')
    poses = sim.poses.copy()
    poses[2] = poses[i] + [0.005, 0.0, 0.0]        # c on top of the detouring robot
    batch = both(poses)
    assert batch.deadlock_names()[i] == 'detour' and batch.status_names()[i] != 'optimal'


def test_osqp_and_exact_detours_agree():
    params = {'deadlock.window': 1.0}
    pair = [FcbfController({**params, 'qp.solver': s}) for s in ('osqp', 'exact')]
    sim = UnicycleFleet({'robots': ['a', 'b'], 'initial_poses': [v for p in STALL for v in p]})
    other = FcbfController({**params, 'qp.solver': 'exact'})
    compared = 0
    for _ in range(900):
        osqp_res, exact_res = (c.compute(sim.poses[1], [sim.poses[0]]) for c in pair)
        assert osqp_res.deadlock == exact_res.deadlock
        np.testing.assert_allclose([osqp_res.v, osqp_res.omega],
                                   [exact_res.v, exact_res.omega], atol=1e-4)
        compared += exact_res.deadlock == 'detour'
        a = other.compute(sim.poses[0], [sim.poses[1]])
        sim.set_commands(np.array([a.v, exact_res.v]), np.array([a.omega, exact_res.omega]),
                         sim.time)
        sim.step()
    assert compared > 0


def test_the_supervisor_reports_stalled_robots():
    sup = SupervisorLogic({'robots': ['a', 'b']})
    sup.status_callback(ControllerStatus(0.0, 'b', 'nominal', -1.0, 1.0, 'optimal', 0.0, 0.0,
                                         0.0, '', 'detour'), 0.0)
    (_, status), = sup.timer_callback(0.1)
    assert status.stalled == ('b',)


def test_campaign_layouts_follow_the_rules_and_reproduce():
    config = load_fleet_config()
    base = ControllerParameters.from_values(next(iter(config.controllers.values())))
    poses = random_layout(np.random.default_rng([3, 1]), 6, base)
    r = poses[:, :2] + 0.05 * np.stack((np.cos(poses[:, 2]), np.sin(poses[:, 2])), -1)
    omega = FcbfController().barrier.omega(r[:, 0], r[:, 1])
    assert np.all((omega >= 1.4) & (omega <= 4.0))
    d = np.hypot(*(poses[:, None, :2] - poses[None, :, :2]).transpose(2, 0, 1))
    assert d[np.triu_indices(6, 1)].min() >= 0.3
    np.testing.assert_array_equal(poses, random_layout(np.random.default_rng([3, 1]), 6, base))
    first = run_campaign(config, 2, 2, 7, 30.0, True)
    second = run_campaign(config, 2, 2, 7, 30.0, True)
    first.pop('wall_time'), second.pop('wall_time')
    assert first == second
    assert {'robots', 'layouts', 'seed', 'resolution', 'all_converged_rate', 'collisions',
            'wall_violations', 'worst_heading_ratio', 'converge_time'} <= set(first)
    assert first['resolution'] == 'on' and 0.0 <= first['all_converged_rate'] <= 1.0


def _one_at_a_time(rng, robots, controller, attempts):
    """Apply the layout rules one attempt at a time: what random_layout must give."""
    barrier = barrier_from_parameters(controller.barrier)
    xmin, xmax, ymin, ymax = controller.arena.bounds
    band = barrier.abs_kappa / LAYOUT_KAPPA
    poses = []
    for _ in range(attempts):
        pose = np.array([rng.uniform(xmin + WALL_CLEARANCE, xmax - WALL_CLEARANCE),
                         rng.uniform(ymin + WALL_CLEARANCE, ymax - WALL_CLEARANCE),
                         rng.uniform(-math.pi, math.pi)])
        r = pose[:2] + controller.nid.l * np.array([math.cos(pose[2]), math.sin(pose[2])])
        if np.hypot(*(r - barrier.polar_centre)) >= CENTRE_CLEARANCE and \
                OMEGA_RANGE[0] * band <= float(barrier.omega(*r)) <= OMEGA_RANGE[1] * band and \
                all(np.hypot(*(pose[:2] - q[:2])) >= MIN_SEPARATION for q in poses):
            poses.append(pose)
            if len(poses) == robots:
                return np.array(poses)
    return None


@pytest.mark.parametrize('robots, attempts', [(6, 200000), (20, 200000), (20, 40),
                                              (28, 200000), (40, 5000)])
def test_layouts_drawn_in_batches_are_those_drawn_one_at_a_time(robots, attempts):
    """The last two cross a batch: one places its fleet there, the other gives up there."""
    base = ControllerParameters.from_values(next(iter(load_fleet_config().controllers.values())))
    for seed in range(2):
        expected, rng = _one_at_a_time(np.random.default_rng([seed, robots]), robots, base,
                                       attempts), np.random.default_rng([seed, robots])
        if expected is None:
            with pytest.raises(ParameterError, match='could not place'):
                random_layout(rng, robots, base, attempts)
        else:
            np.testing.assert_array_equal(random_layout(rng, robots, base, attempts), expected)
            reference = np.random.default_rng([seed, robots])
            _one_at_a_time(reference, robots, base, attempts)
            assert rng.random() == reference.random()      # the generator is left alike


def test_a_fleet_that_does_not_fit_is_refused_from_the_worker_processes(tmp_path):
    error = pickle.loads(pickle.dumps(ParameterError('robots', 'could not place them')))
    assert (error.name, error.reason, str(error)) == \
        ('robots', 'could not place them', 'robots: could not place them')
    # as a user runs it: the exit code, and the one line on stderr
    run = subprocess.run([sys.executable, '-m', 'wpfcbf_ros', 'campaign', '--robots', '60',
                          '--layouts', '2', '--jobs', '2', '--out', str(tmp_path)],
                         capture_output=True, text=True, timeout=120, check=False)
    assert run.returncode == 2, run.stderr[-2000:]
    assert 'could not place 60 robots under the layout rules' in run.stderr


@pytest.mark.parametrize('argv', [['--robots', '0', '--layouts', '1'],
                                  ['--robots', '2', '--layouts', '0']])
def test_campaign_cli_rejects_bad_sizes(argv, capsys):
    assert wpfcbf(['campaign', *argv]) == 2
    assert 'at least 1' in capsys.readouterr().err
