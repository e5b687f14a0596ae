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

"""The fleet description: its loader, what wins over the parameter file, and who reads it."""

import importlib.util
from pathlib import Path

import pytest

from wpfcbf_ros.cli.main import main as wpfcbf
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.fleet_description import (load_fleet_description,
                                                 parse_fleet_description)
from wpfcbf_ros.params.schema import CONTROLLER, SUPERVISOR
from wpfcbf_ros.params.yaml_file import load_parameter_file, merge_sources, node_overrides
from wpfcbf_ros.robotarium.export import export_submission
from wpfcbf_ros.runs.config import load_fleet_config, write_described_parameters
from wpfcbf_ros.runs.launch_plan import (described, fleet_nodes, pose_source_settings,
                                         SUPERVISOR_FQN)

ROOT = Path(__file__).resolve().parents[1]
CASE_STUDY = ROOT / 'config' / 'case_study.yaml'
CASE_STUDY_FLEET = ROOT / 'config' / 'fleets' / 'case_study.yaml'

#: Three robots, in another order and place than the parameter file's, one with overrides.
THREE = """\
robots:
  - name: alpha
    initial_pose: [0.5, -0.5, 0]
    overrides: {safety.gamma: 3, odom_timeout: 0.25}
  - name: robot_2
    initial_pose: [-0.5, -0.5, 1.5]
    odom_topic: /mocap/robot_2/odom
  - name: robot_1
    initial_pose: [0.0, 0.6, -1.5]
    cmd_vel_topic: diff_drive_controller/cmd_vel
"""


@pytest.fixture
def three(tmp_path) -> Path:
    path = tmp_path / 'three.fleet.yaml'
    path.write_text(THREE)
    return path


def test_the_case_study_description_is_the_parameter_files_fleet():
    plain = load_fleet_config(CASE_STUDY)
    described_ = load_fleet_config(CASE_STUDY, fleet=CASE_STUDY_FLEET)
    assert (plain.simulator, plain.supervisor, plain.controllers) == \
        (described_.simulator, described_.supervisor, described_.controllers)


def test_the_description_wins_over_the_parameter_file(three, tmp_path):
    # the file names its own robots and gives alpha's controller a node-named block
    text = CASE_STUDY.read_text() + '/alpha/controller:\n  ros__parameters:\n' \
                                    '    safety.gamma: 1.5\n    fcbf.gamma: 2.0\n'
    params = tmp_path / 'params.yaml'
    params.write_text(text)
    config = load_fleet_config(params, fleet=three)
    assert config.robots == ('alpha', 'robot_2', 'robot_1')
    assert config.simulator['initial_poses'] == (0.5, -0.5, 0.0, -0.5, -0.5, 1.5, 0.0, 0.6, -1.5)
    assert config.supervisor['robots'] == ('alpha', 'robot_2', 'robot_1')
    alpha = config.controllers['alpha']
    assert alpha['safety.gamma'] == 3.0 and alpha['odom_timeout'] == 0.25   # the description
    assert alpha['fcbf.gamma'] == 2.0               # the file, where the description is silent
    assert alpha['neighbours'] == ('robot_2', 'robot_1')
    assert config.controllers['robot_1']['safety.gamma'] == 2.0         # the file's /**/...
    # without a description the file's fleet, as before (which has no robot alpha)
    with pytest.raises(ParameterError, match='block /alpha/controller'):
        load_fleet_config(params)


def test_the_launch_lines_pose_source_wins_over_the_file_and_the_description(tmp_path):
    path = tmp_path / 'poses.fleet.yaml'
    path.write_text(THREE.replace('odom_timeout: 0.25}',
                                  'odom_timeout: 0.25, pose_source: odometry}'))
    blocks = described(load_parameter_file(CASE_STUDY), load_fleet_description(path))
    assert node_overrides(blocks, '/alpha/controller', CONTROLLER).get('pose_source') == \
        'odometry'
    for controllers in ('per_robot', 'fleet'):
        plan = fleet_nodes(blocks, str(path), 2, controllers=controllers)
        launched = merge_sources([blocks, pose_source_settings(plan, 'fleet_poses')])
        assert node_overrides(launched, SUPERVISOR_FQN, SUPERVISOR)['pose_source'] == \
            'fleet_poses'
        for robot in ('alpha', 'robot_2'):
            assert node_overrides(launched, f'/{robot}/controller', CONTROLLER)[
                'pose_source'] == 'fleet_poses'
        assert 'pose_source' not in node_overrides(launched, '/robot_1/controller', CONTROLLER)
        assert pose_source_settings(plan, '') == {}
        with pytest.raises(ParameterError, match='pose_source: expected one of'):
            pose_source_settings(plan, 'mocap')


