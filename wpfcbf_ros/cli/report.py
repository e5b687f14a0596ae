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

"""``wpfcbf report``: metrics, trajectories and figures from a rosbag2 bag of a fleet."""

import argparse
import json

from wpfcbf_ros.cli.checks import output_folder
from wpfcbf_ros.cli.dds_support import import_bag
from wpfcbf_ros.runs.config import load_fleet_config
from wpfcbf_ros.runs.metrics import write_metrics, write_trajectories

__all__ = ['main']


def main(args: argparse.Namespace) -> int:
    """
    Write metrics.json, trajectories.csv, case_study.png and markers.png from the bag.

    Metrics the bag cannot give are listed under ``missing`` in metrics.json and printed.
    markers.png is the last ``/fleet/markers`` message, when the bag has one.
    """
    import_bag()
    # imported after the check: replay needs rosbags
    from wpfcbf_ros.runs.replay import replay_bag  # noqa: PLC0415
    config = load_fleet_config(args.params, fleet=args.fleet)
    output_folder(args.out)
    replay, metrics = replay_bag(args.bag, config)
    args.out.mkdir(parents=True, exist_ok=True)
    write_metrics(metrics, args.out / 'metrics.json')
    write_trajectories(replay, args.out / 'trajectories.csv')
    if not args.no_plot:
        # matplotlib is imported only when a figure is wanted
        from wpfcbf_ros.cli.plotting import plot_case_study, plot_markers  # noqa: PLC0415
        plot_case_study(replay.outcome(), metrics, args.out / 'case_study.png')
        if replay.markers is not None:
            plot_markers(replay.markers, args.out / 'markers.png',
                         config.simulator['arena.bounds'])
    print(f'bag {args.bag}: {len(config.robots)} robots, {replay.sim_time:.1f} s')
    print(json.dumps(metrics['fleet']))
    for key, topic in metrics['missing'].items():
        print(f'  left out {key} (needs {topic})')
    print(f'wrote {args.out}/')
    return 0
