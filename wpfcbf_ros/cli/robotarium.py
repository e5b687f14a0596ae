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

"""``wpfcbf robotarium export | run``: a folder for the Robotarium, and its local run in rps."""

import argparse
from pathlib import Path
import sys

from wpfcbf_ros.errors import ParameterError
from wpfcbf_ros.cli.case_study import warn_capacity
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.metrics import write_metrics, write_trajectories
from wpfcbf_ros.robotarium.export import export_submission, ExportError
from wpfcbf_ros.robotarium.limits import ROBOTARIUM
from wpfcbf_ros.robotarium.run import (describe, load_parameters, run_metrics, run_outcome,
                                       run_submission, SubmissionError, table)

__all__ = ['add_arguments', 'export_main', 'main', 'run_main']


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the ``export`` and ``run`` actions and their options."""
    sub = parser.add_subparsers(dest='action', required=True)
    export = sub.add_parser('export', help='write a folder to upload to the Robotarium')
    export.add_argument('--params', type=Path, default=None,
                        help='ROS 2 parameter file (default: config/case_study.yaml)')
    export.add_argument('--out', type=Path, required=True, help='submission folder to write')
    export.add_argument('--robots', type=int, default=None,
                        help="the file's first N robots (default: all)")
    export.add_argument('--duration', type=float, default=60.0,
                        help='longest run in seconds (default: 60)')
    export.set_defaults(action_main=export_main)
    run = sub.add_parser('run', help="run a submission folder in the Robotarium's simulator")
    run.add_argument('folder', type=Path, help='a folder written by wpfcbf robotarium export')
    run.add_argument('--out', type=Path, default=Path('out/robotarium_run'),
                     help='output folder (default: out/robotarium_run)')
    run.add_argument('--no-plot', action='store_true', help='skip the figure')
    run.set_defaults(action_main=run_main)


def main(args: argparse.Namespace) -> int:
    """Run the action; a bad folder or module stops with a message (exit code 2)."""
    try:
        return args.action_main(args)
    except (ExportError, SubmissionError) as exc:
        print(f'wpfcbf: error: {exc}', file=sys.stderr)
        return 2


def export_main(args: argparse.Namespace) -> int:
    """Write the submission folder and say what to upload."""
    if args.robots is not None and args.robots < 1:
        raise ParameterError('--robots', f'expected at least 1, got {args.robots}')
    config = load_fleet_config(args.params, robots=args.robots)
    warn_capacity(config)
    files = export_submission(config, args.out, args.duration)
    print(f'robotarium export: {len(config.robots)} robots, parameters from {config.source}')
    print(f'wrote {args.out}/: {", ".join(f.name for f in files)}')
    print(f'upload main.py as the main file and the {len(files) - 2} other .py files with it')
    p = next(iter(config.controllers.values()))
    reach = p['safety.distance'] - 2.0 * p['nid.l']
    if reach <= ROBOTARIUM.robot_diameter:
        print(f'note: safety.distance - 2 nid.l = {reach:.3g} m does not by itself keep robot '
              f'centres more than {ROBOTARIUM.robot_diameter} m apart (the collision rule of '
              f'the Robotarium); check it with: wpfcbf robotarium run {args.out}')
    return 0


def run_main(args: argparse.Namespace) -> int:
    """Run the folder in rps; write metrics.json, trajectories.csv, the figure and rps's output."""
    if not args.folder.is_dir():
        raise SubmissionError(f'{args.folder}: no such folder')
    params = load_parameters(args.folder)
    print(f'robotarium run: {args.folder}/main.py in rps, {len(params["ROBOTS"])} robots')
    run = run_submission(args.folder, args.out / 'trajectory.npz')
    outcome = run_outcome(run, params)
    metrics = run_metrics(run, outcome)
    write_metrics(metrics, args.out / 'metrics.json')
    write_trajectories(outcome.recorder, args.out / 'trajectories.csv')
    (args.out / 'rps_output.txt').write_text(run.stdout + run.stderr)
    if not args.no_plot:
        # matplotlib is imported only when a figure is wanted
        from wpfcbf_ros.cli.plotting import plot_case_study  # noqa: PLC0415
        plot_case_study(outcome, metrics, args.out / 'robotarium.png')
    print('rps printed:')
    print(describe(metrics['robotarium']['output']))
    print('\n'.join(table(metrics)))
    print(f'simulated {outcome.sim_time:.1f} s in {run.wall_time:.1f} s; wrote {args.out}/')
    rob = metrics['robotarium']
    clean = rob['no_errors'] and not rob['warnings'] and not rob['stderr']
    return 0 if clean and metrics['fleet']['all_converged'] else 1