def test_a_description_of_the_first_robots_only(three):
    config = load_fleet_config(CASE_STUDY, robots=2, fleet=three)
    assert config.robots == ('alpha', 'robot_2') and len(config.simulator['initial_poses']) == 6
    with pytest.raises(ParameterError, match='expected 1 to 3 robots'):
        load_fleet_config(CASE_STUDY, robots=4, fleet=three)


def test_remappings_name_the_base_topics_and_only_those_that_differ(three):
    d = load_fleet_description(three)
    assert d.remappings() == [('/robot_2/odom', '/mocap/robot_2/odom'),
                              ('/robot_1/cmd_vel', '/robot_1/diff_drive_controller/cmd_vel')]
    assert load_fleet_description(CASE_STUDY_FLEET).remappings() == []


def test_cmd_vel_stamped_reaches_every_controller_and_the_simulator(three, tmp_path):
    path = tmp_path / 'stamped.yaml'
    path.write_text('cmd_vel_stamped: true\n' + THREE)
    config = load_fleet_config(CASE_STUDY, fleet=path)
    assert config.simulator['cmd_vel_stamped'] is True
    assert all(c['cmd_vel_stamped'] is True for c in config.controllers.values())
    assert load_fleet_config(CASE_STUDY, fleet=three).simulator['cmd_vel_stamped'] is False


@pytest.mark.parametrize('text, field, words', [
    ('[]', 'x.yaml', 'a mapping with robots'),
    ('robots: []', 'robots', 'at least one robot'),
    ('robot: []', 'robot', 'unknown field'),
    ('cmd_vel_stamped: 1\nrobots: [{name: a, initial_pose: [0, 0, 0]}]', 'cmd_vel_stamped',
     'true or false'),
    ('robots: [a]', 'robots[0]', 'a mapping with name'),
    ('robots: [{initial_pose: [0, 0, 0]}]', 'robots[0].name', 'missing'),
    ('robots: [{name: a}]', 'robots[0].initial_pose', 'missing'),
    ('robots: [{name: a-b, initial_pose: [0, 0, 0]}]', 'robots[0].name', 'ROS name token'),
    ('robots: [{name: a, initial_pose: [0, 0]}]', 'robots[0].initial_pose', 'three finite'),
    ('robots: [{name: a, initial_pose: [0, .nan, 0]}]', 'robots[0].initial_pose',
     'three finite'),
    ('robots: [{name: a, initial_pose: [0, true, 0]}]', 'robots[0].initial_pose',
     'three finite'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], pose: 1}]', 'robots[0].pose',
     'unknown field'),
    ('robots: [{name: a, initial_pose: [0, 0, 0]}, {name: a, initial_pose: [1, 0, 0]}]',
     'robots[1].name', 'also robots[0]'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], overrides: [1]}]', 'robots[0].overrides',
     'a mapping'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], overrides: {safety.gama: 1.0}}]',
     'robots[0].overrides.safety.gama', 'not a controller parameter'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], overrides: {neighbours: [b]}}]',
     'robots[0].overrides.neighbours', 'not per robot'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], overrides: {fcbf.rho: 1.5}}]',
     'robots[0].overrides.fcbf.rho', '< 1'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], odom_topic: "my odom"}]',
     'robots[0].odom_topic', 'a topic name'),
    ('robots: [{name: a, initial_pose: [0, 0, 0], odom_topic: /shared},'
     ' {name: b, initial_pose: [1, 0, 0], odom_topic: /shared}]', 'b', 'also used by a'),
])
def test_a_bad_description_is_one_line_naming_the_field(text, field, words):
    import yaml  # noqa: PLC0415
    with pytest.raises(ParameterError) as error:
        parse_fleet_description(yaml.safe_load(text), 'x.yaml')
    message = str(error.value)
    assert error.value.name == field and words in message and '\n' not in message, message


