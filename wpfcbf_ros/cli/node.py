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

"""``wpfcbf node KIND --transport dds``: one node of a fleet as its own process."""

import argparse
from pathlib import Path
import sys

from wpfcbf_ros.cli.dds_support import import_dds
from wpfcbf_ros.dds.faults import parse_fault

__all__ = ['add_arguments', 'main']

KINDS = ('controller', 'unicycle_sim', 'supervisor')


def _fault(text: str) -> str:
    try:
        parse_fault(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the subcommand's options."""
    parser.add_argument('kind', choices=KINDS, help='which node to run')
    parser.add_argument('--transport', choices=('dds',), default='dds',
                        help='how the node talks to the others (default: dds)')
    parser.add_argument('--params', type=Path, default=None,
                        help='ROS 2 parameter file of the fleet (default: config/case_study.yaml)')
    parser.add_argument('--name', default=None,
                        help="the robot a controller drives (required for 'controller'); "
                             'for the other nodes, the name in their log lines')
    parser.add_argument('--loopback', action='store_true',
                        help='keep DDS discovery and data on 127.0.0.1')
    parser.add_argument('--inject', action='append', default=[], metavar='RULE', type=_fault,
                        help='fault on a published topic: drop:TOPIC:START:END or '
                             'delay:TOPIC:START:END:SECONDS (node clock, s); prefixed with '
                             'in: on a subscribed topic, at this node only; repeatable')
    parser.add_argument('--duration', type=float, default=None,
                        help='stop after this many seconds (default: run until signalled)')


def main(args: argparse.Namespace) -> int:
    """Run the node until SIGINT or SIGTERM."""
    if args.kind == 'controller' and not args.name:
        print("wpfcbf node: error: 'controller' needs --name ROBOT", file=sys.stderr)
        return 2
    node_process = import_dds('node_process')
    return node_process.run_node(args.kind, args.params, args.name, loopback=args.loopback,
                                 faults=args.inject, duration=args.duration)
