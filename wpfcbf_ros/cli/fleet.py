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

"""``wpfcbf fleet``: a whole fleet, each node its own process over DDS (or all in one)."""

import argparse
import sys
from typing import Dict, List

from wpfcbf_ros.cli.case_study import (check_run_outputs, end_progress, open_bag,
                                       print_progress, warn_capacity, write_outputs)
from wpfcbf_ros.cli.checks import UsageError
from wpfcbf_ros.cli.dds_support import import_dds
from wpfcbf_ros.dds.faults import FaultPlan
from wpfcbf_ros.nodes import ControllerLogic, SimulatorLogic, SupervisorLogic
from wpfcbf_ros.nodes.logic import NodeLogic
from wpfcbf_ros.nodes.topics import CLOCK_TOPIC
from wpfcbf_ros.runs.config import (default_params_file, FleetConfig, load_fleet_config,
                                    write_described_parameters)
from wpfcbf_ros.runs.metrics import run_outcome
from wpfcbf_ros.runs.run import run_fleet

__all__ = ['check_faults', 'main']


def check_faults(config: FleetConfig, faults: Dict[str, List[str]], simulator: str,
                 supervisor: str) -> None:
    """
    Check every ``--inject NODE=RULE`` against the node's topics, before the fleet starts.

    ``simulator`` and ``supervisor`` are the keys of those two nodes; a robot's is its name.

    Raises
    ------
    UsageError
        NODE is not a node of the fleet, or RULE names a topic the node does not have.

    """
    logic: NodeLogic
    for key, rules in faults.items():
        if key == simulator:
            logic = SimulatorLogic(config.simulator)
        elif key == supervisor:
            logic = SupervisorLogic(config.supervisor)
        elif key in config.controllers:
            logic = ControllerLogic(config.controllers[key])
        else:
            raise UsageError(f'--inject {key}=...: {key} is not a node of this fleet (expected '
                             f'{simulator}, {supervisor} or one of {list(config.robots)})')
        subscribed = set(logic.subscriptions())
        if logic.params.get('use_sim_time', False):
            subscribed.add(CLOCK_TOPIC)
        try:
            FaultPlan.parse(rules).check(subscribed, logic.publications())
        except ValueError as exc:
            raise UsageError(f'--inject {key}=...: {exc}') from None


def main(args: argparse.Namespace) -> int:
    """Run the fleet; write metrics.json, trajectories.csv, the figure and the bag (--bag)."""
    params = args.params or default_params_file()
    config = load_fleet_config(params, fleet=args.fleet)
    faults: Dict[str, List[str]] = {}
    for key, rule in args.inject:
        faults.setdefault(key, []).append(rule)
    if faults and args.transport == 'inprocess':
        raise UsageError('--inject needs --transport dds')
    launcher = import_dds('fleet_launcher') if args.transport == 'dds' else None
    if launcher is not None:
        check_faults(config, faults, launcher.SIMULATOR, launcher.SUPERVISOR)
    check_run_outputs(args)
    warn_capacity(config)
    if launcher is not None and args.fleet is not None:
        (args.out / 'logs').mkdir(parents=True, exist_ok=True)
        params = write_described_parameters(params, args.fleet,
                                            args.out / 'logs' / 'fleet.params.yaml')
    bag = open_bag(args, config)
    try:
        if launcher is None:
            outcome = run_outcome(run_fleet(config, args.duration, progress=print_progress,
                                            listeners=[bag] if bag else []))
        else:
            print(f'fleet over DDS: parameters from {params}, node logs in {args.out / "logs"}')
            outcome = launcher.run_fleet_dds(params, args.out / 'logs', args.duration,
                                             loopback=args.loopback, faults=faults,
                                             progress=print_progress,
                                             listeners=[bag] if bag else []).outcome
    except Exception as exc:
        if launcher is None or not isinstance(exc, launcher.LaunchError):
            raise
        end_progress()
        print(f'wpfcbf fleet: error: {exc}', file=sys.stderr)
        return 1
    finally:
        if bag is not None:
            bag.close()
    end_progress()
    return write_outputs(outcome, args)