@pytest.mark.parametrize('command', [['case-study'], ['fleet', '--transport', 'inprocess'],
                                     ['robotarium', 'export'], ['report', '--bag', 'none']])
def test_the_commands_refuse_a_bad_description_with_exit_code_2(command, tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('robots:\n  - name: robot_1\n    initial_pose: [1, 2]\n')
    assert wpfcbf([*command, '--fleet', str(bad), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith('robots[0].initial_pose: expected [x, y, theta], three finite '
                        f'numbers, got [1, 2] (in {bad})') and '\n' not in err, err


def test_the_case_study_command_runs_the_described_fleet(three, tmp_path, capsys):
    out = tmp_path / 'out'
    assert wpfcbf(['case-study', '--fleet', str(three), '--duration', '1', '--no-plot',
                   '--out', str(out)]) in (0, 1)
    rows = (out / 'trajectories.csv').read_text().splitlines()[1:]
    assert {row.split(',')[1] for row in rows} == {'alpha', 'robot_2', 'robot_1'}
    first = next(row.split(',') for row in rows if row.split(',')[1] == 'robot_2')
    assert (float(first[2]), float(first[3])) == pytest.approx((-0.5, -0.5), abs=0.01)


def test_the_robotarium_export_reads_the_description(three, tmp_path):
    export_submission(load_fleet_config(CASE_STUDY, fleet=three), tmp_path, 10.0)
    namespace: dict = {}
    exec((tmp_path / 'wpfcbf_params.py').read_text(), namespace)
    assert namespace['ROBOTS'] == ('alpha', 'robot_2', 'robot_1')


def test_one_parameter_file_of_both_resolves_alike(three, tmp_path):
    written = write_described_parameters(CASE_STUDY, three, tmp_path / 'fleet.params.yaml')
    alone, both = load_fleet_config(written), load_fleet_config(CASE_STUDY, fleet=three)
    assert (alone.simulator, alone.supervisor, alone.controllers) == \
        (both.simulator, both.supervisor, both.controllers)


@pytest.mark.parametrize('controllers', ['per_robot', 'fleet'])
def test_without_the_simulator_every_node_is_on_wall_time(three, controllers):
    blocks = described(load_parameter_file(CASE_STUDY), load_fleet_description(three))
    nodes = fleet_nodes(blocks, 'x', use_sim_time=False, controllers=controllers,
                        simulator=False)
    assert 'unicycle_sim' not in [n.executable for n in nodes]
    assert all(n.values['use_sim_time'] is False for n in nodes)
    assert nodes[-1].values['robots'] == ['alpha', 'robot_2', 'robot_1']


def _launch_module(name: str):
    from ros_support import require_launch  # noqa: PLC0415
    require_launch()                 # the launch files import launch, which comes with ROS 2
    spec = importlib.util.spec_from_file_location(name, ROOT / 'launch' / f'{name}.launch.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _launched(function, **arguments):
    from launch import LaunchContext  # noqa: PLC0415
    context = LaunchContext()
    context.launch_configurations.update(arguments)
    return [n.node_executable for n in function(context) if hasattr(n, 'node_executable')]


@pytest.mark.parametrize('controllers, executables', [
    ('per_robot', ['controller'] * 3 + ['supervisor']),
    ('fleet', ['fleet_controller', 'supervisor'])])
@pytest.mark.parametrize('managed, suffix', [('false', ''), ('true', '_managed')])
def test_sim_false_launches_no_simulator(three, controllers, executables, managed, suffix):
    case_study = _launch_module('case_study')
    launched = _launched(case_study.launch_fleet, params_file=str(CASE_STUDY),
                         fleet=str(three), num_robots='', sim='false', use_sim_time='false',
                         shutdown_on_converged='false', controllers=controllers,
                         managed=managed, pose_source='')
    assert launched == [f'{name}{suffix}' for name in executables]


def test_robot_launch_refuses_a_robot_the_description_does_not_name(three):
    robot = _launch_module('robot')
    with pytest.raises(ParameterError, match='robot_9 is not a robot of'):
        _launched(robot.launch_robot, robot='robot_9', neighbours='', fleet=str(three),
                  params_file=str(CASE_STUDY), cmd_vel_stamped='')
