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

"""``wpfcbf case-study``: the paper's six-robot case study, end to end, without ROS."""

import argparse
import sys
from typing import Any, Optional

from wpfcbf_ros.cli.checks import new_folder, output_folder
from wpfcbf_ros.cli.dds_support import import_bag
from wpfcbf_ros.runs.config import FleetConfig, load_fleet_config
from wpfcbf_ros.runs.metrics import (FleetOutcome, outcome_metrics, run_outcome, write_metrics,
                                     write_trajectories)
from wpfcbf_ros.runs.run import perturbed, run_fleet

__all__ = ['check_run_outputs', 'end_progress', 'main', 'open_bag', 'print_progress',
           'warn_capacity', 'write_outputs']


def open_bag(args: argparse.Namespace, config: FleetConfig) -> Any:
    """Return a bag writer on ``args.bag`` for the fleet of ``config``, or None without --bag."""
    if args.bag is None:
        return None
    return import_bag().BagWriter(args.bag, config)


def warn_capacity(config: FleetConfig, robots: Optional[int] = None) -> None:
    """Print, on stderr, the warning when the fleet exceeds what G reliably holds."""
    warning = config.capacity_warning(robots)
    if warning:
        print(f'wpfcbf: warning: {warning}', file=sys.stderr)


def print_progress(t: float, converged: int, robots: int) -> None:
    """Rewrite the progress line on a terminal: simulated time and converged robots."""
    if sys.stderr.isatty():
        sys.stderr.write(f'\r  t = {t:5.1f} s   converged {converged}/{robots}')
        sys.stderr.flush()


def end_progress() -> None:
    """End the progress line on a terminal."""
    if sys.stderr.isatty():
        sys.stderr.write('\n')


def check_run_outputs(args: argparse.Namespace) -> None:
    """
    Check ``--out`` and ``--bag`` before a run starts.

    Raises
    ------
    UsageError
        ``--out`` is not a folder, or ``--bag`` exists already.

    """
    output_folder(args.out)
    new_folder(args.bag, '--bag')


def main(args: argparse.Namespace) -> int:
    """Run the case study and write metrics.json, trajectories.csv, the figure and the bag."""
    config = perturbed(load_fleet_config(args.params, fleet=args.fleet), args.seed)
    check_run_outputs(args)
    warn_capacity(config)
    print(f'case study: {len(config.robots)} robots, parameters from {config.source}')
    bag = open_bag(args, config)
    try:
        run = run_fleet(config, args.duration, progress=print_progress,
                        listeners=[bag] if bag else [])
    finally:
        if bag is not None:
            bag.close()
    end_progress()
    if bag is not None:
        print(f'wrote the bag {args.bag}/ ({sum(bag.counts.values())} messages)')
    return write_outputs(run_outcome(run), args)


def write_outputs(outcome: FleetOutcome, args: argparse.Namespace) -> int:
    """Write metrics.json, trajectories.csv and the figure; print the table; 0 if converged."""
    metrics = outcome_metrics(outcome)
    args.out.mkdir(parents=True, exist_ok=True)
    write_metrics(metrics, args.out / 'metrics.json')
    write_trajectories(outcome.recorder, args.out / 'trajectories.csv')
    if not args.no_plot:
        # matplotlib is imported only when a figure is wanted
        from wpfcbf_ros.cli.plotting import plot_case_study, write_animation  # noqa: PLC0415
        plot_case_study(outcome, metrics, args.out / 'case_study.png')
        if getattr(args, 'animate', False):
            write_animation(outcome, args.out / 'case_study.gif')
    print(f'{"robot":<10} {"converged":>9} {"time (s)":>9} {"heading err":>12} {"bound":>8}')
    for r in metrics['robots']:
        t = f'{r["converge_time"]:.2f}' if r['converged'] else '-'
        print(f'{r["name"]:<10} {r["converged"]!s:>9} {t:>9} {r["heading_error"]:>12.4f} '
              f'{r["heading_bound"]:>8.4f}')
    f = metrics['fleet']
    print(f'all converged: {f["all_converged"]}   collisions: {f["collisions"]}   wall '
          f'violations: {f["wall_violations"]}   min pair distance: '
          f'{f["min_pair_distance"]:.3f} m   QP: {f["qp_status_counts"]}')
    print(f'simulated {f["sim_time"]:.1f} s in {f["wall_time"]:.1f} s; wrote {args.out}/')
    return 0 if f['all_converged'] else 1
