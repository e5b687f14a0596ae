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

"""The ROS 2 package without ROS: configs against declarations, package.xml against setup.py."""

import ast
from pathlib import Path
import re
import xml.etree.ElementTree as ET

import pytest

from wpfcbf_ros.core.angles import quaternion_from_yaw, yaw_from_quaternion
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.nodes.controller import ControllerLogic
from wpfcbf_ros.nodes.messages import ControllerStatus, FleetEvents, FleetStatus
from wpfcbf_ros.nodes.status_codec import (events_to_pairs, fleet_status_to_pairs,
                                           status_from_pairs, status_to_pairs)
from wpfcbf_ros.params.ros_declarations import ros_declaration
from wpfcbf_ros.params.schema import CONTROLLER, NODE_SCHEMAS
from wpfcbf_ros.params.yaml_file import load_parameter_file, node_overrides, unknown_keys

ROOT = Path(__file__).resolve().parents[1]
SETUP = ast.parse((ROOT / 'setup.py').read_text())
PACKAGE = ET.parse(ROOT / 'package.xml').getroot()

#: Python module of a ROS import -> the package.xml key that provides it.
ROS_PACKAGES = {'rclpy': 'rclpy', 'rcl_interfaces': 'rcl_interfaces',
                'builtin_interfaces': 'builtin_interfaces', 'diagnostic_msgs': 'diagnostic_msgs',
                'geometry_msgs': 'geometry_msgs', 'nav_msgs': 'nav_msgs', 'std_msgs': 'std_msgs',
                'visualization_msgs': 'visualization_msgs',
                'tf2_ros': 'tf2_ros_py', 'launch': 'launch', 'launch_ros': 'launch_ros',
                'launch_testing': 'launch_testing', 'launch_testing_ros': 'launch_testing_ros'}


def setup_keywords():
    call = next(n for n in ast.walk(SETUP) if isinstance(n, ast.Call) and
                getattr(n.func, 'id', '') == 'setup')
    return {k.arg: k.value for k in call.keywords}


def test_case_study_yaml_keys_are_declared_with_their_types():
    # strict loading: every key reaches a node that declares it, with the YAML type ROS reads
    config = load_fleet_config(ROOT / 'config' / 'case_study.yaml')
    assert config.robots == tuple(f'robot_{i}' for i in range(1, 7))
    assert config.simulator['initial_poses'][:3] == (0.78, -0.56, -1.54)


def test_robotarium_yaml_keys_are_controller_parameters():
    blocks = load_parameter_file(ROOT / 'config' / 'robotarium.yaml')
    assert unknown_keys(blocks, [('/robot_1/controller', CONTROLLER)]) == {}
    values = node_overrides(blocks, '/robot_1/controller', CONTROLLER)
    assert values['actuator.max_linear_speed'] == 0.2 and values['rate_hz'] == 30.0


def test_every_yaml_value_has_the_ros_type_of_its_declaration():
    for path in sorted((ROOT / 'config').glob('*.yaml')):
        for block, values in load_parameter_file(path).items():
            for name, value in values.items():
                specs = [s[name] for s in NODE_SCHEMAS.values() if name in s]
                assert specs, f'{path.name} {block}: {name} is declared by no node'
                expected = specs[0].type
                actual = ('bool' if isinstance(value, bool) else 'integer'
                          if isinstance(value, int) else 'double' if isinstance(value, float)
                          else 'string' if isinstance(value, str) else
                          'string_array' if all(isinstance(v, str) for v in value)
                          else 'double_array' if all(isinstance(v, float) for v in value)
                          else 'mixed')
                assert actual == expected, f'{path.name} {block}: {name} is {actual}'


def test_ros_declarations_follow_the_table():
    decl = {s.name: ros_declaration(s) for s in CONTROLLER.values()}
    assert decl['neighbours'].default is None and decl['neighbours'].type == 'string_array'
    assert decl['neighbours'].read_only and not decl['stage'].read_only
    assert decl['fcbf.rho'].floating_point_range == (0.0, 1.0)
    assert decl['heading.phi_term'].floating_point_range is not None
    assert decl['barrier.p'].integer_range == (2, 64, 2)
    assert decl['barrier.kappa'].floating_point_range is None
    assert '< 1' in decl['fcbf.rho'].additional_constraints
    assert decl['arena.bounds'].default == [-1.6, 1.6, -1.0, 1.0]


def test_package_xml_agrees_with_setup_py():
    kw = setup_keywords()
    assert PACKAGE.get('format') == '3'
    assert PACKAGE.findtext('name') == ast.literal_eval(
        next(n for n in SETUP.body if isinstance(n, ast.Assign) and
             n.targets[0].id == 'PACKAGE').value)
    assert PACKAGE.findtext('version') == ast.literal_eval(kw['version'])
    assert PACKAGE.findtext('license') == ast.literal_eval(kw['license'])
    assert PACKAGE.find('export/build_type').text == 'ament_python'
    assert (ROOT / 'resource' / 'wpfcbf_ros').is_file()
    cfg = (ROOT / 'setup.cfg').read_text()
    assert 'install_scripts=$base/lib/wpfcbf_ros' in cfg


