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
A fleet description: which robots, where each starts, and how each one differs.

One YAML file names the robots of a fleet, in order, each with its initial pose and, where it
differs from the rest, its own controller parameters and the topics of its base::

    cmd_vel_stamped: false            # optional, for every robot and the simulator
    robots:
      - name: robot_1
        initial_pose: [0.78, -0.56, -1.54]     # x, y, theta (m, m, rad)
      - name: robot_2
        initial_pose: [0.83, 0.35, -0.35]
        overrides: {safety.gamma: 3.0}          # this robot's controller only
        odom_topic: odometry/filtered           # relative: under /robot_2/
        cmd_vel_topic: diff_drive_controller/cmd_vel

The description is read here and nowhere else. It reaches the nodes as ROS 2 parameters
(:meth:`FleetDescription.parameter_blocks`: the simulator's ``robots`` and ``initial_poses``,
from which the launch plan takes every node's robots, and each robot's ``overrides`` under
``/<robot>/controller``), placed after the parameter file, so that what the description gives
wins over the file; and as topic remappings (:meth:`FleetDescription.remappings`), given to
every node. Everything else comes from the parameter file.
"""

from dataclasses import dataclass
import math
from pathlib import Path
import re
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import yaml

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.params.rcl_yaml import UNSET
from wpfcbf_ros.params.schema import CONTROLLER
from wpfcbf_ros.params.validate import check_value
from wpfcbf_ros.params.yaml_file import ParameterFile

__all__ = ['FLEET_FIELDS', 'ROBOT_FIELDS', 'Field', 'FleetDescription', 'RobotDescription',
           'load_fleet_description', 'markdown_table', 'parse_fleet_description',
           'write_parameter_file']


@dataclass(frozen=True)
class Field:
    """One field of the description: its name, YAML type, whether it is needed, its meaning."""

    name: str
    type: str
    required: bool
    description: str


#: The top-level fields of a description.
FLEET_FIELDS = (
    Field('robots', 'list of robots', True, 'the robots of the fleet, in order (at least one)'),
    Field('cmd_vel_stamped', 'bool', False,
          'commands as geometry_msgs/TwistStamped (Jazzy\'s diff_drive_controller) for every '
          'controller and the simulator; absent: as the parameter file says'),
)
#: The fields of one robot.
ROBOT_FIELDS = (
    Field('name', 'string', True, 'the robot\'s name: its namespace, so a ROS name token '
          '(letters, digits, underscores, not starting with a digit); unique'),
    Field('initial_pose', '[x, y, theta]', True,
          'where the simulator starts the robot (m, m, rad); with sim:=false the robot is where '
          'it is, and the pose is used only by the Robotarium export'),
    Field('overrides', 'mapping', False,
          'controller parameters of this robot only, by their names (`safety.gamma: 3.0`); '
          'they win over the parameter file. Not robot_name, neighbours, fleet_order, '
          'use_sim_time or cmd_vel_stamped, which the launch and the top level set'),
    Field('odom_topic', 'topic name', False,
          'where the robot\'s odometry is published (default `odom`, i.e. /<name>/odom); a '
          'relative name is under /<name>/. Every node that reads the robot\'s odometry is '
          'remapped to it'),
    Field('cmd_vel_topic', 'topic name', False,
          'where the robot\'s base takes velocity commands (default `cmd_vel`); relative '
          'names are under /<name>/'),
)

#: Controller parameters a description may not override: the launch and the top level set them.
_NOT_OVERRIDDEN = ('robot_name', 'neighbours', 'fleet_order', 'use_sim_time', 'cmd_vel_stamped')
_NAME = re.compile(r'[A-Za-z_][A-Za-z0-9_]*$')
_TOPIC = re.compile(r'~?/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')


@dataclass(frozen=True)
class RobotDescription:
    """One robot of a description; topics are absolute (``/robot_1/odom``)."""

    name: str
    initial_pose: Tuple[float, float, float]
    overrides: Mapping[str, Any]
    odom_topic: str
    cmd_vel_topic: str


@dataclass(frozen=True)
class FleetDescription:
    """A validated fleet description (see the module's description)."""

    source: str
    robots: Tuple[RobotDescription, ...]
    cmd_vel_stamped: Optional[bool] = None

    @property
    def names(self) -> List[str]:
        """Return the robot names, in order."""
        return [r.name for r in self.robots]

    def parameter_blocks(self) -> Dict[str, Dict[str, Any]]:
        """
        Return what the description sets, as the blocks of a ROS 2 parameter file.

        ``/unicycle_sim`` gets ``robots`` and the flat ``initial_poses`` (the launch plan gives
        the other nodes their robots from these), ``/supervisor`` the ``robots``, and each
        robot with ``overrides`` a block ``/<robot>/controller`` of them; ``cmd_vel_stamped``,
        when given, goes to the simulator and to every controller.
        """
        names = self.names
        poses = [value for r in self.robots for value in r.initial_pose]
        stamped = {} if self.cmd_vel_stamped is None \
            else {'cmd_vel_stamped': self.cmd_vel_stamped}
        blocks: Dict[str, Dict[str, Any]] = {
            '/unicycle_sim': {'robots': names, 'initial_poses': poses, **stamped},
            '/supervisor': {'robots': names},
        }
        for robot in self.robots:
            values = {**robot.overrides, **stamped}
            if values:
                blocks[f'/{robot.name}/controller'] = values
        return blocks

    def remappings(self) -> List[Tuple[str, str]]:
        """Return the rules that remap every node to the bases' topics, default name first."""
        rules = []
        for r in self.robots:
            for default, topic in ((f'/{r.name}/odom', r.odom_topic),
                                   (f'/{r.name}/cmd_vel', r.cmd_vel_topic)):
                if topic != default:
                    rules.append((default, topic))
        return rules

    def first(self, count: int) -> 'FleetDescription':
        """
        Return the description of the first ``count`` robots.

        Raises
        ------
        ParameterError
            ``count`` is not between 1 and the number of robots.

        """
        if not 1 <= count <= len(self.robots):
            raise ParameterError('robots', f'expected 1 to {len(self.robots)} robots for '
                                           f'{self.source}, got {count}')
        return FleetDescription(self.source, self.robots[:count], self.cmd_vel_stamped)


def _where(source: str) -> str:
    return f' (in {source})'


def _topic(value: Any, robot: str, field: str, default: str, source: str) -> str:
    if value is None:
        value = default
    if not isinstance(value, str) or not _TOPIC.match(value) or value.startswith('~'):
        raise ParameterError(field, f'expected a topic name such as {default} or /{robot}/'
                                    f'{default}, got {value!r}{_where(source)}')
    return value if value.startswith('/') else f'/{robot}/{value}'


def _pose(value: Any, field: str, source: str) -> Tuple[float, float, float]:
    numbers = isinstance(value, (list, tuple)) and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not numbers or len(value) != 3 or not all(math.isfinite(v) for v in value):
        raise ParameterError(field, f'expected [x, y, theta], three finite numbers, got '
                                    f'{value!r}{_where(source)}')
    x, y, theta = (float(v) for v in value)
    return x, y, theta


def _overrides(value: Any, field: str, source: str) -> Dict[str, Any]:
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ParameterError(field, f'expected a mapping of controller parameters, got '
                                    f'{value!r}{_where(source)}')
    out = {}
    for name, raw in value.items():
        spec = CONTROLLER.get(name) if isinstance(name, str) else None
        if spec is None:
            raise ParameterError(f'{field}.{name}', f'not a controller parameter{_where(source)}')
        if name in _NOT_OVERRIDDEN:
            raise ParameterError(f'{field}.{name}', f'set by the launch or the top level, not '
                                                    f'per robot{_where(source)}')
        # a description is not read by rcl: 3 means 3.0 for a double
        number = spec.type == 'double' and isinstance(raw, int) and not isinstance(raw, bool)
        try:
            out[name] = check_value(spec, float(raw) if number else raw, strict=True)
        except ParameterError as exc:
            raise ParameterError(f'{field}.{name}', f'{exc.reason}{_where(source)}') from None
    return out


def _robot(index: int, entry: Any, source: str) -> RobotDescription:
    field = f'robots[{index}]'
    if not isinstance(entry, dict):
        raise ParameterError(field, f'expected a mapping with name and initial_pose, got '
                                    f'{entry!r}{_where(source)}')
    known = {f.name for f in ROBOT_FIELDS}
    for key in entry:
        if key not in known:
            raise ParameterError(f'{field}.{key}', f'unknown field (expected '
                                                   f'{", ".join(sorted(known))}){_where(source)}')
    for f in ROBOT_FIELDS:
        if f.required and f.name not in entry:
            raise ParameterError(f'{field}.{f.name}', f'missing{_where(source)}')
    name = entry['name']
    if not isinstance(name, str) or not _NAME.match(name):
        raise ParameterError(f'{field}.name', f'expected a ROS name token (robot_1), got '
                                              f'{name!r}{_where(source)}')
    return RobotDescription(
        name=name,
        initial_pose=_pose(entry['initial_pose'], f'{field}.initial_pose', source),
        overrides=_overrides(entry.get('overrides'), f'{field}.overrides', source),
        odom_topic=_topic(entry.get('odom_topic'), name, f'{field}.odom_topic', 'odom', source),
        cmd_vel_topic=_topic(entry.get('cmd_vel_topic'), name, f'{field}.cmd_vel_topic',
                             'cmd_vel', source))


def parse_fleet_description(data: Any, source: str) -> FleetDescription:
    """
    Validate a description read from YAML (``data``); ``source`` names it in errors.

    Raises
    ------
    ParameterError
        Naming the field (``robots[2].initial_pose``) and what is wrong with it, on one line.

    """
    if not isinstance(data, dict):
        raise ParameterError(source, 'expected a fleet description: a mapping with robots')
    known = {f.name for f in FLEET_FIELDS}
    for key in data:
        if key not in known:
            raise ParameterError(str(key), f'unknown field (expected '
                                           f'{", ".join(sorted(known))}){_where(source)}')
    entries = data.get('robots')
    if not isinstance(entries, list) or not entries:
        raise ParameterError('robots', f'expected a list of at least one robot, got '
                                       f'{entries!r}{_where(source)}')
    stamped = data.get('cmd_vel_stamped')
    if stamped is not None and not isinstance(stamped, bool):
        raise ParameterError('cmd_vel_stamped', f'expected true or false, got '
                                                f'{stamped!r}{_where(source)}')
    robots = tuple(_robot(k, entry, source) for k, entry in enumerate(entries))
    seen: Dict[str, int] = {}
    for k, robot in enumerate(robots):
        if robot.name in seen:
            raise ParameterError(f'robots[{k}].name', f'{robot.name} is also robots'
                                                      f'[{seen[robot.name]}]{_where(source)}')
        seen[robot.name] = k
    topics: Dict[str, str] = {}
    for robot in robots:
        for topic in (robot.odom_topic, robot.cmd_vel_topic):
            if topic in topics:
                raise ParameterError(f'{robot.name}', f'topic {topic} is also used by '
                                                      f'{topics[topic]}{_where(source)}')
            topics[topic] = robot.name
    return FleetDescription(source, robots, stamped)


def load_fleet_description(path: Union[str, Path]) -> FleetDescription:
    """
    Read and validate a fleet description file.

    Raises
    ------
    ParameterError
        The file cannot be read, is not YAML, or a field is wrong (the message names it).

    """
    source = str(path)
    try:
        text = Path(path).read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParameterError(source, f'cannot read the fleet description: {exc}') from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        line = f' at line {mark.line + 1}' if mark is not None else ''
        raise ParameterError(source, f'not YAML{line}: '
                                     f'{getattr(exc, "problem", None) or exc}') from None
    return parse_fleet_description(data, source)


class _Dumper(yaml.SafeDumper):
    """Mappings as blocks, lists on one line, no aliases (rcl refuses them)."""

    def ignore_aliases(self, data: Any) -> bool:
        """Write every value out, even one that appears twice."""
        return True


_Dumper.add_representer(
    list, lambda dumper, data: dumper.represent_sequence('tag:yaml.org,2002:seq', data,
                                                         flow_style=True))
_Dumper.add_representer(
    tuple, lambda dumper, data: dumper.represent_sequence('tag:yaml.org,2002:seq', list(data),
                                                          flow_style=True))
_Dumper.add_representer(type(UNSET), lambda dumper, data: dumper.represent_sequence(
    'tag:yaml.org,2002:seq', [], flow_style=True))


def write_parameter_file(blocks: ParameterFile, path: Union[str, Path],
                         header: Sequence[str] = ()) -> Path:
    """Write ``blocks`` (node key -> values) as a ROS 2 parameter file; return its path."""
    tree = {key: {'ros__parameters': dict(values)} for key, values in blocks.items()}
    comment = ''.join(f'# {line}\n' for line in header)
    Path(path).write_text(comment + yaml.dump(tree, Dumper=_Dumper, sort_keys=False))
    return Path(path)


def markdown_table(fields: Sequence[Field]) -> str:
    """Return a Markdown table of description fields: name, type, required, meaning."""
    lines = ['| field | type | required | description |', '| --- | --- | --- | --- |']
    for f in fields:
        lines.append(f'| `{f.name}` | {f.type} | {"yes" if f.required else "no"} | '
                     f'{f.description.replace("|", "/")} |')
    return '\n'.join(lines)
