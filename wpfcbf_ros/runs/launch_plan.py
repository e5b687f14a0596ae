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
The nodes of a fleet, without ROS: what ``case_study.launch.py`` starts, and with what.

One list serves every way of running a fleet (the controllers as a process per robot, or as one
fleet controller process). The launch file maps each :class:`NodeLaunch` to a
``launch_ros.actions.Node`` (``parameters=[params_file, values]``), the rclpy fleet test to a
process with ``--ros-args`` and a node-named parameter file (what launch_ros makes of a dict),
and :func:`wpfcbf_ros.runs.config.load_fleet_config` to the same resolution in process and over
DDS.

A fleet description (:mod:`wpfcbf_ros.params.fleet_description`) joins the parameter file as the
source after it (:func:`described`): its robots, initial poses and per-robot overrides win over
the file's, and the plan reads the robots from the result as from any file.
"""

from dataclasses import dataclass, replace
from pathlib import Path
import sys
from typing import Any, Dict, List, Optional, Sequence

import yaml

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.topics import controller_fqn
from wpfcbf_ros.params.fleet_description import FleetDescription
from wpfcbf_ros.params.schema import CONTROLLER, SIMULATOR
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.yaml_file import merge_sources, node_overrides, ParameterFile

__all__ = ['CONTROLLERS', 'MANAGED_SUFFIX', 'SIMULATOR_FQN', 'SUPERVISOR_FQN', 'NodeLaunch',
           'controller_values', 'described', 'fleet_nodes', 'managed_nodes',
           'pose_source_settings']

SIMULATOR_FQN = '/unicycle_sim'
SUPERVISOR_FQN = '/supervisor'
#: The two deployments of the controllers: a process per robot, or one for the fleet.
CONTROLLERS = ('per_robot', 'fleet')
#: What names the lifecycle (managed) twin of an executable: ``controller_managed``.
MANAGED_SUFFIX = '_managed'


@dataclass(frozen=True)
class NodeLaunch:
    """One node of the fleet: its executable, name, namespace and per-node parameter values."""

    executable: str
    name: str
    namespace: str
    #: Values given to this node over the parameter file (a launch_ros dict parameter).
    values: Dict[str, Any]
    #: Whether the node is a lifecycle node (``executable`` is then a ``*_managed`` one).
    managed: bool = False

    @property
    def fqn(self) -> str:
        """Return the node's fully qualified name."""
        return f'/{self.namespace}/{self.name}' if self.namespace else f'/{self.name}'

    def launch_values(self) -> Dict[str, Any]:
        """
        Return :attr:`values` as ``launch_ros`` takes them: without empty lists.

        launch_ros refuses an empty list, and rcl reads one as no value at all (it overrides
        nothing), so leaving it out means what passing it would mean: the parameter keeps the
        value the files give it, or its default (empty).
        """
        return {name: value for name, value in self.values.items()
                if not (isinstance(value, (list, tuple)) and not value)}

    def parameter_block(self) -> ParameterFile:
        """Return :attr:`values` as the node-named block launch_ros writes for a dict."""
        return {self.fqn: dict(self.values)}

    def command(self, params_file: Path, folder: Path) -> List[str]:
        """
        Return the command line that starts this node as ``launch_ros`` would.

        ``parameters=[params_file, values]`` becomes ``--params-file params_file`` and a params
        file of the values under the node's name, written into ``folder`` as launch_ros writes
        it (lists as tuples, hence ``!!python/tuple``; empty lists left out).
        """
        values = Path(folder) / f'{self.fqn.strip("/").replace("/", "_")}.params.yaml'
        launch = {name: tuple(v) if isinstance(v, list) else v
                  for name, v in self.launch_values().items()}
        values.write_text(yaml.dump({self.fqn: {'ros__parameters': launch}},
                                    default_flow_style=False))
        ns = ['-r', f'__ns:=/{self.namespace}'] if self.namespace else []
        return [sys.executable, '-m', 'wpfcbf_ros.ros', self.executable, '--ros-args',
                '-r', f'__node:={self.name}', *ns, '--params-file', str(params_file),
                '--params-file', str(values)]


def controller_values(robot: str, robots: List[str], use_sim_time: bool) -> Dict[str, Any]:
    """
    Return what a fleet's controller of ``robot`` is given besides the parameter file.

    Its ``robot_name``, its ``neighbours`` (every other robot of ``robots``), the order of
    ``/fleet/poses`` (``fleet_order``: ``robots``, the simulator's order) and ``use_sim_time``:
    the values of ``/<robot>/controller`` in either deployment.
    """
    return {'robot_name': robot, 'neighbours': [n for n in robots if n != robot],
            'fleet_order': list(robots), 'use_sim_time': use_sim_time}


