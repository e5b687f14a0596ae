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
Our reader of parameter files and ``-p`` rules against rcl's own, through rclpy.

Each case is a command line of parameter files and rules. rcl either refuses it (rclpy's
``init`` raises) or gives each node its overrides; our reader must refuse the same command
lines and give every node the same values, types included.
"""

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from ros_support import rclpy_overrides, require_launch, require_rclpy
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.rcl_yaml import UNSET
from wpfcbf_ros.params.ros_arguments import parameter_table

require_rclpy()

CONFIG = Path(__file__).resolve().parents[1] / 'config'
NODES = ('/robot_1/controller', '/robot_2/controller', '/supervisor', '/unicycle_sim',
         '/a/b/c/controller', '/controller')

#: Parameter texts, each as rcl reads it or refuses it.
FILES = {
    'launch_ros dict (python/tuple lists)': '''
        /robot_1/controller:
          ros__parameters:
            neighbours: !!python/tuple
            - robot_2
            - robot_3
            rate_hz: 30.0
            robot_name: robot_1
            use_sim_time: true
        ''',
    'scalars typed by their text': '''
        /**:
          ros__parameters:
            yes_: yes
            on_: On
            y_: y
            n_: N
            off_: OFF
            hex: 0x1f
            octal: 010
            eight: 08
            exp: 1e3
            dot: .5
            plus: +4
            inf: -.inf
            nan: .NaN
            nullish: null
            tilde: ~
            under: 1_000
            date: 2026-01-01
            quoted_int: '3'
            quoted_bool: "true"
            str_tag: !!str 12
            float_tag: !!float 3
            words: hello world
            big: 99999999999999999999
            tiny: 1e-400
        ''',
    'arrays': '''
        /**:
          ros__parameters:
            ints: [1, 2, 3]
            doubles: [1.0, 2.5]
            strings: [a, '1', b]
            bools: [true, no, on]
            flow_tuple: !!python/tuple [p, q]
        ''',
    'refused: y is a bool, in a list of strings': '''
        /**:
          ros__parameters: {axes: [x, y]}
        ''',
    'nested namespaces and parameter groups': '''
        robot_1:
          controller:
            ros__parameters:
              barrier:
                kappa: 1.5
                sigma:
                  one: 0.7
              fcbf.gamma: 2.0
          other:
            ros__parameters: {x: 1}
        /**:
          ros__parameters: {barrier: {p: 4}}
        ''',
    'same key twice: rclpy reads bool before double, double before string': '''
        /**:
          ros__parameters:
            a: 1.0
            a: true
            b: true
            b: 2.0
            c: 1
            c: 2
            d: text
            d: 3.5
        ''',
    'an empty list names a parameter without a value': '''
        /**:
          ros__parameters:
            neighbours: []
            kept: [1, 2]
            kept: []
        ''',
    'spellings of one node are separate keys, in order': '''
        /robot_1/controller:
          ros__parameters: {rate_hz: 1.0}
        /**:
          ros__parameters: {rate_hz: 2.0}
        robot_1/controller:
          ros__parameters: {rate_hz: 3.0}
        ''',
    'wildcards': '''
        /*/controller:
          ros__parameters: {w: 1}
        /**/controller:
          ros__parameters: {w: 2, v: 1}
        '**':
          ros__parameters: {u: 1}
        /*:
          ros__parameters: {t: 1}
        ''',
    'a renamed entry beside the original': '''
        /**:
          ros__parameters:
            a.b: 1
            a:
              b: 2
        ''',
    'documents and anchors': '''
        ---
        /**:
          ros__parameters: {x: &one 1, y: 2}
        ...
        ''',
    'a key that only starts with ros__parameters': '''
        /supervisor:
          ros__parameters_extra: {eps1: 3.0}
        ''',
    'empty file': '',
    'refused: an alias': '''
        /**:
          ros__parameters: {x: &one 1, y: *one}
        ''',
    'refused: mixed types in a sequence': '''
        /**:
          ros__parameters: {x: [1, 2.0]}
        ''',
    'refused: an empty value': '''
        /**:
          ros__parameters:
            x:
        ''',
    'refused: a value before ros__parameters': '''
        /**:
          x: 1
        ''',
    'refused: an empty mapping closes the parameter level': '''
        /**:
          ros__parameters:
            c: {}
            d: 3
        ''',
    'refused: repeated slash': '''
        /robot_1//controller:
          ros__parameters: {x: 1}
        ''',
    'refused: a node name starting with a digit': '''
        /robot_1/1controller:
          ros__parameters: {x: 1}
        ''',
    'refused: a partial wildcard': '''
        /robot_*/controller:
          ros__parameters: {x: 1}
        ''',
    'refused: ros__parameters with no node': '''
        ros__parameters: {x: 1}
        ''',
    'refused: not YAML': '''
        /**:
          ros__parameters: {x: [1, 2}
        ''',
    'refused: a sequence as a node': '''
        - /**
        ''',
}

#: Command lines: files of FILES by name, and -p rules, in order.
COMMAND_LINES = {
    '-p before a file: the file overwrites it': (['-p', 'rate_hz:=5.0', 'FILE:launch'],),
    '-p after a file: it overwrites the file': (['FILE:launch', '-p', 'rate_hz:=5.0'],),
    '-p types and arrays': (['-p', 'a:=[1, 2]', '-p', 'b:=yes', '-p', 'c:="7"',
                             '-p', 'd:=0x10', '-p', 'e:=[a, b]'],),
    '-p with a node prefix': (['-p', 'supervisor:eps1:=4.0', '-p', 'controller:x:=1'],),
    'two files in order': (['FILE:same', 'FILE:wild'],),
    'refused: -p with a mapping': (['-p', 'a:={b: 1}'],),
    'refused: -p with mixed types': (['-p', 'a:=[1, 2.5]'],),
    'refused: -p with an empty value': (['-p', 'a:='],),
}
_FILE_ALIASES = {'launch': 'launch_ros dict (python/tuple lists)',
                 'same': 'same key twice: rclpy reads bool before double, double before string',
                 'wild': 'wildcards'}


def _argv(tmp_path, items):
    argv = ['probe', '--ros-args']
    for i, item in enumerate(items):
        if item.startswith('FILE:'):
            path = tmp_path / f'f{i}.yaml'
            path.write_text(textwrap.dedent(FILES[_FILE_ALIASES[item[5:]]]))
            argv += ['--params-file', str(path)]
        else:
            argv.append(item)
    return argv


def _same(ours, theirs):
    if isinstance(theirs, float) and math.isnan(theirs):
        return isinstance(ours, float) and math.isnan(ours)
    if theirs is None:
        return ours is UNSET
    return type(ours) is type(theirs) and ours == theirs


def _compare(case, argv):
    theirs = rclpy_overrides(argv, NODES)
    assert (theirs is None) == case.startswith('refused'), 'rcl decided otherwise'
    if theirs is None:
        with pytest.raises(ParameterError):
            parameter_table(argv)
        return
    table = parameter_table(argv)
    for fqn in NODES:
        mine = table.for_node(fqn)
        assert set(mine) == set(theirs[fqn]), fqn
        for name, value in theirs[fqn].items():
            assert _same(mine[name], value), (fqn, name, mine[name], value)


@pytest.mark.parametrize('case', list(FILES))
def test_a_parameter_file_reads_as_rcl_reads_it(tmp_path, case):
    path = tmp_path / 'params.yaml'
    path.write_text(textwrap.dedent(FILES[case]))
    _compare(case, ['probe', '--ros-args', '--params-file', str(path)])


@pytest.mark.parametrize('case', list(COMMAND_LINES))
def test_a_command_line_reads_as_rcl_reads_it(tmp_path, case):
    _compare(case, _argv(tmp_path, COMMAND_LINES[case][0]))


#: Values of every kind launch_ros takes, as a launch file's ``parameters=[{...}]`` dict.
LAUNCH_VALUES = {
    'neighbours': ['robot_2', 'robot_3'], 'initial_poses': [0.78, -0.56, -1.54, 1e-7, -2.5e3],
    'rate_hz': 30.0, 'barrier': {'p': 4, 'kappa': 1.22}, 'arena.enabled': True,
    'robot_name': 'robot_1', 'looks_like_a_number': '1.5', 'looks_like_a_bool': 'yes',
    'empty_string': '', 'with_colon': 'a: b', 'big': 2 ** 40, 'negative': -3, 'nan': math.nan,
    'flags': [True, False], 'counts': [1, 2, 3],
}

#: Writes its command line (what launch_ros passes) to the file named by its first argument.
_DUMP_ARGV = 'import json, sys; json.dump(sys.argv[2:], open(sys.argv[1], "w"))'


@pytest.mark.parametrize('namespace, name', [('/robot_1', 'controller'), ('/', 'supervisor')])
def test_the_files_launch_ros_writes_read_as_rcl_reads_them(tmp_path, namespace, name):
    require_launch()
    from launch import LaunchDescription, LaunchService  # noqa: PLC0415
    from launch_ros.actions import Node  # noqa: PLC0415

    out = tmp_path / 'argv.json'
    node = Node(executable=sys.executable, arguments=['-c', _DUMP_ARGV, str(out)],
                name=name, namespace=namespace, parameters=[LAUNCH_VALUES], output='log')
    service = LaunchService(argv=[])
    service.include_launch_description(LaunchDescription([node]))
    assert service.run() == 0
    argv = ['probe', *json.loads(out.read_text())]
    assert '--params-file' in argv, argv
    fqn = f'{namespace.rstrip("/")}/{name}'
    theirs = rclpy_overrides(argv, [fqn])[fqn]
    mine = parameter_table(argv).for_node(fqn)
    assert set(mine) == set(theirs) and len(theirs) >= len(LAUNCH_VALUES)
    for key, value in theirs.items():
        assert _same(mine[key], value), (key, mine[key], value)


#: Reads the case study's parameter file with an audit hook that reports any child process.
_AUDIT_PARSE = '''
import sys
spawned = []
sys.addaudithook(lambda event, args: spawned.append(event)
                 if event in ('subprocess.Popen', 'os.posix_spawn', 'os.fork') else None)
from wpfcbf_ros.runs.config import load_fleet_config
config = load_fleet_config(sys.argv[1])
assert config.robots, 'no robots read'
print(spawned)
'''


def test_reading_a_parameter_file_starts_no_process():
    # A node started by the launcher must not fork while it reads its parameters: the file's
    # numbers are C's strtoll and strtod, looked up without ctypes.util.find_library (ldconfig).
    out = subprocess.run([sys.executable, '-c', _AUDIT_PARSE, str(CONFIG / 'case_study.yaml')],
                         capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.strip() == '[]', out.stdout
