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
from typing import Dict, List, Tuple

from wpfcbf_ros.cli.case_study import (add_run_arguments, open_bag, print_progress,
                                       warn_capacity, write_outputs)
from wpfcbf_ros.cli.dds_support import import_dds
from wpfcbf_ros.dds.faults import parse_fault
from wpfcbf_ros.runs.config import default_params_file, load_fleet_config
from wpfcbf_ros.runs.metrics import run_outcome
from wpfcbf_ros.runs.run import run_fleet

__all__ = ['add_arguments', 'main']


def _node_fault(text: str) -> Tuple[str, str]:
    key, sep, rule = text.partition('=')
    if not sep or not key:
        raise argparse.ArgumentTypeError(f'{text!r}: expected NODE=RULE, as '
                                         f'unicycle_sim=drop:/robot_2/odom:3:6')
    try:
        parse_fault(rule)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return key, rule


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the subcommand's options."""
    parser.add_argument('--transport', choices=('dds', 'inprocess'), default='dds',
                        help='dds: one process per node over Cyclone DDS (default); '
                             'inprocess: every node in this process, on simulated time')
    add_run_arguments(parser, 'out/fleet', '; node logs in OUT/logs')
    parser.add_argument('--loopback', action='store_true',
                        help='keep DDS discovery and data on 127.0.0.1')
    parser.add_argument('--inject', action='append', default=[], metavar='NODE=RULE',
                        type=_node_fault,
                        help='fault on what NODE (unicycle_sim, supervisor or a robot) '
                             'publishes, or with in: receives, as in wpfcbf node --inject; '
                             'repeatable')


def main(args: argparse.Namespace) -> int:
    """Run the fleet; write metrics.json, trajectories.csv, the figure and the bag (--bag)."""
    params = args.params or default_params_file()
    warn_capacity(load_fleet_config(params))
    if args.transport == 'inprocess':
        if args.inject:
            print('wpfcbf fleet: error: --inject needs --transport dds', file=sys.stderr)
            return 2
        config = load_fleet_config(params)
        bag = open_bag(args, config)
        try:
            outcome = run_outcome(run_fleet(config, args.duration, progress=print_progress,
                                            listeners=[bag] if bag else []))
        finally:
            if bag is not None:
                bag.close()
    else:
        launcher = import_dds('fleet_launcher')
        faults: Dict[str, List[str]] = {}
        for key, rule in args.inject:
            faults.setdefault(key, []).append(rule)
        print(f'fleet over DDS: parameters from {params}, node logs in {args.out / "logs"}')
        bag = open_bag(args, load_fleet_config(params))
        try:
            outcome = launcher.run_fleet_dds(params, args.out / 'logs', args.duration,
                                             loopback=args.loopback, faults=faults,
                                             progress=print_progress,
                                             listeners=[bag] if bag else []).outcome
        except launcher.LaunchError as exc:
            print(f'\nwpfcbf fleet: error: {exc}', file=sys.stderr)
            return 1
        finally:
            if bag is not None:
                bag.close()
    sys.stderr.write('\n')
    return write_outputs(outcome, args)
