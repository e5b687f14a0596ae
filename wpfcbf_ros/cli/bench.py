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

"""``wpfcbf bench``: controller and fleet cost beside the centralised baseline."""

import argparse
from pathlib import Path

from wpfcbf_ros.benchmarks.suite import format_table, run_suite
from wpfcbf_ros.cli.progress import progress_bar

__all__ = ['add_arguments', 'main']


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the subcommand's options."""
    parser.add_argument('--quick', action='store_true', help='fewer repetitions')
    parser.add_argument('--out', type=Path, default=Path('out/bench'),
                        help='folder for bench.json (default: out/bench)')


def main(args: argparse.Namespace) -> int:
    """Run the suite, print the tables and write bench.json."""
    with progress_bar(None, 'bench', 'stage') as bar:
        def progress(done: int, total: int, text: str) -> None:
            bar.total = total
            bar.update(done - bar.n)
            bar.set_description(text)
        result = run_suite(quick=args.quick, out=args.out, progress=progress)
    print(format_table(result))
    print(f'wrote {args.out / "bench.json"}')
    return 0
