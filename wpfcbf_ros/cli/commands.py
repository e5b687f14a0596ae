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
The options of every ``wpfcbf`` subcommand, with its description, an example and its exit codes.

This module imports nothing heavy, so that ``wpfcbf --help`` and every ``--help`` page are
fast; a subcommand's own module (``RUNNERS``) is imported only when it runs. The docs' command
reference is generated from these parsers.
"""

import argparse
import os
from pathlib import Path
import textwrap
from typing import Callable, Dict, List, NamedTuple, Tuple

from wpfcbf_ros import __version__
from wpfcbf_ros.cli.checks import at_least, EXIT_CODES, positive_float
from wpfcbf_ros.dds.faults import parse_fault

__all__ = ['COMMANDS', 'RUNNERS', 'Command', 'build_parser', 'epilog', 'exit_codes']

PARAMS_HELP = 'ROS 2 parameter file of the fleet (default: the case study, config/case_study.yaml)'
FLEET_HELP = ('fleet description: the robots, their initial poses and per-robot overrides, which '
              'win over --params (default: the robots of --params)')


class Command(NamedTuple):
    """One subcommand: its name, one-line help, description, examples and exit code 1."""

    name: str
    runner: str
    summary: str
    description: str
    examples: Tuple[str, ...]
    goal: str
    add_arguments: Callable[[argparse.ArgumentParser], None]


def _fault(text: str) -> str:
    try:
        parse_fault(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text


def _node_fault(text: str) -> Tuple[str, str]:
    key, sep, rule = text.partition('=')
    if not sep or not key:
        raise argparse.ArgumentTypeError(f'{text!r}: expected NODE=RULE, as '
                                         f'unicycle_sim=drop:/robot_2/odom:3:6')
    return key, _fault(rule)


def _run_options(parser: argparse.ArgumentParser, out: str, out_note: str = '') -> None:
    parser.add_argument('--params', type=Path, default=None, metavar='FILE', help=PARAMS_HELP)
    parser.add_argument('--fleet', type=Path, default=None, metavar='FILE', help=FLEET_HELP)
    parser.add_argument('--out', type=Path, default=Path(out), metavar='DIR',
                        help=f'output folder (default: {out}){out_note}')
    parser.add_argument('--duration', type=positive_float, default=60.0, metavar='S',
                        help='simulated seconds at most (default: 60)')
    parser.add_argument('--no-plot', action='store_true', help='skip the figure')
    parser.add_argument('--bag', type=Path, default=None, metavar='DIR',
                        help='also record everything the nodes publish into a rosbag2 bag '
                             '(MCAP) in DIR, a new folder (bag extra)')


def _case_study(parser: argparse.ArgumentParser) -> None:
    _run_options(parser, 'out/case_study')
    parser.add_argument('--seed', type=int, default=None, metavar='N',
                        help='perturb the initial poses (at most 1 cm, 0.01 rad) reproducibly')
    parser.add_argument('--animate', action='store_true', help='also write case_study.gif')


def _bench(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--quick', action='store_true',
                        help='fewer repetitions and shorter runs (a few minutes)')
    parser.add_argument('--out', type=Path, default=Path('out/bench'), metavar='DIR',
                        help='folder for bench.json (default: out/bench)')
    parser.add_argument('--docs-table', type=Path, default=None, metavar='FILE',
                        help='also write the tables as Markdown, with the machine and the '
                             'command, for the documentation')


def _campaign(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--robots', type=at_least(1), required=True, metavar='N',
                        help='robots per layout')
    parser.add_argument('--layouts', type=at_least(1), required=True, metavar='N',
                        help='number of random layouts')
    parser.add_argument('--seed', type=int, default=0, help='layout k is drawn from [seed, k]')
    parser.add_argument('--duration', type=positive_float, default=300.0, metavar='S',
                        help='simulated seconds per layout at most (default: 300)')
    parser.add_argument('--resolution', choices=('on', 'off'), default='on',
                        help='deadlock.resolution of every controller (default: on)')
    parser.add_argument('--params', type=Path, default=None, metavar='FILE', help=PARAMS_HELP)
    parser.add_argument('--out', type=Path, default=None, metavar='DIR',
                        help='folder for campaign.json (with --sweep: sweep.json, sweep.csv, '
                             'sweep.png)')
    parser.add_argument('--jobs', type=at_least(1), default=None, metavar='N',
                        help=f'worker processes (default: every core, here {os.cpu_count()})')
    parser.add_argument('--scheduler', default=None, metavar='tcp://HOST:PORT',
                        help='run the layouts on this Dask scheduler instead (cluster extra)')
    parser.add_argument('--sweep', action='append', default=[], metavar='NAME=V1,V2,...',
                        help='run the layouts under each value of a controller parameter; '
                             'repeat it for a grid')


def _node(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('kind', choices=('controller', 'unicycle_sim', 'supervisor'),
                        help='which node to run')
    parser.add_argument('--transport', choices=('dds',), default='dds',
                        help='how the node talks to the others (default: dds)')
    parser.add_argument('--params', type=Path, default=None, metavar='FILE', help=PARAMS_HELP)
    parser.add_argument('--name', default=None,
                        help="the robot a controller drives (required for 'controller'); "
                             'for the other nodes, the name in their log lines')
    parser.add_argument('--loopback', action='store_true',
                        help='keep DDS discovery and data on 127.0.0.1')
    parser.add_argument('--inject', action='append', default=[], metavar='RULE', type=_fault,
                        help='fault on a published topic: drop:TOPIC:START:END or '
                             'delay:TOPIC:START:END:SECONDS (node clock, s); prefixed with '
                             'in: on a subscribed topic, at this node only; repeatable')
    parser.add_argument('--duration', type=positive_float, default=None, metavar='S',
                        help='stop after S seconds of wall time (default: run until SIGINT '
                             'or SIGTERM)')


def _fleet(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--transport', choices=('dds', 'inprocess'), default='dds',
                        help='dds: one process per node over Cyclone DDS (default); '
                             'inprocess: every node in this process, on simulated time')
    _run_options(parser, 'out/fleet', '; node logs in DIR/logs')
    parser.add_argument('--loopback', action='store_true',
                        help='keep DDS discovery and data on 127.0.0.1')
    parser.add_argument('--inject', action='append', default=[], metavar='NODE=RULE',
                        type=_node_fault,
                        help='fault on what NODE (unicycle_sim, supervisor or a robot) '
                             'publishes, or with in: receives, as in wpfcbf node --inject; '
                             'repeatable')


def _robotarium(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest='action', required=True, metavar='{export,run}')
    export = _subparser(
        sub, 'export', 'write a folder to upload to the Robotarium',
        'Write a submission folder for the Robotarium: main.py, the controller and Algorithm 1 '
        'as flat modules generated from this package, and the parameters as Python literals. '
        "Parameters that would break the Robotarium's rules are refused, naming the parameter.",
        ('wpfcbf robotarium export --params config/case_study.yaml --out out/robotarium',
         'wpfcbf robotarium export --fleet config/fleets/case_study.yaml --out out/robotarium'),
        'never: the folder is written or the command stops with exit code 2')
    export.add_argument('--params', type=Path, default=None, metavar='FILE', help=PARAMS_HELP)
    export.add_argument('--fleet', type=Path, default=None, metavar='FILE', help=FLEET_HELP)
    export.add_argument('--out', type=Path, required=True, metavar='DIR',
                        help='submission folder to write')
    export.add_argument('--robots', type=at_least(1), default=None, metavar='N',
                        help="the file's first N robots (default: all)")
    export.add_argument('--duration', type=positive_float, default=60.0, metavar='S',
                        help='longest run in seconds (default: 60)')
    run = _subparser(
        sub, 'run', "run a submission folder in the Robotarium's simulator",
        "Run a folder written by wpfcbf robotarium export in the Robotarium's own simulator "
        '(rps, the robotarium extra), in a fresh process that cannot import this package, and '
        "write the case study's metrics and figure with rps's verdict.",
        ('wpfcbf robotarium run out/robotarium --out out/robotarium_run',),
        'a robot did not converge, or rps printed an error or a warning')
    run.add_argument('folder', type=Path, help='a folder written by wpfcbf robotarium export')
    run.add_argument('--out', type=Path, default=Path('out/robotarium_run'), metavar='DIR',
                     help='output folder (default: out/robotarium_run)')
    run.add_argument('--no-plot', action='store_true', help='skip the figure')


def _report(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--bag', type=Path, required=True, metavar='DIR',
                        help='rosbag2 bag folder (from --bag or ros2 bag record)')
    parser.add_argument('--params', type=Path, default=None, metavar='FILE',
                        help='the parameter file of the run: robots, barrier, limits '
                             '(default: config/case_study.yaml)')
    parser.add_argument('--fleet', type=Path, default=None, metavar='FILE',
                        help='the fleet description of the run, if it had one')
    parser.add_argument('--out', type=Path, default=Path('out/report'), metavar='DIR',
                        help='output folder (default: out/report)')
    parser.add_argument('--no-plot', action='store_true', help='skip the figures')


def _soak(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--minutes', type=positive_float, required=True, metavar='M',
                        help='minutes to run, after start-up (wall time)')
    parser.add_argument('--seed', type=int, required=True, help='seed of the fault schedule')
    parser.add_argument('--out', type=Path, default=Path('out/soak'), metavar='DIR',
                        help='where soak.json and the logs go (default: out/soak)')
    parser.add_argument('--params', type=Path, default=None, metavar='FILE', help=PARAMS_HELP)


def _size_g(parser: argparse.ArgumentParser) -> None:
    parser.add_argument('--robots', type=at_least(1), required=True, metavar='N',
                        help='fleet size G must hold')
    parser.add_argument('--params', type=Path, default=None, metavar='FILE', help=PARAMS_HELP)
    parser.add_argument('--out', type=Path, default=None, metavar='FILE',
                        help='write the parameter file with the proposed values here')
    parser.add_argument('--clearance', type=positive_float, default=None, metavar='M',
                        help='room (m) the arena must leave round G (default: the room the '
                             "input's arena leaves round its G)")
    kappa = parser.add_mutually_exclusive_group()
    kappa.add_argument('--scale-kappa', dest='kappa_mode', action='store_const', const='scale',
                       default='auto',
                       help='scale kappa with G (the same shape, larger) even where a G with '
                            'kappa kept would hold the fleet (default: kappa is kept where it '
                            'can be and scaled where it cannot, and the proposal says why)')
    kappa.add_argument('--keep-kappa', dest='kappa_mode', action='store_const', const='keep',
                       help='keep kappa, and refuse (exit 1) where no G with it holds the fleet')
    parser.add_argument('--sampling', type=at_least(2), nargs=2, default=None,
                        metavar=('LEVELS', 'ANGLES'),
                        help='grid of D on which K = min |grad Omega| is searched before it is '
                             "refined (default: the supervisor's grid)")


COMMANDS: Tuple[Command, ...] = (
    Command('case-study', 'case_study', "run the paper's six-robot case study",
            "Run the paper's case study: the simulator, one FCBF controller per robot and the "
            'Algorithm 1 supervisor, the same node logic as the ROS 2 nodes, in one process on '
            'a simulated clock. The run is deterministic. It stops 1 s after every robot has '
            'converged, or after --duration, and writes metrics.json, trajectories.csv and '
            'case_study.png.',
            ('wpfcbf case-study --out out/case_study',
             'wpfcbf case-study --params my_fleet.yaml --seed 3 --no-plot'),
            'a robot did not converge within --duration', _case_study),
    Command('bench', 'bench', 'benchmark the controller and the fleet step',
            'Time the per-robot controller, the fleet step from 6 to 5000 robots beside a '
            'centralised cvxopt baseline, the rclpy nodes where rclpy is installed, and '
            'campaigns with one job and with every core. Every figure is a median and a p99 '
            'in this run; compare figures of one run only. Needs the bench extra.',
            ('wpfcbf bench --quick --out out/bench',
             'wpfcbf bench --docs-table docs/benchmarks/results.md'),
            'never: a benchmark measures, it has no goal to miss', _bench),
    Command('campaign', 'campaign', 'run random layouts headless',
            'Draw random layouts of the fleet around G (layout k of seed s from '
            'numpy.random.default_rng([s, k])) and run each headless with the fleet controller, '
            'the simulator and Algorithm 1 until every robot is in G at once or --duration '
            'passes. Prints one table row (one per setting with --sweep). The results do not '
            'depend on --jobs or --scheduler.',
            ('wpfcbf campaign --robots 6 --layouts 20 --seed 2026 --out out/campaign',
             'wpfcbf campaign --robots 6 --layouts 10 --duration 120 '
             '--sweep fcbf.gamma=0.5,1.0,2.0 --out out/sweep'),
            'a layout did not arrive, or a collision or a wall violation occurred', _campaign),
    Command('node', 'node', 'run one node as its own process (over DDS)',
            'Run one node of the fleet over Cyclone DDS, wire-compatible with ROS 2 Jazzy, with '
            'its parameters resolved from the fleet file as ros2 launch gives them. Controllers '
            'and the supervisor run on /clock, which the simulator publishes. Needs the dds '
            'extra.',
            ('wpfcbf node unicycle_sim --loopback',
             'wpfcbf node controller --name robot_1 --loopback --duration 30'),
            'never: the node stops on SIGINT, SIGTERM or --duration with exit code 0', _node),
    Command('fleet', 'fleet', 'run a fleet, one process per node over DDS',
            'Run the fleet of a parameter file as separate processes over Cyclone DDS (a '
            'simulator, one controller per robot, the supervisor), record what they publish, '
            'and write the same files as the case study, with each node\'s log in DIR/logs. '
            '--transport inprocess runs the same fleet in this process. Needs the dds extra.',
            ('wpfcbf fleet --loopback --out out/fleet',
             'wpfcbf fleet --loopback --inject robot_1=in:drop:/robot_2/odom:3:9'),
            'a robot did not converge, or a node exited unasked', _fleet),
    Command('robotarium', 'robotarium', 'export a Robotarium submission folder, or run one in rps',
            'Export a folder to upload to the Robotarium (export), or run such a folder in the '
            "Robotarium's simulator and check it (run).",
            ('wpfcbf robotarium export --out out/robotarium',
             'wpfcbf robotarium run out/robotarium'),
            'run: a robot did not converge, or rps printed an error or a warning', _robotarium),
    Command('report', 'report', 'metrics, trajectories and figures from a rosbag2 bag',
            'Turn a rosbag2 bag of a fleet (from --bag, or ros2 bag record of real robots) into '
            'metrics.json, trajectories.csv, the case-study figure and markers.png. Metrics '
            'whose topics the bag lacks are listed as missing. Needs the bag extra.',
            ('wpfcbf report --bag out/case_study_bag --out out/report',),
            'never: the report is written or the command stops with exit code 2', _report),
    Command('soak', 'soak', 'run the DDS fleet through random faults for minutes, and check it',
            'Run the DDS fleet on loopback for --minutes of wall time through a seeded random '
            'schedule of faults (killed nodes, dropped and delayed odometry, pose resets), and '
            'check that no collision, wall violation, leaked process or memory growth occurred. '
            'Needs the dds extra.',
            ('wpfcbf soak --minutes 5 --seed 13 --out out/soak',),
            'a check failed (soak.json says which)', _soak),
    Command('size-g', 'size_g', 'propose sigma1, sigma2 (and the arena) for G to hold N robots',
            'Propose barrier.sigma1 and barrier.sigma2 (and kappa, where no G with kappa kept '
            'holds the fleet) so that G holds N robots by the capacity rule, keeping the heading '
            'bound; print the old and new figures and, with --out, write the parameter file '
            'with the new values, validated as every command loads it.',
            ('wpfcbf size-g --robots 10 --out out/g10.yaml',
             'wpfcbf size-g --robots 20 --out out/g20.yaml'),
            'with --keep-kappa, no G with kappa kept holds the fleet (the message says why)',
            _size_g),
)

#: Each subcommand's module (under ``wpfcbf_ros.cli``), imported when it runs.
RUNNERS: Dict[str, str] = {c.name: c.runner for c in COMMANDS}


def exit_codes(goal: str) -> Dict[int, str]:
    """Return a command's exit codes and their meaning, with what 1 means for it."""
    one = goal if goal.startswith('never') else f'ran, but {goal}'
    return {code: one if code == 1 else text for code, text in EXIT_CODES.items()}