def test_entry_points_name_modules_with_a_main():
    scripts = ast.literal_eval(setup_keywords()['entry_points'])['console_scripts']
    targets = {m.group(1): m.group(2, 3) for m in
               (re.match(r'(\S+) = (\S+):(\S+)', s) for s in scripts)}
    assert {'controller', 'unicycle_sim', 'supervisor', 'wpfcbf'} <= set(targets)
    for name, (module, function) in targets.items():
        path = ROOT / (module.replace('.', '/') + '.py')
        tree = ast.parse(path.read_text())
        assert any(isinstance(n, ast.FunctionDef) and n.name == function for n in tree.body), name
    # each ROS executable runs its node module's main through the entry point (stop handlers
    # first), from a script that says in one line when ROS 2 is missing
    from wpfcbf_ros.ros.entry import EXECUTABLES  # noqa: PLC0415 (no rclpy needed)
    for name in ('controller', 'unicycle_sim', 'supervisor'):
        assert targets[name] == ('wpfcbf_ros.cli.executables', name)
        node_module = ROOT / (EXECUTABLES[name].replace('.', '/') + '.py')
        tree = ast.parse(node_module.read_text())
        assert any(isinstance(n, ast.FunctionDef) and n.name == 'main' for n in tree.body), name


def test_data_files_install_every_launch_and_config_file():
    text = (ROOT / 'setup.py').read_text()
    assert "glob('launch/*.launch.py')" in text and "glob('config/*.yaml')" in text
    assert "glob('config/*.rviz')" in text
    assert "f'share/{PACKAGE}/launch'" in text and "f'share/{PACKAGE}/config'" in text
    assert sorted(p.name for p in (ROOT / 'launch').iterdir() if p.is_file()) == \
        ['case_study.launch.py', 'robot.launch.py']
    assert "glob('config/fleets/*.yaml')" in text and "f'share/{PACKAGE}/config/fleets'" in text
    assert all(p.suffix in ('.yaml', '.rviz') for p in (ROOT / 'config').iterdir()
               if p.is_file())
    assert [p.name for p in (ROOT / 'config').iterdir() if p.is_dir()] == ['fleets']
    assert all(p.suffix == '.yaml' for p in (ROOT / 'config' / 'fleets').iterdir())


def imported_packages(path):
    """Top-level names of the modules a file imports."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name.split('.')[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            yield node.module.split('.')[0]


def test_package_xml_declares_every_ros_package_imported():
    depends = {e.text for e in PACKAGE if e.tag.endswith('depend')}
    files = [*(ROOT / 'wpfcbf_ros' / 'ros').glob('*.py'), *(ROOT / 'launch').glob('*.py'),
             *(ROOT / 'test').glob('test_*.py')]
    for path in files:
        for top in imported_packages(path):
            if top in ROS_PACKAGES:
                assert ROS_PACKAGES[top] in depends, f'{path.name} imports {top}'


def test_only_the_ros_shells_import_ros():
    for path in (ROOT / 'wpfcbf_ros').rglob('*.py'):
        if path.parent.name != 'ros':
            assert not set(imported_packages(path)) & set(ROS_PACKAGES), path


@pytest.mark.parametrize('yaw', [0.0, 1.0, -2.5, 3.14159])
def test_planar_quaternion_round_trip(yaw):
    assert yaw_from_quaternion(*quaternion_from_yaw(yaw)) == pytest.approx(yaw)


def test_status_codec_round_trip():
    status = ControllerStatus(1.5, 'robot_1', 'stage1', -0.123456789012, 1e-4, 'fcbf_relaxed',
                              0.25, 3.2e-4, -1.0, 'why', 'detour')
    assert status_from_pairs(status_to_pairs(status), 1.5) == status
    with pytest.raises(ValueError, match='upsilon'):
        status_from_pairs([(k, v) for k, v in status_to_pairs(status) if k != 'upsilon'], 0.0)
    events = dict(events_to_pairs(FleetEvents(0.0, (('a', 'b'),), ('c',), (), 0.1)))
    assert events['collisions'] == 'a-b' and events['wall_violations'] == 'c'
    fleet = dict(fleet_status_to_pairs(FleetStatus(0.0, (('a', 'converged'),), True, ('b',),
                                                   (('b', 'a'),))))
    assert fleet == {'a': 'converged', 'all_converged': 'true', 'stalled': 'b',
                     'stale_neighbours': 'b:a'}


def test_read_only_parameters_cannot_change_at_run_time():
    logic = ControllerLogic({'robot_name': 'robot_1', 'neighbours': ['robot_2']})
    result = logic.set_parameters({'neighbours': ['robot_3']})
    assert not result.successful and 'read-only' in result.reason
    assert logic.set_parameters({'neighbours': ['robot_2'], 'stage': 'stage1'}).successful
    with pytest.raises(ParameterError, match='read-only'):
        logic.controller.set_parameters({'cmd_vel_stamped': True})
