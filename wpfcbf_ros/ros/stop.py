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
SIGINT and SIGTERM as a request to stop, for the rclpy shells.

The handlers only set a flag, which the shell's spin loop reads between two waits of the
executor: the node then stops at a point of its own choosing, is destroyed, and rclpy is shut
down after it, so that no callback runs on a context already shut down (rclpy's own handlers
shut the context down at once, in the middle of whatever runs). Installed before rclpy is
imported, by the entry points, so that a signal during start-up stops the node cleanly too.
"""

import signal

__all__ = ['install', 'requested']

_state = {'installed': False, 'requested': False}


def _handler(signum: int, frame: object) -> None:
    _state['requested'] = True


def install() -> None:
    """Make SIGINT and SIGTERM request a stop (idempotent)."""
    if not _state['installed']:
        signal.signal(signal.SIGINT, _handler)
        signal.signal(signal.SIGTERM, _handler)
        _state['installed'] = True


def requested() -> bool:
    """Return whether SIGINT or SIGTERM has been received since :func:`install`."""
    return _state['requested']