def pose_source_settings(plan: Sequence[NodeLaunch], pose_source: str = '') -> ParameterFile:
    """
    Return what the launch line's ``pose_source`` sets, as parameter-file blocks.

    ``pose_source`` (empty: each node's from the parameter file) in a block of each
    ``/<robot>/controller`` the plan starts (in a process of its own or in the fleet
    controller's) and of the supervisor. A launch passes these after the parameter file and the
    fleet description, and node-named blocks, so they win over both: rcl takes a node's blocks
    in the order their names first appear, and a ``/**/controller`` block would lose to a
    robot's own.

    Raises
    ------
    ParameterError
        ``pose_source`` is not one of the parameter's choices.

    """
    if not pose_source:
        return {}
    validate_parameters(CONTROLLER, {'pose_source': pose_source})
    robots = next(spec for spec in plan if spec.fqn == SUPERVISOR_FQN).values['robots']
    return {**{controller_fqn(robot): {'pose_source': pose_source} for robot in robots},
            SUPERVISOR_FQN: {'pose_source': pose_source}}


def described(blocks: ParameterFile, description: Optional[FleetDescription],
              robots: Optional[int] = None) -> ParameterFile:
    """
    Return a parameter file's blocks with a fleet description after them (without one: as is).

    With ``robots``, the description's first N robots only (none of the others' overrides).

    Raises
    ------
    ParameterError
        ``robots`` is out of range for the description.

    """
    if description is None:
        return blocks
    if robots is not None:
        description = description.first(robots)
    return merge_sources([blocks, description.parameter_blocks()])


def fleet_nodes(blocks: ParameterFile, source: str, robots: Optional[int] = None,
                shutdown_on_converged: Optional[bool] = None,
                use_sim_time: bool = True, controllers: str = 'per_robot',
                simulator: bool = True, managed: bool = False) -> List[NodeLaunch]:
    """
    Return the simulator, the controllers and the supervisor of a fleet file.

    Robot names and initial poses are the simulator's ``robots`` and ``initial_poses``;
    ``robots`` keeps the first N. With ``controllers`` ``per_robot`` each robot's controller is
    a process, ``/<robot>/controller``, with :func:`controller_values`; with ``fleet`` one
    process, ``/fleet_controller`` with the ``robots``, runs the same controller nodes (it gives
    each those values). Controllers and supervisor run on the simulator's ``/clock`` when
    ``use_sim_time``. Without ``simulator`` there is no simulator node: the robots are real,
    their odometry comes from their bases (the simulator's parameters still name them).
    With ``managed`` every node is the lifecycle node of its executable's ``*_managed``
    twin (:func:`managed_nodes`).

    Raises
    ------
    ParameterError
        The file lists no robot, ``robots`` is out of range, or ``controllers`` is none of
        :data:`CONTROLLERS`.

    """
    if controllers not in CONTROLLERS:
        raise ParameterError('controllers', f'expected one of {"|".join(CONTROLLERS)}, got '
                                            f'{controllers!r}')
    sim = node_overrides(blocks, SIMULATOR_FQN, SIMULATOR, source)
    names = list(sim.get('robots', ()))
    if not names:
        raise ParameterError('robots', f'expected at least one robot in {source}')
    if robots is not None:
        if not 1 <= robots <= len(names):
            raise ParameterError('robots', f'expected 1 to {len(names)} robots for {source}, '
                                           f'got {robots}')
        names = names[:robots]
    poses = list(sim.get('initial_poses', ()))[:3 * len(names)]
    supervisor: Dict[str, Any] = {'robots': names, 'use_sim_time': use_sim_time}
    if shutdown_on_converged is not None:
        supervisor['shutdown_on_converged'] = shutdown_on_converged
    if controllers == 'fleet':
        control = [NodeLaunch('fleet_controller', 'fleet_controller', '',
                              {'robots': names, 'use_sim_time': use_sim_time})]
    else:
        control = [NodeLaunch('controller', 'controller', name,
                              controller_values(name, names, use_sim_time)) for name in names]
    sim_node = [NodeLaunch('unicycle_sim', 'unicycle_sim', '',
                           {'robots': names, 'initial_poses': poses})] if simulator else []
    nodes = [
        *sim_node,
        *control,
        NodeLaunch('supervisor', 'supervisor', '', supervisor),
    ]
    return managed_nodes(nodes) if managed else nodes


def managed_nodes(nodes: List[NodeLaunch]) -> List[NodeLaunch]:
    """Return ``nodes`` as lifecycle nodes: each run by its executable's ``*_managed`` twin."""
    return [replace(node, executable=f'{node.executable}{MANAGED_SUFFIX}', managed=True)
            for node in nodes]
