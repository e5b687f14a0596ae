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

"""The ``wpfcbf`` command."""

import argparse
import sys
from typing import List, Optional

from wpfcbf_ros.cli import (bench, campaign, case_study, fleet, node, report, robotarium, size_g,
                            soak)
from wpfcbf_ros.errors import BagError, ParameterError
from wpfcbf_ros.optional import MissingDependencyError

__all__ = ['main']

#: Each subcommand: its name, the module with ``add_arguments`` and ``main``, its help.
SUBCOMMANDS = (
    ('case-study', case_study, "run the paper's six-robot case study"),
    ('bench', bench, 'benchmark the controller and the fleet step'),
    ('campaign', campaign, 'run random layouts headless'),
    ('node', node, 'run one node as its own process (over DDS)'),
    ('fleet', fleet, 'run a fleet, one process per node over DDS'),
    ('robotarium', robotarium, 'export a Robotarium submission folder, or run one in rps'),
    ('report', report, 'metrics, trajectories and figures from a rosbag2 bag'),
    ('soak', soak, 'run the DDS fleet through random faults for minutes, and check it'),
    ('size-g', size_g, 'propose sigma1, sigma2 (and the arena) for G to hold N robots'),
)


def build_parser() -> argparse.ArgumentParser:
    """Return the parser of ``wpfcbf`` and its subcommands."""
    parser = argparse.ArgumentParser(
        prog='wpfcbf', description='Weighted polar finite-time CBF fleets, without ROS.')
    sub = parser.add_subparsers(dest='command', required=True)
    for name, module, text in SUBCOMMANDS:
        command = sub.add_parser(name, help=text)
        module.add_arguments(command)
        command.set_defaults(run=module.main)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    """Run ``wpfcbf``; a bad parameter or bag stops with a message naming it (exit code 2)."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except (ParameterError, MissingDependencyError, BagError) as exc:
        print(f'wpfcbf: error: {exc}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