def epilog(examples: Tuple[str, ...], goal: str) -> str:
    """Return the examples and exit codes shown under a help page."""
    lines: List[str] = ['examples:', *(f'  {e}' for e in examples), '', 'exit codes:']
    lines += [f'  {code:<4}{text}' for code, text in exit_codes(goal).items()]
    return '\n'.join(lines)


def _subparser(sub: argparse._SubParsersAction, name: str, summary: str, description: str,
               examples: Tuple[str, ...], goal: str) -> argparse.ArgumentParser:
    parser = sub.add_parser(name, help=summary, description=textwrap.fill(description, 79),
                            epilog=epilog(examples, goal),
                            formatter_class=argparse.RawDescriptionHelpFormatter)
    # kept on the parser for the generated command reference
    parser.set_defaults(examples=examples, goal=goal)
    return parser


def build_parser() -> argparse.ArgumentParser:
    """Return the parser of ``wpfcbf`` and every subcommand (cheap: nothing heavy is imported)."""
    parser = argparse.ArgumentParser(
        prog='wpfcbf',
        description=textwrap.fill(
            'Weighted polar finite-time control barrier functions for fleets of unicycle '
            'robots: the case study, campaigns, benchmarks, the fleet over DDS without ROS, '
            'the Robotarium and reports from bags. Each subcommand has its own --help.', 79),
        epilog=epilog(('wpfcbf case-study --out out/case_study', 'wpfcbf campaign --help'),
                      'the goal was not met (each subcommand says what its goal is)'),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    parser.add_argument('--traceback', action='store_true',
                        help='on an internal error, print the Python traceback')
    sub = parser.add_subparsers(dest='command', required=True, metavar='COMMAND')
    for c in COMMANDS:
        c.add_arguments(_subparser(sub, c.name, c.summary, c.description, c.examples, c.goal))
    return parser
