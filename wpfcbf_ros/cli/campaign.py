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

"""``wpfcbf campaign``: random layouts run headless, to see how often the fleet arrives."""

import argparse
import json
from pathlib import Path
import sys

from wpfcbf_ros.fleet.campaign import run_campaign
from wpfcbf_ros.fleet.config import load_fleet_config

__all__ = ['add_arguments', 'main']


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the subcommand's options."""
    parser.add_argument('--robots', type=int, required=True, help='robots per layout')
    parser.add_argument('--layouts', type=int, required=True, help='number of random layouts')
    parser.add_argument('--seed', type=int, default=0, help='layout k is drawn from [seed, k]')
    parser.add_argument('--duration', type=float, default=300.0,
                        help='simulated seconds per layout at most (default: 300)')
    parser.add_argument('--resolution', choices=('on', 'off'), default='on',
                        help='deadlock.resolution of every controller (default: on)')
    parser.add_argument('--params', type=Path, default=None,
                        help='ROS 2 parameter file (default: config/case_study.yaml)')
    parser.add_argument('--out', type=Path, default=None, help='folder for campaign.json')


def main(args: argparse.Namespace) -> int:
    """Run the campaign, print a table, write campaign.json with --out."""
    if args.robots < 1 or args.layouts < 1:
        print('wpfcbf: error: --robots and --layouts must be at least 1', file=sys.stderr)
        return 2
    config = load_fleet_config(args.params)

    def progress(done, total, result):
        sys.stderr.write(f'\r  layout {done}/{total}: '
                         f'{"arrived" if result.all_converged else "did not arrive"}   ')
        sys.stderr.flush()
    summary = run_campaign(config, args.robots, args.layouts, args.seed, args.duration,
                           args.resolution == 'on', progress)
    sys.stderr.write('\n')
    t = summary['converge_time']

    def fmt(value):
        return '-' if value is None else f'{value:.1f}'
    print(f'{"robots":>6} {"layouts":>7} {"resolution":>10} {"arrived":>8} {"median_s":>9} '
          f'{"p95_s":>7} {"max_s":>7} {"collisions":>10} {"walls":>6} {"heading/bound":>13}')
    print(f'{summary["robots"]:>6} {summary["layouts"]:>7} {summary["resolution"]:>10} '
          f'{summary["all_converged_rate"]:>8.0%} {fmt(t["median"]):>9} {fmt(t["p95"]):>7} '
          f'{fmt(t["max"]):>7} {summary["collisions"]:>10} {summary["wall_violations"]:>6} '
          f'{summary["worst_heading_ratio"]:>13.3f}')
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / 'campaign.json').write_text(json.dumps(summary, indent=2) + '\n')
        print(f'wrote {args.out / "campaign.json"}')
    return 0
