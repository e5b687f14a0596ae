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
SIGINT and SIGTERM as a request to stop, for the rclpy shells; exit code 0 unless the stop hangs.

Installed before rclpy is imported, by the entry points. What a signal does depends on when it
comes:

- **Starting** (imports, ``rclpy.init``, parameters, the node's construction, which can take
  seconds on a loaded machine): it raises :class:`StopRequested`, which unwinds the start-up at
  once; the shell cleans up what exists and the process exits 0. Without it, a node would only
  see the request once started: ``ros2 launch`` escalates to SIGTERM after 5 s and SIGKILL after
  10 s, so a slow start would end with exit code -9.
- **Running** (from :func:`running` on): it only sets a flag, which the shell's spin loop reads
  between two waits of the executor: the node then stops at a point of its own choosing, is
  destroyed, and rclpy is shut down after it, so that no callback runs on a context already shut
  down (rclpy's own handlers shut the context down at once, in the middle of whatever runs).
- **Stuck**: a node that has not ended :data:`STOP_DEADLINE` s after the first signal writes
  the tracebacks of all its threads to stderr (``faulthandler``, which needs neither the main
  thread nor the GIL) and exits with code 1: a stop that hangs in the middleware says where,
  before ``ros2 launch`` kills the node with SIGKILL (15 s after its SIGINT) and exit code -9.

When the process ends, whatever ended it, both signals are ignored: the interpreter's
finalisation puts back the default handlers, which would kill a process that is already on its
way out with the signal's exit code (``ros2 launch`` sends SIGINT to every node, and a node can
get one while it shuts down: a double Ctrl-C, launch_testing's shutdown, a CI job's signal).
"""

import atexit
import faulthandler
import signal

__all__ = ['STOP_DEADLINE', 'StopRequested', 'ignore', 'install', 'requested', 'running']

#: How long a node may take to end after SIGINT or SIGTERM before it reports where it is stuck
#: and exits with code 1 (s): well above a clean stop, below ros2 launch's SIGKILL.
STOP_DEADLINE = 10.0

_state = {'installed': False, 'requested': False, 'starting': True}


class StopRequested(BaseException):
    """SIGINT or SIGTERM while the node starts: unwinds the start-up (exit code 0)."""


def _handler(signum: int, frame: object) -> None:
    if not _state['requested']:
        faulthandler.dump_traceback_later(STOP_DEADLINE, exit=True)
    _state['requested'] = True
    if _state['starting']:
        _state['starting'] = False      # once: the clean-up that follows runs undisturbed
        raise StopRequested(signal.Signals(signum).name)


def install() -> None:
    """Make SIGINT and SIGTERM request a stop, and ignore them at exit (idempotent)."""
    if not _state['installed']:
        signal.signal(signal.SIGINT, _handler)
        signal.signal(signal.SIGTERM, _handler)
        atexit.register(ignore)
        _state['installed'] = True


def running() -> None:
    """Mark the start-up done: from now on a signal only requests a stop."""
    _state['starting'] = False


def ignore() -> None:
    """Ignore SIGINT and SIGTERM from now on: the process is stopping."""
    _state['requested'] = True
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def requested() -> bool:
    """Return whether SIGINT or SIGTERM has been received since :func:`install`."""
    return _state['requested']
