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
A fleet's parameters from one ROS 2 parameter file, resolved per node as ``ros2 launch`` does.

The nodes are those of :func:`wpfcbf_ros.runs.launch_plan.fleet_nodes`, the list that
``launch/case_study.launch.py`` starts: ``/unicycle_sim``, ``/supervisor`` and
``/<robot>/controller``. Each node takes the file, then its per-node values as a node-named
block after it, resolved with rcl's rule (:mod:`wpfcbf_ros.params.yaml_file`). A fleet
description, when given, comes between the two (:func:`~wpfcbf_ros.runs.launch_plan.described`):
what it says wins over the file, as under ``ros2 launch ... fleet:=FILE``.
"""

from dataclasses import dataclass
from pathlib import Path
import sys
from typing import Any, Dict, Optional, Tuple, Union

from wpfcbf_ros.control.controller import barrier_from_parameters
from wpfcbf_ros.core.analysis import capacity_warning
from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.nodes.topics import controller_fqn
from wpfcbf_ros.params.fleet_description import load_fleet_description, write_parameter_file
from wpfcbf_ros.params.schema import NODE_SCHEMAS
from wpfcbf_ros.params.validate import validate_parameters
from wpfcbf_ros.params.views import ControllerParameters
from wpfcbf_ros.params.yaml_file import (load_parameter_file, merge_sources, node_overrides,
                                         unknown_keys)
from wpfcbf_ros.runs.launch_plan import described, fleet_nodes, SIMULATOR_FQN, SUPERVISOR_FQN

__all__ = [
    'SIMULATOR_FQN',
    'SUPERVISOR_FQN',
    'FleetConfig',
    'default_params_file',
    'load_fleet_config',
    'write_described_parameters',
]


def default_params_file(name: str = 'case_study.yaml') -> Path:
    """
    Locate a config file shipped with the package.

    Looks in the source checkout (``config/``), then in the install prefix's
    ``share/wpfcbf_ros/config`` (pip and colcon install it there).
    """
    here = Path(__file__).resolve()
    candidates = [here.parents[2] / 'config' / name,
                  Path(sys.prefix) / 'share' / 'wpfcbf_ros' / 'config' / name]
    for parent in here.parents:
        candidates.append(parent / 'share' / 'wpfcbf_ros' / 'config' / name)
    for path in candidates:
        if path.is_file():
            return path
    raise FileNotFoundError(f'config file {name} not found in {[str(c) for c in candidates[:2]]}')


@dataclass(frozen=True)
class FleetConfig:
    """Validated parameters of every node of a fleet run."""

    source: str
    simulator: Dict[str, Any]
    supervisor: Dict[str, Any]
    controllers: Dict[str, Dict[str, Any]]

    @property
    def robots(self) -> Tuple[str, ...]:
        """Return the robot names, in order."""
        return tuple(self.simulator['robots'])

    def capacity_warning(self, robots: Optional[int] = None) -> str:
        """Return the warning when ``robots`` (default: this fleet's) exceed what G holds."""
        p = ControllerParameters.from_values(next(iter(self.controllers.values())))
        return capacity_warning(barrier_from_parameters(p.barrier), p.safety.distance, p.nid.l,
                                len(self.robots) if robots is None else robots)


def load_fleet_config(path: Optional[Union[str, Path]] = None,
                      robots: Optional[int] = None,
                      fleet: Optional[Union[str, Path]] = None) -> FleetConfig:
    """
    Read and validate a fleet parameter file; ``robots`` keeps the first N robots only.

    ``fleet`` is a fleet description (:mod:`wpfcbf_ros.params.fleet_description`): the robots,
    their initial poses and their overrides then come from it; without it, from the file.

    Raises
    ------
    ParameterError
        Naming the parameter (and the block) that is unknown, of the wrong type or invalid, or
        the field of the description.

    """
    path = Path(path) if path is not None else default_params_file()
    description = load_fleet_description(fleet) if fleet is not None else None
    blocks = described(load_parameter_file(path), description, robots)
    source = str(path) if fleet is None else f'{path} with {fleet}'
    nodes = fleet_nodes(blocks, source, robots)
    values = {}
    for node in nodes:
        schema = NODE_SCHEMAS[node.executable]
        resolved = node_overrides(merge_sources([blocks, node.parameter_block()]), node.fqn,
                                  schema, source)
        values[node.fqn] = validate_parameters(schema, resolved)
    stray = unknown_keys(blocks, [(n.fqn, NODE_SCHEMAS[n.executable]) for n in nodes])
    if stray:
        name, block = sorted(stray.items())[0]
        raise ParameterError(name, f'unknown parameter: no node declares it (in {source}, '
                                   f'block {block})')
    names = values[SIMULATOR_FQN]['robots']
    return FleetConfig(source, values[SIMULATOR_FQN], values[SUPERVISOR_FQN],
                       {name: values[controller_fqn(name)] for name in names})


def write_described_parameters(path: Optional[Union[str, Path]], fleet: Union[str, Path],
                               out: Union[str, Path]) -> Path:
    """
    Write a parameter file and a fleet description as one parameter file ``out``; return it.

    For what takes a single parameter file (the DDS nodes): the same values as
    :func:`load_fleet_config` with ``fleet`` resolves (the description's topic remappings are for
    ROS 2 launches and are not written).

    Raises
    ------
    ParameterError
        The file or the description is invalid.

    """
    path = Path(path) if path is not None else default_params_file()
    load_fleet_config(path, fleet=fleet)
    blocks = described(load_parameter_file(path), load_fleet_description(fleet))
    return write_parameter_file(blocks, out, [f'{path} with the fleet description {fleet}'])
