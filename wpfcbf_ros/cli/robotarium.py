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
import sys

from wpfcbf_ros.cli.case_study import warn_capacity
from wpfcbf_ros.cli.checks import output_folder
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.metrics import write_metrics, write_trajectories
from wpfcbf_ros.robotarium.export import export_submission, ExportError
from wpfcbf_ros.robotarium.limits import ROBOTARIUM
from wpfcbf_ros.robotarium.run import (describe, load_parameters, run_metrics, run_outcome,
                                       run_submission, SubmissionError, table)

__all__ = ['export_main', 'main', 'run_main']


def main(args: argparse.Namespace) -> int:
    """Run the action; a bad folder or module stops with a message (exit code 2)."""
    try:
        return (export_main if args.action == 'export' else run_main)(args)
    except (ExportError, SubmissionError) as exc:
        print(f'wpfcbf robotarium: error: {exc}', file=sys.stderr)
        return 2


def export_main(args: argparse.Namespace) -> int:
    """Write the submission folder and say what to upload."""
    config = load_fleet_config(args.params, robots=args.robots, fleet=args.fleet)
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
    output_folder(args.out)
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
