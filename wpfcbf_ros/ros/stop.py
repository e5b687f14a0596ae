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
  The deadline is armed by the first of two: the Python handler, which runs only once the main
  thread is back in Python code, and a watchdog thread woken by the interpreter's C-level
  handler (:func:`signal.set_wakeup_fd`), so that a main thread stuck in C or C++ with the GIL
  released (a wait of the executor, a call into the middleware) is reported too.

When the process ends, whatever ended it, both signals are ignored: the interpreter's
finalisation puts back the default handlers, which would kill a process that is already on its
way out with the signal's exit code (``ros2 launch`` sends SIGINT to every node, and a node can
get one while it shuts down: a double Ctrl-C, launch_testing's shutdown, a CI job's signal).

In an executable's own process (``install(own_process=True)``), two more bounds:

- The shell's teardown (the executor's shutdown, the node's destruction, rclpy's shutdown)
  runs under :func:`teardown`: if it has not returned :data:`TEARDOWN_DEADLINE` s later, the
  process ends with code 0 (:mod:`wpfcbf_ros.ros.exit_timer`, a native timer: it needs neither
  the main thread nor the GIL). Fast DDS 2.14 deletes a participant only once none of its
  discovery callbacks runs, and a callback that handles a peer leaving at the same moment (on
  one Ctrl-C every node of a launch stops) can block that deletion without end, the GIL held.
  The node has stopped by then; only its goodbye to the middleware is cut short, and its
  peers drop it from the graph when its lease expires (about 20 s) instead of at once.
- The executable ends with :func:`end`: the process exits without the interpreter's own
  teardown, which collects every object left and runs the middleware's C++ destructors (half
  a second on a busy machine, and seen to spin for seconds in its garbage collection on an
  overloaded one).
"""

import atexit
import contextlib
import faulthandler
import os
import signal
import sys
import threading
from typing import Iterator, NoReturn

from wpfcbf_ros.ros import exit_timer

__all__ = ['STOP_DEADLINE', 'TEARDOWN_DEADLINE', 'StopRequested', 'end', 'ignore', 'install',
           'requested', 'running', 'teardown']

#: How long a node may take to end after SIGINT or SIGTERM before it reports where it is stuck
#: and exits with code 1 (s): well above a clean stop, below ros2 launch's SIGKILL.
STOP_DEADLINE = 10.0

#: How long the shell's teardown may take in an executable's own process before the process
#: ends with code 0 (s): a clean one takes 0.05 s for a robot's controller and about a second
#: for a fleet controller of 50 robots on an idle machine; ros2 launch escalates to SIGTERM,
#: with an error line, 5 s after its SIGINT.
TEARDOWN_DEADLINE = 4.0

_state = {'armed': False, 'installed': False, 'own_process': False, 'requested': False,
          'starting': True}


class StopRequested(BaseException):
    """SIGINT or SIGTERM while the node starts: unwinds the start-up (exit code 0)."""


def _arm_deadline() -> None:
    """Start the clock of :data:`STOP_DEADLINE` (once; from the handler or the watchdog)."""
    if not _state['armed']:
        _state['armed'] = True
        faulthandler.dump_traceback_later(STOP_DEADLINE, exit=True)


def _watch(fd: int) -> None:
    """Wait, off the main thread, for SIGINT's or SIGTERM's byte; then arm the deadline."""
    while True:
        try:
            signum = os.read(fd, 1)
        except OSError:
            return
        if not signum:
            return
        if signum[0] in (signal.SIGINT, signal.SIGTERM):
            _arm_deadline()
            return


def _start_watchdog() -> None:
    read, write = os.pipe()
    os.set_blocking(write, False)
    signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    threading.Thread(target=_watch, args=(read,), name='wpfcbf_ros stop watchdog',
                     daemon=True).start()


def _handler(signum: int, frame: object) -> None:
    _arm_deadline()
    _state['requested'] = True
    if _state['starting']:
        _state['starting'] = False      # once: the clean-up that follows runs undisturbed
        raise StopRequested(signal.Signals(signum).name)


def install(own_process: bool = False) -> None:
    """
    Make SIGINT and SIGTERM request a stop, and ignore them at exit (idempotent).

    ``own_process``: the caller is an executable, which owns the process and ends it
    (:func:`teardown` is bounded only then).
    """
    _state['own_process'] = _state['own_process'] or own_process
    if not _state['installed']:
        _state['installed'] = True
        _start_watchdog()
        atexit.register(ignore)
        signal.signal(signal.SIGINT, _handler)
        signal.signal(signal.SIGTERM, _handler)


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


@contextlib.contextmanager
def teardown(seconds: float = TEARDOWN_DEADLINE) -> Iterator[None]:
    """Run a teardown; in an executable's own process, end it with 0 if it takes ``seconds``."""
    cancel = exit_timer.start(seconds, 0) if _state['own_process'] else None
    try:
        yield
    finally:
        if cancel is not None:
            cancel()


def end(code: int) -> NoReturn:
    """
    End the process now with exit code ``code``, skipping the interpreter's teardown.

    For an executable whose node is destroyed and whose rclpy is shut down (which flushes the
    ROS log files): what stdout and stderr still hold is written first.
    """
    ignore()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):   # closed, or a pipe whose reader is gone
            pass
    os._exit(code)
